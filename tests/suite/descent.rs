//! The quasi-steady terminal descent against the full integration of Eqs. 7–12 to the water
//! (the converged reference): splashdown time, place and speed, and everything before the
//! switch unchanged.

use reentry::integrate::{AdaptiveSettings, IntegratorChoice};
use reentry::kernel::{
    simulate, Descent, EntryCase, EntryInterface, EntryVehicle, KernelSettings, Status,
};
use reentry::physics::atmosphere::standard_table;
use reentry::physics::vehicle::builtin;

/// Great-circle distance in m between two (lat, lon) in degrees.
fn distance_m(a: (f64, f64), b: (f64, f64)) -> f64 {
    let (p1, l1, p2, l2) = (
        a.0.to_radians(),
        a.1.to_radians(),
        b.0.to_radians(),
        b.1.to_radians(),
    );
    let s = ((p2 - p1) / 2.0).sin().powi(2) + p1.cos() * p2.cos() * ((l2 - l1) / 2.0).sin().powi(2);
    2.0 * 6_378_137.0 * s.sqrt().asin()
}

#[test]
fn quasi_steady_descent_matches_the_full_integration() {
    let air = standard_table();
    // Same integrator settings on both sides, so the difference is the descent model's alone.
    let full = KernelSettings {
        descent: Descent::Full,
        ..KernelSettings::default()
    };
    let fast = KernelSettings::default();
    let converged = KernelSettings {
        integrator: IntegratorChoice::Adaptive(AdaptiveSettings {
            rtol: 1e-10,
            ..AdaptiveSettings::default()
        }),
        ..full
    };
    let (mut worst_t, mut worst_d, mut worst_v, mut n) = (0.0f64, 0.0f64, 0.0f64, 0);
    for name in ["sphere-cone-45", "sphere-cone-60", "truncated-sphere"] {
        let veh = builtin(name).unwrap();
        for (alpha, gamma, lat, heading) in [
            (-3.52, -6.13, 0.0, 0.0),
            (0.0, -7.0, 30.0, 45.0),
            (-8.0, -6.8, -50.0, 200.0),
            (-2.0, -8.5, 60.0, 90.0),
            (-5.0, -6.6, 5.7, 300.0),
        ] {
            let case = EntryCase {
                vehicle: EntryVehicle::at_alpha(&veh, f64::to_radians(alpha)),
                entry: EntryInterface {
                    gamma_rad: f64::to_radians(gamma),
                    latitude_rad: f64::to_radians(lat),
                    heading_rad: f64::to_radians(heading),
                    ..EntryInterface::default()
                },
                bank_rad: 0.0,
            };
            let a = simulate(&case, &full, air);
            let b = simulate(&case, &fast, air);
            if a.status != Status::Landed {
                assert_eq!(b.status, a.status);
                continue;
            }
            assert_eq!(b.status, Status::Landed);
            n += 1;
            let dt = (a.splash_time_s.unwrap() - b.splash_time_s.unwrap()).abs();
            let dd = distance_m(
                (
                    a.splash_latitude_deg.unwrap(),
                    a.splash_longitude_deg.unwrap(),
                ),
                (
                    b.splash_latitude_deg.unwrap(),
                    b.splash_longitude_deg.unwrap(),
                ),
            );
            worst_t = worst_t.max(dt);
            worst_d = worst_d.max(dd);
            assert!(
                dt < 1.0,
                "{name} {alpha} {gamma}: splash time differs by {dt} s"
            );
            assert!(
                dd < 10.0,
                "{name} {alpha} {gamma}: splash point differs by {dd} m"
            );
            // The splash speed against a converged full integration: at the default tolerance
            // the full integration's own speed error under the canopies (atol ~1e-2 m/s) would
            // hide the model's.
            let c = simulate(&case, &converged, air);
            let dv = (b.splash_speed_m_s.unwrap() - c.splash_speed_m_s.unwrap()).abs();
            worst_v = worst_v.max(dv);
            assert!(
                dv < 1e-3,
                "{name} {alpha} {gamma}: splash speed differs by {dv} m/s"
            );
            // Everything up to the switch is flown identically.
            assert_eq!(a.g_max_entry, b.g_max_entry);
            assert_eq!(a.main_time_s, b.main_time_s);
            assert!(((a.heat_load_j_cm2 - b.heat_load_j_cm2) / a.heat_load_j_cm2).abs() < 1e-9);
            assert!(((a.g_max - b.g_max) / a.g_max).abs() < 1e-9);
            assert!(b.steps * 4 < a.steps, "the model must actually save work");
        }
    }
    assert!(n >= 10, "only {n} cases landed");
    eprintln!(
        "quasi-steady descent over {n} cases: worst splash time error {worst_t:.3} s, position \
         {worst_d:.2} m, speed {worst_v:.1e} m/s"
    );
}

/// The flight-time limit ends a case under the mains as it does anywhere else: at the limit,
/// `time_limit`, not survivable, in the quasi-steady descent as in the full integration, and
/// both at the same place in the air (the two descent models agree to metres there).
#[test]
fn the_time_limit_holds_under_the_mains_in_both_descent_models() {
    use reentry::kernel::{simulate_recorded, TrajectorySample};
    let air = standard_table();
    let case = EntryCase {
        vehicle: EntryVehicle::at_alpha(&builtin("truncated-sphere").unwrap(), -0.0614),
        entry: EntryInterface {
            gamma_rad: f64::to_radians(-6.13),
            heading_rad: f64::to_radians(35.0),
            latitude_rad: f64::to_radians(-20.0),
            ..EntryInterface::default()
        },
        bank_rad: 0.0,
    };
    // Without a limit this case splashes at about 1,780 s; the mains are full and the
    // quasi-steady descent has taken over well before 600 s.
    let free = simulate(&case, &KernelSettings::default(), air);
    assert_eq!(free.status, Status::Landed);
    let limit = 600.0;
    assert!(free.main_time_s.unwrap() + 15.0 < limit && limit < free.splash_time_s.unwrap());
    let mut ends = Vec::new();
    for descent in [Descent::QuasiSteady, Descent::Full] {
        let k = KernelSettings {
            max_time_s: limit,
            descent,
            ..KernelSettings::default()
        };
        let mut samples: Vec<TrajectorySample> = Vec::new();
        let r = simulate_recorded(&case, &k, air, &mut samples);
        assert_eq!(r.status, Status::TimeLimit, "{descent:?}: {:?}", r.message);
        assert!(!r.survivable);
        assert!(r.splash_time_s.is_none() && r.downrange_km.is_none());
        assert!((r.final_time_s - limit).abs() < 1e-9, "{}", r.final_time_s);
        let last = samples.last().unwrap();
        assert!(
            (last.time_s - limit).abs() < 1e-9,
            "{descent:?}: {}",
            last.time_s
        );
        assert!(
            last.altitude_m > 1_000.0,
            "{descent:?}: {}",
            last.altitude_m
        );
        ends.push((last.altitude_m, last.latitude_deg, last.longitude_deg));
    }
    let dh = (ends[0].0 - ends[1].0).abs();
    let dd = distance_m((ends[0].1, ends[0].2), (ends[1].1, ends[1].2));
    assert!(dh < 5.0 && dd < 5.0, "altitude {dh} m, place {dd} m apart");
}
