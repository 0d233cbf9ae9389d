//! The entry kernel against independent references: the third-party AMAT run, converged
//! reference runs, conservation laws and analytic limits.

use crate::common::{rel, Fluids1976};
use reentry::dynamics::bank::BankProfile;
use reentry::dynamics::entry::{
    AeroConfig, EntryDynamics, EntryState, Planet, GAMMA, H, LAT, LON, N, PSI, V,
};
use reentry::integrate::{
    AdaptiveSettings, DormandPrince54, IntegratorChoice, OdeSystem, Propagator, State,
};
use reentry::kernel::{
    simulate, simulate_recorded, EntryCase, EntryInterface, EntryVehicle, KernelSettings, Phase,
    Status, TrajectoryRecorder,
};
use reentry::physics::atmosphere::standard_table;
use reentry::physics::density::DensityModel;
use reentry::physics::heating::Radiative;
use reentry::physics::vehicle::builtin;

/// The custom vehicle and entry of shared/reference/README.md.
fn amat_case() -> (EntryCase, KernelSettings) {
    let mut vehicle = EntryVehicle::at_alpha(&builtin("truncated-sphere").unwrap(), 0.0);
    vehicle.mass_kg = 9229.57;
    vehicle.reference_area_m2 = 17.7952;
    vehicle.c_d = 1.818;
    vehicle.c_l = 0.0557 * 1.818;
    vehicle.nose_radius_m = 5.745;
    // AMAT flies the capsule alone to the ground: no canopy ever opens.
    vehicle.drogue.deploy_mach = 0.0;
    vehicle.main.deploy_mach = 0.0;
    let case = EntryCase {
        vehicle,
        entry: EntryInterface {
            altitude_m: 120_000.0,
            velocity_m_s: 11_000.0,
            gamma_rad: (-6.13f64).to_radians(),
            heading_rad: 0.0,
            latitude_rad: 0.0,
            longitude_rad: 0.0,
        },
        bank_rad: 0.0,
    };
    let settings = KernelSettings {
        rotating_earth: false,
        heating_k: 1.7415e-4,
        ..KernelSettings::default()
    };
    (case, settings)
}

fn with_integrator(s: &KernelSettings, integrator: IntegratorChoice) -> KernelSettings {
    KernelSettings { integrator, ..*s }
}

fn adaptive(rtol: f64) -> IntegratorChoice {
    IntegratorChoice::Adaptive(AdaptiveSettings {
        rtol,
        ..AdaptiveSettings::default()
    })
}

#[test]
fn reproduces_amat_planar_reference() {
    // AMAT 2.3.0, planar, non-rotating, fluids 1976 atmosphere (shared/reference/README.md).
    let (case, settings) = amat_case();
    let r = simulate(&case, &settings, &Fluids1976);
    assert_eq!(r.status, Status::Landed, "{:?}", r.message);
    eprintln!(
        "AMAT case: g {} q {} Q {}",
        r.g_max_entry, r.peak_heat_rate_w_cm2, r.heat_load_j_cm2
    );
    assert!(r.drogue_time_s.is_none());
    // Achieved: 4.3e-7, 1.5e-6, 1.3e-6; the reference is printed to 5.2e-7, 3.5e-6, 4.7e-7.
    assert!(rel(r.g_max_entry, 9.57959) < 2e-6, "g {}", r.g_max_entry);
    assert!(
        rel(r.peak_heat_rate_w_cm2, 144.463) < 6e-6,
        "q {}",
        r.peak_heat_rate_w_cm2
    );
    assert!(
        rel(r.heat_load_j_cm2, 10653.68) < 5e-6,
        "Q {}",
        r.heat_load_j_cm2
    );
}

#[test]
fn amat_reference_time_to_10_km() {
    // AMAT: 331.012 s from the entry interface to h = 10 km.
    let (case, settings) = amat_case();
    let mut rec = TrajectoryRecorder::new(0.0);
    simulate_recorded(&case, &settings, &Fluids1976, &mut rec);
    let s = &rec.into_samples();
    let i = s.iter().position(|p| p.altitude_m <= 10_000.0).unwrap();
    let (a, b) = (&s[i - 1], &s[i]);
    let t10 = a.time_s
        + (a.altitude_m - 10_000.0) / (a.altitude_m - b.altitude_m) * (b.time_s - a.time_s);
    eprintln!("AMAT case: t(10 km) = {t10}");
    // Achieved 5.3e-5: the crossing is interpolated linearly between recorded steps.
    assert!(rel(t10, 331.012) < 1e-4, "t(10 km) = {t10}");
}

/// Converged references: RK4 at a small step and the adaptive method at a tight tolerance are
/// two independent discretisations; they must agree with each other, and the defaults with them.
#[test]
fn integrators_converge_to_the_same_answer() {
    let vehicle = EntryVehicle::at_alpha(
        &builtin("truncated-sphere").unwrap(),
        (-3.52f64).to_radians(),
    );
    let case = EntryCase {
        vehicle,
        entry: EntryInterface::default(),
        bank_rad: 0.0,
    };
    let base = KernelSettings::default();
    let air = standard_table();
    let rk4 = simulate(
        &case,
        &with_integrator(&base, IntegratorChoice::Rk4 { dt_s: 0.01 }),
        air,
    );
    let tight = simulate(&case, &with_integrator(&base, adaptive(1e-11)), air);
    let default = simulate(&case, &base, air);
    for r in [&rk4, &tight, &default] {
        assert_eq!(r.status, Status::Landed, "{:?}", r.message);
    }
    assert!(
        rel(rk4.heat_load_j_cm2, tight.heat_load_j_cm2) < 1e-6,
        "{} {}",
        rk4.heat_load_j_cm2,
        tight.heat_load_j_cm2
    );
    assert!(
        rel(rk4.g_max_entry, tight.g_max_entry) < 1e-5,
        "{} {}",
        rk4.g_max_entry,
        tight.g_max_entry
    );
    assert!(rel(default.heat_load_j_cm2, tight.heat_load_j_cm2) < 1e-4);
    assert!(rel(default.g_max_entry, tight.g_max_entry) < 1e-4);
    // Events of the two converged runs agree to better than 1 ms. The defaults locate theirs
    // as finely, on a trajectory that is itself off by its tolerance: within 1e-5 of the
    // event time (4 ms at the drogue deploy, 440 s in).
    for (a, b, tol) in [
        (rk4.drogue_time_s, tight.drogue_time_s, 1e-3),
        (rk4.main_time_s, tight.main_time_s, 1e-3),
        (default.drogue_time_s, tight.drogue_time_s, 1e-5 * 440.0),
        (default.main_time_s, tight.main_time_s, 1e-5 * 470.0),
    ] {
        assert!((a.unwrap() - b.unwrap()).abs() < tol, "{a:?} {b:?}");
    }
    assert!((rk4.splash_time_s.unwrap() - tight.splash_time_s.unwrap()).abs() < 1e-2);
}

#[test]
fn deploy_events_sit_on_their_mach_numbers() {
    let vehicle =
        EntryVehicle::at_alpha(&builtin("sphere-cone-60").unwrap(), (-5.0f64).to_radians());
    let case = EntryCase {
        vehicle,
        entry: EntryInterface::default(),
        bank_rad: 0.0,
    };
    let mut rec = TrajectoryRecorder::new(0.0);
    let r = simulate_recorded(
        &case,
        &KernelSettings::default(),
        standard_table(),
        &mut rec,
    );
    assert_eq!(r.status, Status::Landed);
    let samples = rec.into_samples();
    let first = |p: Phase| samples.iter().find(|s| s.phase == p).unwrap();
    // Mach changes by ~1e-2 per second here, so 1e-5 in Mach is ~1 ms in time.
    assert!((first(Phase::Drogue).mach - 1.0).abs() < 1e-5);
    assert!((first(Phase::Main).mach - 0.5).abs() < 1e-5);
    let last = samples.last().unwrap();
    assert!(
        last.altitude_m.abs() < 1e-3,
        "splash at h = {}",
        last.altitude_m
    );
}

/// Dynamic pressure at drogue deploy is ½ρ(Ma)² of the air at the deploy altitude, with M the
/// drogue's deploy Mach number (the air here a third-party 1976 standard atmosphere, not the
/// program's table); the peak dynamic pressure is the maximum of the flight's history sampled
/// every 10 ms (a peak is flat to second order: 10 ms off it changes it by ~1e-7), never below
/// a sample.
#[test]
fn dynamic_pressure_columns_are_the_air_s_and_the_history_s() {
    let vehicle =
        EntryVehicle::at_alpha(&builtin("sphere-cone-60").unwrap(), (-5.0f64).to_radians());
    let case = EntryCase {
        vehicle,
        entry: EntryInterface {
            heading_rad: 0.6,
            latitude_rad: 0.3,
            ..EntryInterface::default()
        },
        bank_rad: 0.0,
    };
    let mut rec = TrajectoryRecorder::new(0.01);
    let r = simulate_recorded(&case, &KernelSettings::default(), &Fluids1976, &mut rec);
    assert_eq!(r.status, Status::Landed);
    let m = r.mach_drogue.unwrap();
    assert!(
        (m - vehicle.drogue.deploy_mach).abs() < 1e-5,
        "Mach at drogue {m}"
    );
    let air = Fluids1976::state(r.drogue_altitude_m.unwrap());
    let v = vehicle.drogue.deploy_mach * air.speed_of_sound_m_s;
    let q = 0.5 * air.density_kg_m3 * v * v;
    assert!(
        rel(r.q_drogue_pa.unwrap(), q) < 3e-5,
        "{:?} vs {q}",
        r.q_drogue_pa
    );

    let samples = rec.into_samples();
    let (t_peak, q_peak) = samples
        .iter()
        .map(|s| (s.time_s, s.dynamic_pressure_pa))
        .fold((0.0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    assert!(
        r.q_max_pa >= q_peak * (1.0 - 1e-12),
        "{} < {q_peak}",
        r.q_max_pa
    );
    assert!(rel(r.q_max_pa, q_peak) < 1e-6, "{} vs {q_peak}", r.q_max_pa);
    assert!(
        (r.q_max_time_s - t_peak).abs() <= 0.01,
        "{} vs {t_peak}",
        r.q_max_time_s
    );
    assert!(r.q_max_time_s < r.drogue_time_s.unwrap());

    // The envelope: none stated, none judged; the deploy's q just inside or just outside a
    // stated limit, and a Mach limit below the deploy Mach.
    assert_eq!(r.drogue_in_envelope, None);
    let q = r.q_drogue_pa.unwrap();
    let with = |mach: Option<f64>, q_pa: Option<f64>| {
        let mut c = case;
        c.vehicle.drogue.max_deploy_mach = mach;
        c.vehicle.drogue.max_deploy_q_pa = q_pa;
        simulate(&c, &KernelSettings::default(), &Fluids1976).drogue_in_envelope
    };
    assert_eq!(with(None, Some(q * 1.001)), Some(true));
    assert_eq!(with(None, Some(q * 0.999)), Some(false));
    assert_eq!(with(Some(m * 0.99), None), Some(false));
    assert_eq!(with(Some(m * 1.01), Some(q * 1.001)), Some(true));
}

/// No air: Eqs. 7–12 must conserve the Jacobi integral ½V² − μ/r − ½ω²r²cos²φ of the rotating
/// frame (Coriolis does no work), and with ω = 0 the angular momentum r V cos γ too.
struct Vacuum;
impl DensityModel for Vacuum {
    fn density(&self, _: f64) -> f64 {
        0.0
    }
    fn density_and_sound_speed(&self, _: f64) -> (f64, f64) {
        (0.0, 300.0)
    }
}

fn vacuum_dynamics(rotating: bool) -> EntryDynamics<'static, Vacuum> {
    EntryDynamics {
        planet: Planet::earth(rotating),
        density: &Vacuum,
        mass_kg: 1000.0,
        aero: AeroConfig {
            cd_area_m2: 1.0,
            cl_area_m2: 0.5,
            bank: BankProfile::constant(0.0),
            canopy: None,
        },
        heat_coeff: 0.0,
        radiative: Radiative::NONE,
    }
}

fn propagate<S: OdeSystem<N>>(sys: &S, y0: EntryState, t_end: f64) -> EntryState {
    let atol = State::<N>::from([1e-6, 1e-12, 1e-12, 1e-6, 1e-12, 1e-12, 1e-6, 1e-6]);
    let mut p = DormandPrince54::new(
        AdaptiveSettings {
            rtol: 1e-12,
            ..AdaptiveSettings::default()
        },
        atol,
    );
    let (mut t, mut y) = (0.0, y0);
    while t < t_end {
        let s = p.step(sys, t, &y, t_end).unwrap();
        t = s.t1();
        y = s.y1;
    }
    y
}

/// Local up, east and north unit vectors at (lat, lon) in the Earth-fixed frame.
fn basis(
    lat: f64,
    lon: f64,
) -> (
    nalgebra::Vector3<f64>,
    nalgebra::Vector3<f64>,
    nalgebra::Vector3<f64>,
) {
    use nalgebra::Vector3;
    let up = Vector3::new(lat.cos() * lon.cos(), lat.cos() * lon.sin(), lat.sin());
    let east = Vector3::new(-lon.sin(), lon.cos(), 0.0);
    let north = Vector3::new(-lat.sin() * lon.cos(), -lat.sin() * lon.sin(), lat.cos());
    (up, east, north)
}

#[test]
fn vacuum_flight_conserves_the_jacobi_integral() {
    let planet = Planet::earth(true);
    let w = planet.omega_rad_s;
    let jacobi = |y: &EntryState| {
        let r = planet.radius_m + y[H];
        0.5 * y[V] * y[V] - planet.mu_m3_s2 / r - 0.5 * w * w * r * r * y[LAT].cos().powi(2)
    };
    let y0 = EntryState::from([7600.0, 0.05, 0.7, 300_000.0, 0.3, 0.4, 0.0, 0.0]);
    let y1 = propagate(&vacuum_dynamics(true), y0, 3000.0);
    assert!(((jacobi(&y1) - jacobi(&y0)) / jacobi(&y0)).abs() < 1e-10);
    assert!(
        (y1[LAT] - y0[LAT]).abs() > 0.1,
        "the test must actually move"
    );
}

#[test]
fn vacuum_flight_without_rotation_conserves_energy_and_angular_momentum() {
    let planet = Planet::earth(false);
    let y0 = EntryState::from([7600.0, 0.05, 0.7, 300_000.0, 0.3, 0.4, 0.0, 0.0]);
    let y1 = propagate(&vacuum_dynamics(false), y0, 3000.0);
    let energy = |y: &EntryState| 0.5 * y[V] * y[V] - planet.mu_m3_s2 / (planet.radius_m + y[H]);
    let ang = |y: &EntryState| (planet.radius_m + y[H]) * y[V] * y[GAMMA].cos();
    assert!(rel(energy(&y1), energy(&y0)) < 1e-10);
    assert!(rel(ang(&y1), ang(&y0)) < 1e-10);
    // Motion stays in the initial orbital plane: the plane's normal n = r × v is fixed.
    let normal = |y: &EntryState| {
        let (lat, lon, psi, g) = (y[LAT], y[LON], y[PSI], y[GAMMA]);
        let (up, east, north) = basis(lat, lon);
        let v = up * g.sin() + (east * psi.cos() + north * psi.sin()) * g.cos();
        up.cross(&v).normalize()
    };
    assert!((normal(&y1) - normal(&y0)).norm() < 1e-9);
}

/// The rotating-frame equations against a propagation in the inertial frame: the same vacuum
/// arc, flown as a Cartesian two-body problem and transformed back, must land on the same
/// latitude, longitude, speed, γ and ψ. This checks every Coriolis and centrifugal term.
#[test]
fn rotating_frame_matches_inertial_two_body() {
    use nalgebra::Vector3;
    let planet = Planet::earth(true);
    let w = planet.omega_rad_s;
    let y0 = EntryState::from([7400.0, 0.02, 0.9, 250_000.0, 0.2, 0.3, 0.0, 0.0]);
    let t_end = 2500.0;
    let y1 = propagate(&vacuum_dynamics(true), y0, t_end);

    // Inertial frame coincident with the Earth-fixed one at t = 0.
    let (up, east, north) = basis(y0[LAT], y0[LON]);
    let r0 = up * (planet.radius_m + y0[H]);
    let v_rel = up * (y0[V] * y0[GAMMA].sin())
        + (east * y0[PSI].cos() + north * y0[PSI].sin()) * (y0[V] * y0[GAMMA].cos());
    let omega = Vector3::new(0.0, 0.0, w);
    let v0 = v_rel + omega.cross(&r0);
    struct TwoBody(f64);
    impl OdeSystem<6> for TwoBody {
        fn rhs(&self, _t: f64, y: &State<6>) -> State<6> {
            let r = Vector3::new(y[0], y[1], y[2]);
            let a = r * (-self.0 / r.norm().powi(3));
            State::<6>::from([y[3], y[4], y[5], a.x, a.y, a.z])
        }
    }
    let mut p = DormandPrince54::new(
        AdaptiveSettings {
            rtol: 1e-12,
            ..AdaptiveSettings::default()
        },
        State::<6>::from_element(1e-6),
    );
    let (mut t, mut y) = (0.0, State::<6>::from([r0.x, r0.y, r0.z, v0.x, v0.y, v0.z]));
    while t < t_end {
        let s = p.step(&TwoBody(planet.mu_m3_s2), t, &y, t_end).unwrap();
        t = s.t1();
        y = s.y1;
    }
    // Back to the Earth-fixed frame rotated by ω t.
    let (c, s) = ((w * t_end).cos(), (w * t_end).sin());
    let rot = |v: Vector3<f64>| Vector3::new(c * v.x + s * v.y, -s * v.x + c * v.y, v.z);
    let r_i = Vector3::new(y[0], y[1], y[2]);
    let v_i = Vector3::new(y[3], y[4], y[5]);
    let r_f = rot(r_i);
    let v_f = rot(v_i - omega.cross(&r_i));
    let lat = (r_f.z / r_f.norm()).asin();
    let lon = r_f.y.atan2(r_f.x);
    let (up, east, north) = basis(lat, lon);
    let speed = v_f.norm();
    let gamma = (v_f.dot(&up) / speed).asin();
    let psi = v_f.dot(&north).atan2(v_f.dot(&east));
    assert!((lat - y1[LAT]).abs() < 1e-8, "lat {lat} vs {}", y1[LAT]);
    assert!((lon - y1[LON]).abs() < 1e-8, "lon {lon} vs {}", y1[LON]);
    assert!(rel(speed, y1[V]) < 1e-9);
    assert!((gamma - y1[GAMMA]).abs() < 1e-8);
    assert!((psi - y1[PSI]).abs() < 1e-8);
    assert!((r_f.norm() - planet.radius_m - y1[H]).abs() < 1e-3);
}

#[test]
fn zero_angle_of_attack_gives_no_lift() {
    for name in ["sphere-cone-45", "sphere-cone-60", "truncated-sphere"] {
        let v = EntryVehicle::at_alpha(&builtin(name).unwrap(), 0.0);
        assert_eq!(v.c_l, 0.0, "{name}");
    }
}

#[test]
fn shallow_lifting_entry_skips_out_and_steep_one_exceeds_the_limit() {
    let vehicle = EntryVehicle::at_alpha(
        &builtin("truncated-sphere").unwrap(),
        (-8.0f64).to_radians(),
    );
    let air = standard_table();
    let s = KernelSettings::default();
    let shallow = EntryCase {
        vehicle,
        entry: EntryInterface {
            gamma_rad: (-3.0f64).to_radians(),
            ..EntryInterface::default()
        },
        bank_rad: 0.0,
    };
    let r = simulate(&shallow, &s, air);
    assert_eq!(r.status, Status::SkipOut, "{r:?}");
    assert!(!r.survivable);
    let steep = EntryCase {
        entry: EntryInterface {
            gamma_rad: (-12.0f64).to_radians(),
            ..EntryInterface::default()
        },
        ..shallow
    };
    let r = simulate(&steep, &s, air);
    assert_eq!(r.status, Status::Landed);
    assert!(r.g_max_entry > 9.0 && !r.survivable);
}

#[test]
fn time_limit_is_a_status() {
    let vehicle = EntryVehicle::at_alpha(&builtin("truncated-sphere").unwrap(), 0.0);
    let case = EntryCase {
        vehicle,
        entry: EntryInterface::default(),
        bank_rad: 0.0,
    };
    let s = KernelSettings {
        max_time_s: 100.0,
        ..KernelSettings::default()
    };
    let r = simulate(&case, &s, standard_table());
    assert_eq!(r.status, Status::TimeLimit);
    assert!(r.message.is_some());
    assert!((r.final_time_s - 100.0).abs() < 1e-9);
}

/// Every case over a wide sweep ends with a status and finite numbers.
#[test]
fn sweep_never_hangs_panics_or_returns_nan() {
    let air = standard_table();
    for name in ["sphere-cone-45", "sphere-cone-60", "truncated-sphere"] {
        let veh = builtin(name).unwrap();
        for alpha in [-30.0f64, -10.0, -3.0, 0.0, 5.0, 20.0] {
            for gamma in [-89.0f64, -30.0, -8.0, -6.0, -4.0, -1.0, 0.0, 2.0] {
                for v in [2_000.0, 7_800.0, 11_000.0, 13_000.0] {
                    let case = EntryCase {
                        vehicle: EntryVehicle::at_alpha(&veh, alpha.to_radians()),
                        entry: EntryInterface {
                            velocity_m_s: v,
                            gamma_rad: gamma.to_radians(),
                            heading_rad: 0.6,
                            latitude_rad: 0.5,
                            ..EntryInterface::default()
                        },
                        bank_rad: 0.3,
                    };
                    let r = simulate(&case, &KernelSettings::default(), air);
                    let json = serde_json::to_string(&r).unwrap();
                    assert!(!json.contains("NaN") && !json.contains("inf"), "{json}");
                    for x in [
                        r.g_max,
                        r.g_max_entry,
                        r.heat_load_j_cm2,
                        r.peak_heat_rate_w_cm2,
                        r.tps_fraction_pct,
                    ] {
                        assert!(x.is_finite() && x >= 0.0);
                    }
                    if r.status == Status::Landed {
                        assert!(r.splash_latitude_deg.is_some() && r.downrange_km.is_some());
                    } else {
                        assert!(r.message.is_some());
                    }
                }
            }
        }
    }
}

/// The default settings against a converged reference (rtol 1e-11) over the paper's vehicles
/// and the corridor: heat load within 1e-5, g_max_entry within 1e-4 (the performance targets
/// are only worth meeting at this accuracy). The γ grid is fine enough (0.1°) to hold steep
/// entries whose g history has two maxima, one each side of the stratopause kink at 47 km.
#[test]
fn default_settings_are_within_the_accuracy_targets() {
    let air = standard_table();
    let tight = with_integrator(&KernelSettings::default(), adaptive(1e-11));
    let mut worst = (0.0f64, 0.0f64);
    let mut landed = 0;
    for name in ["sphere-cone-45", "sphere-cone-60", "truncated-sphere"] {
        let veh = builtin(name).unwrap();
        for alpha in [-8.0f64, -6.0, -3.52, -2.0, 0.0] {
            for gamma in (0..=20).map(|i| -7.6 + 0.1 * f64::from(i)) {
                let case = EntryCase {
                    vehicle: EntryVehicle::at_alpha(&veh, alpha.to_radians()),
                    entry: EntryInterface {
                        gamma_rad: gamma.to_radians(),
                        ..EntryInterface::default()
                    },
                    bank_rad: 0.0,
                };
                let a = simulate(&case, &KernelSettings::default(), air);
                let b = simulate(&case, &tight, air);
                assert_eq!(a.status, b.status, "{name} {alpha} {gamma}");
                // A skip-out ends at another entry; the targets are for the entries that land.
                if a.status != Status::Landed {
                    continue;
                }
                landed += 1;
                let eq = rel(a.heat_load_j_cm2, b.heat_load_j_cm2);
                let eg = rel(a.g_max_entry, b.g_max_entry);
                worst = (worst.0.max(eq), worst.1.max(eg));
                assert!(eq < 1e-5, "{name} {alpha} {gamma}: heat load off by {eq:e}");
                assert!(
                    eg < 1e-4,
                    "{name} {alpha} {gamma}: g_max_entry off by {eg:e}"
                );
            }
        }
    }
    assert!(landed > 200, "only {landed} of 315 cases landed");
    eprintln!(
        "default vs converged over {landed} landed cases: worst heat load {:.2e}, worst \
         g_max_entry {:.2e}",
        worst.0, worst.1
    );
}

#[test]
fn a_sink_can_end_or_fail_a_case_and_the_row_says_why() {
    use reentry::integrate::driver::Sink;
    use reentry::kernel::TrajectorySample;
    use reentry::physics::atmosphere::standard_table;
    /// Takes `n` samples, then answers `stop` (Ok(false)) or an error.
    struct Until {
        n: usize,
        fail: bool,
        seen: usize,
    }
    impl Sink<TrajectorySample> for Until {
        type Error = String;
        fn record(&mut self, _s: TrajectorySample) -> Result<bool, String> {
            self.seen += 1;
            match (self.seen < self.n, self.fail) {
                (true, _) => Ok(true),
                (false, false) => Ok(false),
                (false, true) => Err("disk full".into()),
            }
        }
    }
    let vehicle = reentry::physics::vehicle::builtin("truncated-sphere").unwrap();
    let case = EntryCase {
        vehicle: EntryVehicle::at_alpha(&vehicle, (-3.52f64).to_radians()),
        entry: EntryInterface::default(),
        bank_rad: 0.0,
    };
    for fail in [false, true] {
        let mut sink = Until {
            n: 5,
            fail,
            seen: 0,
        };
        let r = simulate_recorded(
            &case,
            &KernelSettings::default(),
            standard_table(),
            &mut sink,
        );
        assert_eq!(r.status, Status::Failed);
        assert_eq!(sink.seen, 5, "no sample offered after the sink's verdict");
        let m = r.message.unwrap();
        if fail {
            assert_eq!(m, "the trajectory sink failed: disk full");
        } else {
            assert_eq!(m, "the trajectory sink ended the flight");
        }
        // Stopped at the fifth sample, long before splashdown.
        assert!(
            r.final_time_s < 60.0 && r.splash_time_s.is_none(),
            "{}",
            r.final_time_s
        );
    }
}

/// A time history sampled every Δ of flight time has a sample at every multiple of Δ up to
/// the splashdown, whatever the integrator's steps (about 6 s long in the entry, 160 s in the
/// quasi-steady descent), plus the deploy events and the splashdown; and the interpolated
/// states are the flight's: against a run at rtol 1e-10 sampled the same way, and ½ρV² is the
/// dynamic pressure of the standard atmosphere at the sample's altitude.
#[test]
fn a_time_history_is_sampled_at_its_interval() {
    let case = EntryCase {
        vehicle: EntryVehicle::at_alpha(&builtin("truncated-sphere").unwrap(), -0.0614),
        entry: EntryInterface {
            gamma_rad: f64::to_radians(-6.3),
            heading_rad: f64::to_radians(50.0),
            latitude_rad: f64::to_radians(-25.0),
            longitude_rad: f64::to_radians(150.0),
            ..EntryInterface::default()
        },
        bank_rad: 0.3,
    };
    let fly = |rtol: f64, dt: f64| {
        let k = with_integrator(&KernelSettings::default(), adaptive(rtol));
        let mut rec = TrajectoryRecorder::new(dt);
        let r = simulate_recorded(&case, &k, standard_table(), &mut rec);
        assert_eq!(r.status, Status::Landed);
        (r, rec.into_samples())
    };
    let (r, s) = fly(3e-7, 2.0);
    let splash = r.splash_time_s.unwrap();
    let on_grid: Vec<f64> = s
        .iter()
        .map(|x| x.time_s)
        .filter(|t| (t / 2.0 - (t / 2.0).round()).abs() < 1e-9)
        .collect();
    let expected = (splash / 2.0).floor() as usize + 1;
    assert_eq!(on_grid.len(), expected, "grid samples up to {splash} s");
    for (k, t) in on_grid.iter().enumerate() {
        assert!((t - 2.0 * k as f64).abs() < 1e-9, "sample {k} at {t} s");
    }
    // Off the grid: only the two deploy events and the splashdown.
    let off: Vec<f64> = s
        .iter()
        .map(|x| x.time_s)
        .filter(|t| (t / 2.0 - (t / 2.0).round()).abs() >= 1e-9)
        .collect();
    let events = [r.drogue_time_s.unwrap(), r.main_time_s.unwrap(), splash];
    assert_eq!(off.len(), 3, "{off:?}");
    for (a, b) in off.iter().zip(events) {
        assert!((a - b).abs() < 1e-9, "{off:?} {events:?}");
    }
    assert!(s
        .windows(2)
        .all(|w| w[1].time_s > w[0].time_s || w[1].phase != w[0].phase));
    // The same times at rtol 1e-10: the interpolated states agree to the flight's accuracy.
    let (_, tight) = fly(1e-10, 2.0);
    let mut worst = 0.0f64;
    for a in s.iter().filter(|x| x.phase == Phase::Entry) {
        let Some(b) = tight.iter().find(|b| (b.time_s - a.time_s).abs() < 1e-9) else {
            continue;
        };
        worst = worst.max((a.altitude_m - b.altitude_m).abs());
    }
    assert!(worst < 20.0, "altitude {worst} m from the converged run");
    for x in &s {
        let rho = standard_table().density(x.altitude_m);
        let q = 0.5 * rho * x.velocity_m_s * x.velocity_m_s;
        assert!(
            (x.dynamic_pressure_pa - q).abs() <= 1e-9 * q.max(1.0),
            "{x:?}"
        );
    }
}
