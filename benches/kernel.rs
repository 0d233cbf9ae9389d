//! Kernel benchmarks: one atmosphere evaluation, one right-hand side of Eqs. 7–12, and one full
//! case (entry interface to splashdown) with each integrator and with each radiative model.
//!
//! `cargo bench -p reentry-bench --bench kernel`; medians are quoted in the README with the machine.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use reentry::dynamics::bank::BankProfile;
use reentry::dynamics::entry::{AeroConfig, EntryDynamics, EntryState, Planet};
use reentry::integrate::{IntegratorChoice, OdeSystem};
use reentry::kernel::{simulate, EntryCase, EntryInterface, EntryVehicle, KernelSettings};
use reentry::physics::atmosphere::standard_table;
use reentry::physics::heating::{HeatingModels, Radiative, RadiativeModel};
use reentry::physics::vehicle::builtin;

fn paper_case() -> EntryCase {
    EntryCase {
        vehicle: EntryVehicle::at_alpha(
            &builtin("truncated-sphere").unwrap(),
            (-3.52f64).to_radians(),
        ),
        entry: EntryInterface::default(),
        bank_rad: 0.0,
    }
}

fn benches(c: &mut Criterion) {
    let air = standard_table();
    let mut h = 0.0;
    c.bench_function("atmosphere_density_and_sound_speed", |b| {
        b.iter(|| {
            h = if h > 119_000.0 { 0.0 } else { h + 917.0 };
            black_box(air.density_and_sound_speed(black_box(h)))
        })
    });

    let case = paper_case();
    let v = case.vehicle;
    let dynamics = EntryDynamics {
        planet: Planet::earth(true),
        density: air,
        mass_kg: v.mass_kg,
        aero: AeroConfig {
            cd_area_m2: v.c_d * v.reference_area_m2,
            cl_area_m2: v.c_l * v.reference_area_m2,
            bank: BankProfile::constant(0.0),
            canopy: None,
        },
        heat_coeff: 1.74153e-4 / v.nose_radius_m.sqrt(),
        radiative: Radiative::new(RadiativeModel::None, v.nose_radius_m),
    };
    let y = EntryState::from([9000.0, -0.05, 0.2, 65_000.0, 0.3, 0.1, 1e7, 0.0]);
    c.bench_function("entry_rhs", |b| {
        b.iter(|| black_box(dynamics.rhs(0.0, black_box(&y))))
    });

    let adaptive = KernelSettings::default();
    c.bench_function("case_adaptive_default", |b| {
        b.iter(|| black_box(simulate(black_box(&case), &adaptive, air)))
    });
    let rk4 = KernelSettings {
        integrator: IntegratorChoice::Rk4 { dt_s: 0.1 },
        ..KernelSettings::default()
    };
    c.bench_function("case_rk4_dt_0.1", |b| {
        b.iter(|| black_box(simulate(black_box(&case), &rk4, air)))
    });
    // The same case with each radiative correlation on (the gate: within 15 % of
    // `case_adaptive_default`).
    for model in [
        RadiativeModel::TauberSutton,
        RadiativeModel::TauberSuttonAmat,
        RadiativeModel::BrandisJohnston,
    ] {
        let s = KernelSettings {
            heating: HeatingModels { radiative: model },
            ..KernelSettings::default()
        };
        c.bench_function(&format!("case_adaptive_radiative_{model}"), |b| {
            b.iter(|| black_box(simulate(black_box(&case), &s, air)))
        });
    }
}

/// One guided case to a 3,000 km direct target and one to an 8,000 km skip target (the
/// truncated sphere at α −20°) under the predictor-corrector: slow (one to two predictions a
/// guidance cycle, 1,000–1,300 a case), so few samples. Then Apollo's flown guidance to the
/// same 3,000 km target, and the Apollo-like capsule (L/D 0.30) to 2,000 nmi; and the
/// terminal-point law to 3,000 km (its reference computed once, outside the timing, as a
/// campaign does), and the reference's computation alone.
fn guided(c: &mut Criterion) {
    use reentry::dynamics::entry::Planet;
    use reentry::guidance::{fly_guided, GuidanceSettings, Guided, Law, ReferenceInputs, Target};
    use reentry::kernel::control::ActuatorLimits;
    let air = standard_table();
    let case = EntryCase {
        vehicle: EntryVehicle::at_alpha(
            &builtin("truncated-sphere").unwrap(),
            (-20f64).to_radians(),
        ),
        entry: EntryInterface::default(),
        bank_rad: 0.0,
    };
    let settings = KernelSettings::default();
    let mut g = c.benchmark_group("guided");
    g.sample_size(10);
    for km in [3000, 8000] {
        let guided = Guided {
            law: Law::PredictorCorrector,
            settings: GuidanceSettings::default(),
            limits: ActuatorLimits::default(),
            target: Target::along_track(0.0, 0.0, 0.0, f64::from(km) * 1e3, 0.0),
            onboard: case.vehicle,
        };
        g.bench_function(format!("case_guided_{km}_km"), |b| {
            b.iter(|| {
                black_box(fly_guided(
                    black_box(&case),
                    &settings,
                    air,
                    &mut (),
                    &guided,
                ))
            })
        });
    }
    g.finish();

    let target = Target::along_track(0.0, 0.0, 0.0, 3.0e6, 0.0);
    let mut g = c.benchmark_group("apollo");
    let apollo_like = EntryVehicle::at_alpha(
        &reentry::physics::vehicle::Vehicle {
            name: "custom".into(),
            shape: reentry::physics::vehicle::Shape::Custom {
                c_d: 1.29,
                c_l: 0.387,
                area_m2: 12.02,
                nose_radius_m: 4.69,
            },
            mass_kg: 5_560.0,
            cp_max: 2.0,
            parachutes: Default::default(),
        },
        0.0,
    );
    for (name, vehicle, km) in [
        ("case_apollo_3000_km", case.vehicle, 3_000.0),
        ("case_apollo_like_2000_nmi", apollo_like, 3_704.0),
    ] {
        let flown = EntryCase { vehicle, ..case };
        let guided = Guided {
            law: Law::Apollo,
            settings: GuidanceSettings::default(),
            limits: ActuatorLimits::default(),
            target: Target::along_track(0.0, 0.0, 0.0, km * 1e3, 0.0),
            onboard: vehicle,
        };
        g.bench_function(name, |b| {
            b.iter(|| {
                black_box(fly_guided(
                    black_box(&flown),
                    &settings,
                    air,
                    &mut (),
                    &guided,
                ))
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("terminal-point");
    let gs = GuidanceSettings::default();
    let inputs = ReferenceInputs::for_target(
        &case.vehicle,
        &case.entry,
        case.bank_rad,
        &target,
        &gs,
        Planet::earth(settings.rotating_earth),
        air,
    );
    let reference = inputs.build().expect("the 3,000 km reference");
    let guided = Guided {
        law: Law::TerminalPoint(Some(&reference)),
        settings: gs,
        limits: ActuatorLimits::default(),
        target,
        onboard: case.vehicle,
    };
    g.bench_function("case_terminal_point_3000_km", |b| {
        b.iter(|| {
            black_box(fly_guided(
                black_box(&case),
                &settings,
                air,
                &mut (),
                &guided,
            ))
        })
    });
    g.sample_size(20);
    g.bench_function("reference_3000_km", |b| {
        b.iter(|| black_box(inputs.build()))
    });
    g.finish();
}

criterion_group!(kernel, benches, guided);
criterion_main!(kernel);
