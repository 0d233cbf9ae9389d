//! Radiative heating: AMAT's own function as a third-party check of the AMAT form, and the
//! kernel's heat-load states against conservation, an independent quadrature and converged runs.

use crate::common::rel;
use reentry::integrate::{AdaptiveSettings, IntegratorChoice};
use reentry::kernel::{
    simulate, simulate_recorded, CaseResult, EntryCase, EntryInterface, EntryVehicle,
    KernelSettings, TrajectoryRecorder,
};
use reentry::physics::atmosphere::standard_table;
use reentry::physics::heating::{HeatingModels, Radiative, RadiativeModel, W_M2_PER_W_CM2};
use reentry::physics::vehicle::{builtin, BUILTIN_NAMES};

/// AMAT 2.3.0 `Vehicle.qStagRadiative` (Earth) at nine (ρ, V, r_n): `scripts/peers/amat_radiative.py`.
const AMAT_CSV: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/amat-radiative-earth.csv"
));

const RADIATIVE: [RadiativeModel; 3] = [
    RadiativeModel::TauberSutton,
    RadiativeModel::TauberSuttonAmat,
    RadiativeModel::BrandisJohnston,
];

fn paper_case(vehicle: &str) -> EntryCase {
    EntryCase {
        vehicle: EntryVehicle::at_alpha(&builtin(vehicle).unwrap(), (-3.52f64).to_radians()),
        entry: EntryInterface::default(),
        bank_rad: 0.0,
    }
}

fn settings(radiative: RadiativeModel, rtol: f64) -> KernelSettings {
    KernelSettings {
        integrator: IntegratorChoice::Adaptive(AdaptiveSettings {
            rtol,
            ..AdaptiveSettings::default()
        }),
        heating: HeatingModels { radiative },
        ..KernelSettings::default()
    }
}

fn fly(vehicle: &str, radiative: RadiativeModel, rtol: f64) -> CaseResult {
    simulate(
        &paper_case(vehicle),
        &settings(radiative, rtol),
        standard_table(),
    )
}

#[test]
fn amat_form_is_amats_own_function() {
    let mut n = 0;
    for line in AMAT_CSV.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let x: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
        let (rho, v, rn, amat) = (x[0], x[1], x[2], x[3]);
        let q =
            Radiative::new(RadiativeModel::TauberSuttonAmat, rn).rate_w_m2(rho, v) / W_M2_PER_W_CM2;
        // Same formula, same table: equal to rounding.
        if amat == 0.0 {
            assert_eq!(q, 0.0, "ρ {rho} V {v} r_n {rn}");
        } else {
            assert!(
                rel(q, amat) < 1e-12,
                "ρ {rho} V {v} r_n {rn}: {q} against {amat}"
            );
        }
        n += 1;
    }
    assert_eq!(n, 9);
}

#[test]
fn without_radiation_the_heating_columns_are_the_convective_ones() {
    for v in BUILTIN_NAMES {
        let r = fly(v, RadiativeModel::None, 3e-7);
        assert_eq!(r.peak_convective_w_cm2, r.peak_heat_rate_w_cm2);
        assert_eq!(r.heat_load_convective_j_cm2, r.heat_load_j_cm2);
        assert_eq!(
            (r.peak_radiative_w_cm2, r.heat_load_radiative_j_cm2),
            (0.0, 0.0)
        );
        assert!(!r.heating_extrapolated);
    }
}

#[test]
fn radiation_changes_neither_the_trajectory_nor_the_convective_heating() {
    // Radiative heating is a diagnostic: no state of the flight depends on it. At a tight
    // tolerance (1e-12) both runs converge to the same trajectory (they differ only in the steps the
    // extra state asks for).
    for v in BUILTIN_NAMES {
        let none = fly(v, RadiativeModel::None, 1e-12);
        for m in RADIATIVE {
            let r = fly(v, m, 1e-12);
            let lon = |x: &CaseResult| x.splash_longitude_deg.unwrap();
            // Measured at rtol 1e-12: g to 1e-10, the heating to 1.4e-11 (at 1e-10 the step
            // sequences alone move the peak g by up to 3e-8).
            assert!(rel(r.g_max_entry, none.g_max_entry) < 1e-9, "{v} {m}");
            assert!(
                rel(r.heat_load_convective_j_cm2, none.heat_load_j_cm2) < 1e-10,
                "{v} {m}"
            );
            assert!(
                rel(r.peak_convective_w_cm2, none.peak_heat_rate_w_cm2) < 1e-10,
                "{v} {m}"
            );
            // Measured up to 2.5e-8° (3 mm at splashdown).
            assert!((lon(&r) - lon(&none)).abs() < 1e-7, "{v} {m}");
            // The total is the sum of its parts, and radiation adds to both peak and load.
            let sum = r.heat_load_convective_j_cm2 + r.heat_load_radiative_j_cm2;
            assert!(rel(r.heat_load_j_cm2, sum) < 1e-14, "{v} {m}");
            assert!(r.heat_load_radiative_j_cm2 > 0.0 && r.peak_radiative_w_cm2 > 0.0);
            assert!(r.peak_heat_rate_w_cm2 <= r.peak_convective_w_cm2 + r.peak_radiative_w_cm2);
            assert!(r.peak_heat_rate_w_cm2 >= r.peak_convective_w_cm2.max(r.peak_radiative_w_cm2));
        }
    }
}

#[test]
fn heat_load_state_is_the_integral_of_the_sampled_rate() {
    // An independent quadrature: fixed RK4 steps of 0.02 s, every step's total rate sampled,
    // integrated by the trapezoid rule up to drogue deploy, against the integrated state there.
    let case = paper_case("truncated-sphere");
    for m in RADIATIVE {
        let s = KernelSettings {
            integrator: IntegratorChoice::Rk4 { dt_s: 0.02 },
            ..settings(m, 3e-7)
        };
        let mut rec = TrajectoryRecorder::new(0.0);
        let r = simulate_recorded(&case, &s, standard_table(), &mut rec);
        let drogue = r.drogue_time_s.unwrap();
        let entry: Vec<_> = rec
            .into_samples()
            .into_iter()
            .filter(|x| x.time_s <= drogue)
            .collect();
        let trapezoid: f64 = entry
            .windows(2)
            .map(|w| {
                0.5 * (w[0].heat_rate_w_cm2 + w[1].heat_rate_w_cm2) * (w[1].time_s - w[0].time_s)
            })
            .sum();
        let state = entry.last().unwrap().heat_load_j_cm2;
        // Measured 6e-9 and 1.4e-8 for the smooth rates; 3.6e-6 for AMAT's form, whose rate
        // jumps at 9 km/s (a jump inside a trapezoid costs half of it).
        let bound = if m == RadiativeModel::TauberSuttonAmat {
            1e-5
        } else {
            1e-7
        };
        assert!(
            rel(trapezoid, state) < bound,
            "{m}: {trapezoid} against {state}"
        );
        let sampled_peak = entry.iter().map(|x| x.heat_rate_w_cm2).fold(0.0, f64::max);
        assert!(
            sampled_peak <= r.peak_heat_rate_w_cm2 * (1.0 + 1e-12),
            "{m}"
        );
        // Samples 0.02 s apart miss the top of a peak by ~1e-7.
        assert!(rel(sampled_peak, r.peak_heat_rate_w_cm2) < 1e-6, "{m}");
    }
}

#[test]
fn radiative_results_at_the_default_tolerance_match_a_converged_run() {
    for v in BUILTIN_NAMES {
        for m in RADIATIVE {
            let (r, reference) = (fly(v, m, 3e-7), fly(v, m, 1e-11));
            // Measured: peaks within 3e-6; loads within 5e-5 of the radiative load (its
            // tolerance is set on the scale of the whole heat load, see kernel::simulate).
            assert!(
                rel(r.peak_radiative_w_cm2, reference.peak_radiative_w_cm2) < 1e-5,
                "{v} {m}"
            );
            assert!(
                rel(
                    r.heat_load_radiative_j_cm2,
                    reference.heat_load_radiative_j_cm2
                ) < 2e-4,
                "{v} {m}: {} against {}",
                r.heat_load_radiative_j_cm2,
                reference.heat_load_radiative_j_cm2
            );
            assert!(
                rel(r.heat_load_j_cm2, reference.heat_load_j_cm2) < 5e-5,
                "{v} {m}"
            );
        }
    }
}

#[test]
fn rows_say_when_a_correlation_is_extrapolated() {
    // Tauber–Sutton bound a up to a nose radius of 3 m only: the truncated sphere (5.7 m) lies
    // outside its fit, the cones (1.1, 1.4 m) inside; at 11 km/s the speed is inside too.
    assert!(fly("truncated-sphere", RadiativeModel::TauberSutton, 3e-7).heating_extrapolated);
    assert!(!fly("sphere-cone-60", RadiativeModel::TauberSutton, 3e-7).heating_extrapolated);
    // Above the table (16 km/s) Tauber–Sutton is held at its last value and flagged.
    let mut fast = paper_case("sphere-cone-60");
    fast.entry.velocity_m_s = 16_500.0;
    fast.entry.gamma_rad = (-8.0f64).to_radians();
    let r = simulate(
        &fast,
        &settings(RadiativeModel::TauberSutton, 3e-7),
        standard_table(),
    );
    assert!(r.heating_extrapolated);
}
