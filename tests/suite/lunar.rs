//! The lunar-return phase: conservation laws and Kepler in the two-body limit, the patched
//! conics of Eqs. 2–3 from the constants, the inertial → Earth-relative hand-over against a
//! hand-worked case, statuses instead of hangs, and the shipped mission.

use std::path::Path;
use std::process::Command;

use nalgebra::Vector3;
use reentry::dynamics::cislunar::{position, state, velocity, CislunarDynamics};
use reentry::integrate::{AdaptiveSettings, DormandPrince54, Propagator, State};
use reentry::kernel::Status;
use reentry::mission::conics::{eq3_burn_time_s, PatchedConicInputs};
use reentry::mission::flight::{fly, CisPhase, FlightStatus, StopAt};
use reentry::mission::handover::entry_interface;
use reentry::mission::spec::{load_mission_spec, parse_mission_spec};
use reentry::mission::{environment, moon_table, run_mission};
use reentry::physics::constants::{EARTH_MU_M3_S2, EARTH_OMEGA_RAD_S, EARTH_RADIUS_M};
use reentry::physics::ephemeris::{HermiteTable, MeeusMoon};
use reentry::physics::gravity::{EarthMoonGravity, MOON_RADIUS_M};
use reentry::physics::mass::MassInputs;
use reentry::physics::time::{EarthOrientation, Epoch};

fn spec_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("campaigns/lunar-return.toml")
}

fn moon() -> HermiteTable {
    let t0 = Epoch::parse_utc("2026-03-26").unwrap().tdb_seconds();
    HermiteTable::sample(&MeeusMoon, t0 - 86_400.0, t0 + 20.0 * 86_400.0, 3600.0)
}

/// Propagates `y0` with the given gravity for `duration` s, calling `check` at every step end.
fn propagate(
    gravity: EarthMoonGravity,
    y0: State<7>,
    duration: f64,
    mut check: impl FnMut(f64, &State<7>),
) -> State<7> {
    let table = moon();
    let sys = CislunarDynamics {
        gravity,
        moon: &table,
        epoch_tdb_s: table.span().0 + 86_400.0,
        thrust: None,
    };
    let settings = AdaptiveSettings {
        rtol: 1e-12,
        h_max_s: 600.0,
        h_min_s: 1e-9,
        max_steps: 1_000_000,
    };
    let atol = State::<7>::from([1e-4, 1e-4, 1e-4, 1e-7, 1e-7, 1e-7, 1e-6]);
    let mut prop = DormandPrince54::new(settings, atol);
    let (mut t, mut y) = (0.0, y0);
    while t < duration {
        let s = prop.step(&sys, t, &y, duration).unwrap();
        t = s.t1();
        y = s.y1;
        check(t, &y);
    }
    y
}

fn two_body() -> EarthMoonGravity {
    EarthMoonGravity {
        earth_j2: 0.0,
        moon_mu: 0.0,
        ..EarthMoonGravity::default()
    }
}

#[test]
fn two_body_limit_conserves_energy_and_angular_momentum() {
    // An Earth-return-like ellipse: perigee 6700 km, apogee 300,000 km, inclined 28°.
    let (rp, ra) = (6.7e6, 3.0e8);
    let a = 0.5 * (rp + ra);
    let vp = (EARTH_MU_M3_S2 * (2.0 / rp - 1.0 / a)).sqrt();
    let inc = 28f64.to_radians();
    let r0 = Vector3::new(rp, 0.0, 0.0);
    let v0 = Vector3::new(0.0, vp * inc.cos(), vp * inc.sin());
    let energy =
        |y: &State<7>| 0.5 * velocity(y).norm_squared() - EARTH_MU_M3_S2 / position(y).norm();
    let e0 = energy(&state(&r0, &v0, 1.0));
    let h0 = r0.cross(&v0);
    let (mut de, mut dh) = (0.0f64, 0.0f64);
    propagate(two_body(), state(&r0, &v0, 1.0), 10.0 * 86_400.0, |_, y| {
        de = de.max(((energy(y) - e0) / e0).abs());
        dh = dh.max((position(y).cross(&velocity(y)) - h0).norm() / h0.norm());
    });
    assert!(de < 1e-9, "relative energy drift {de}");
    assert!(dh < 1e-9, "relative angular momentum drift {dh}");
}

#[test]
fn a_kepler_orbit_returns_to_its_start_after_one_period() {
    // a = 20,000 km, e = 0.3: T = 2π √(a³/μ) (Kepler's third law).
    let (a, e) = (2.0e7, 0.3);
    let rp = a * (1.0 - e);
    let vp = (EARTH_MU_M3_S2 * (1.0 + e) / rp).sqrt();
    let period = std::f64::consts::TAU * (a * a * a / EARTH_MU_M3_S2).sqrt();
    let y0 = state(
        &Vector3::new(0.0, rp, 0.0),
        &Vector3::new(-vp, 0.0, 0.0),
        1.0,
    );
    let y1 = propagate(two_body(), y0, period, |_, _| {});
    let dr = (position(&y1) - position(&y0)).norm();
    let dv = (velocity(&y1) - velocity(&y0)).norm();
    assert!(dr < 0.05, "position error after one period {dr} m");
    assert!(dv < 1e-5, "velocity error {dv} m/s");
}

#[test]
fn with_j2_the_energy_and_the_polar_angular_momentum_are_conserved() {
    let g = EarthMoonGravity {
        moon_mu: 0.0,
        ..EarthMoonGravity::default()
    };
    let r0 = Vector3::new(7.0e6, 0.0, 0.0);
    let v0 = Vector3::new(0.0, 6.0e3, 4.5e3);
    let energy = |y: &State<7>| 0.5 * velocity(y).norm_squared() + g.earth_potential(&position(y));
    let y0 = state(&r0, &v0, 1.0);
    let (e0, hz0) = (energy(&y0), r0.cross(&v0).z);
    let (mut de, mut dhz) = (0.0f64, 0.0f64);
    let y1 = propagate(g, y0, 2.0 * 86_400.0, |_, y| {
        de = de.max(((energy(y) - e0) / e0).abs());
        dhz = dhz.max(((position(y).cross(&velocity(y)).z - hz0) / hz0).abs());
    });
    assert!(de < 1e-8 && dhz < 1e-8, "{de} {dhz}");
    // ... while the orbit plane precesses (J2 is on): the full angular momentum turns.
    let h1 = position(&y1).cross(&velocity(&y1));
    assert!(h1.angle(&r0.cross(&v0)) > 1e-3);
}

#[test]
fn patched_conics_reproduce_eq2_and_eq3_from_the_constants() {
    // Hand calculation with μ_E = 398600.4418 km³/s², μ_M = 4902.8 km³/s², R_E = 6378.137 km,
    // R_M = 1737.4 km, R_EM = 384,400 km, r_p = R_E + 120 km = 6498.137 km, r₀ = 1837.4 km:
    //   v_a = √(2 μ_E r_p / (R_EM (R_EM + r_p))) = 0.185677 km/s, v_M = √(μ_E/R_EM) = 1.018298 km/s
    //   v_∞ = 0.832621 km/s, v_hyp = √(v_∞² + 2 μ_M/r₀) = 2.455593 km/s, v_c = 1.633503 km/s
    //   ΔV = 0.822090 km/s — the paper prints 0.8227 km/s (Eq. 2): 0.6 m/s apart, which is the
    //   unstated Earth–Moon distance (0.8227 needs R_EM ≈ 382,000 km) or constants.
    let c = PatchedConicInputs::default().solve();
    assert!(
        (c.apogee_speed_m_s - 185.677).abs() < 0.01,
        "{}",
        c.apogee_speed_m_s
    );
    assert!(
        (c.v_infinity_m_s - 832.621).abs() < 0.01,
        "{}",
        c.v_infinity_m_s
    );
    assert!((c.dv_m_s - 822.090).abs() < 0.01, "{}", c.dv_m_s);
    assert!(
        (c.dv_m_s - 822.7).abs() < 1.0,
        "Eq. 2 printed 0.8227 km/s; ours {}",
        c.dv_m_s
    );
    // Eq. 3 with the OMS engine (26689.3 N) and the stack of Eq. 20 (23053.8 kg):
    // t = 1000 · 0.8227 · 23053.8 / 26689.3 = 710.64 s with the printed ΔV.
    let m = MassInputs::default().chain().total_kg;
    let t = eq3_burn_time_s(c.dv_m_s, m, 26_689.3);
    assert!((t - 710.64).abs() < 1.0, "{t}");
    assert!((eq3_burn_time_s(822.7, 23_053.8, 26_689.3) - 710.64).abs() < 0.01);
}

#[test]
fn hand_over_matches_a_hand_worked_case() {
    // At UT1 = J2000.0 the Earth rotation angle is θ = 280.46061837504° (IERS). Take the point
    // over (0° N, 0° E) at 120 km: r = 6498137 m along the Earth-fixed x axis, which in the
    // GCRS (rotation angle only) is r (cos θ, sin θ, 0). Give it the Earth-relative velocity
    // up −1000, east 10000, north 2000 m/s; the inertial velocity adds ω r = 473.8517 m/s east:
    //   v = −1000 x̂_f + 10473.8517 ŷ_f + 2000 ẑ,  x̂_f = (cos θ, sin θ, 0), ŷ_f = (−sin θ, cos θ, 0).
    // By hand: V = √(1000² + 10000² + 2000²) = 10246.951 m/s, γ = asin(−1000/V) = −5.6005°,
    // ψ = atan2(2000, 10000) = 11.3099°, φ = 0, θ = 0, h = 120 km.
    let theta = 280.460_618_375_04f64.to_radians();
    let r = EARTH_RADIUS_M + 120e3;
    let (xf, yf) = (
        Vector3::new(theta.cos(), theta.sin(), 0.0),
        Vector3::new(-theta.sin(), theta.cos(), 0.0),
    );
    let wr = EARTH_OMEGA_RAD_S * r;
    assert!((wr - 473.8517).abs() < 1e-3);
    let v = xf * -1000.0 + yf * (10_000.0 + wr) + Vector3::z() * 2000.0;
    // The rotation angle only: at J2000 UT1 (≈ UTC) it is the published constant.
    let epoch = Epoch::parse_utc("2000-01-01T12:00").unwrap();
    let ei = entry_interface(&(xf * r), &v, epoch, EarthOrientation::RotationAngleOnly);
    assert!((ei.altitude_m - 120e3).abs() < 1e-6);
    assert!(
        (ei.velocity_m_s - 10_246.951).abs() < 1e-3,
        "{}",
        ei.velocity_m_s
    );
    assert!((ei.gamma_rad.to_degrees() + 5.6005).abs() < 1e-4);
    assert!((ei.heading_rad.to_degrees() - 11.3099).abs() < 1e-4);
    assert!(ei.latitude_rad.abs() < 1e-12 && ei.longitude_rad.abs() < 1e-12);

    // 30° N, 45° E: the local frame turns with the point; due north at 7 km/s, level flight.
    let (lat, lon) = (30f64.to_radians(), 45f64.to_radians());
    let up_f = Vector3::new(lat.cos() * lon.cos(), lat.cos() * lon.sin(), lat.sin());
    let north_f = Vector3::new(-lat.sin() * lon.cos(), -lat.sin() * lon.sin(), lat.cos());
    let to_gcrs = |u: Vector3<f64>| xf * u.x + yf * u.y + Vector3::z() * u.z;
    let rr = up_f * r;
    let w = Vector3::new(0.0, 0.0, EARTH_OMEGA_RAD_S);
    let v_in = to_gcrs(north_f * 7000.0 + w.cross(&rr));
    let ei = entry_interface(
        &to_gcrs(rr),
        &v_in,
        epoch,
        EarthOrientation::RotationAngleOnly,
    );
    assert!((ei.latitude_rad - lat).abs() < 1e-12 && (ei.longitude_rad - lon).abs() < 1e-12);
    assert!((ei.velocity_m_s - 7000.0).abs() < 1e-6 && ei.gamma_rad.abs() < 1e-12);
    assert!((ei.heading_rad.to_degrees() - 90.0).abs() < 1e-9);
}

#[test]
fn a_spacecraft_falling_onto_the_moon_gets_a_status() {
    let spec = parse_mission_spec("[correction]\ndv_m_s = 0.0\n", Path::new("x.toml")).unwrap();
    let table = moon_table(&spec).unwrap();
    let env = environment(&spec, &table);
    let (rm, vm) = env.moon_state(0.0);
    // At rest relative to the Moon, 20,000 km above it on the Earth side: it falls in.
    let y0 = state(&(rm * (1.0 - 2.0e7 / rm.norm())), &vm, 10_000.0);
    let end = fly(
        &env,
        0.0,
        y0,
        CisPhase::Coast,
        &[],
        StopAt::EntryInterface,
        60.0,
        &mut (),
    );
    assert_eq!(end.status, FlightStatus::MoonImpact);
    let rel = position(&end.y) - env.moon_state(end.t).0;
    assert!((rel.norm() - MOON_RADIUS_M).abs() < 1.0);
}

#[test]
fn the_shipped_mission_reaches_the_entry_interface_and_lands() {
    let spec = load_mission_spec(&spec_path()).unwrap();
    let o = run_mission(&spec, &mut |_| {}).unwrap();
    let e = o.entry.expect("reaches the entry interface");
    // The correction burn is solved for the spec's target γ (−6.13°, Section VI.B) by a
    // bracketed root search to 1e-6 m/s in ΔV: dγ/dΔV ≈ −0.14°/(m/s) (Fig. 7), so γ lands
    // within about 1e-7°.
    let gamma = e.gamma_rad.to_degrees();
    assert!(
        (gamma - spec.target_gamma_rad.to_degrees()).abs() < 1e-6,
        "γ = {gamma}"
    );
    assert!((spec.target_gamma_rad.to_degrees() + 6.13).abs() < 1e-12);
    assert!((e.altitude_m - 120e3).abs() < 1e-3);
    // Lunar-return entry speed: between the parabolic-minus-Moon-energy 10.4 and 11.2 km/s.
    assert!(
        (10_300.0..11_200.0).contains(&e.velocity_m_s),
        "{}",
        e.velocity_m_s
    );
    let r = o.entry_result.as_ref().unwrap();
    assert_eq!(r.status, Status::Landed);
    assert!(r.splash_latitude_deg.is_some());
    // The escape burn sits where the patched-conic hyperbola's asymptote points backwards
    // along the Moon's track: argument of latitude 180° − acos(−1/e), within a few degrees
    // (the finite burn and the Earth's pull move it).
    let u_theory = 180.0 - o.conic.asymptote_true_anomaly_rad.to_degrees();
    assert!(
        (o.escape_phase_rad.to_degrees() - u_theory).abs() < 5.0,
        "{}",
        o.escape_phase_rad.to_degrees()
    );
    // Mass: the stack burns propellant; the entry is flown with the crew module alone.
    assert!(o.flight.y[6] < spec.stack_mass_kg && o.flight.y[6] > spec.entry_mass_kg);
}

#[test]
fn the_guided_mission_lands_at_its_target() {
    // The shipped guided mission: its target is 3,000 km down the entry track of the entry
    // interface the mission reaches; then the same mission to a fixed point.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("campaigns/lunar-return-guided.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let geo = text.replace(
        "target = { downrange_km = 3000.0 }",
        "target = { latitude_deg = -26.0, longitude_deg = 160.0 }",
    );
    assert_ne!(geo, text);
    // The haversine distance, km, written out here rather than taken from the library.
    let km = |(la1, lo1): (f64, f64), (la2, lo2): (f64, f64)| {
        let (p1, p2) = (la1.to_radians(), la2.to_radians());
        let (dp, dl) = (p2 - p1, (lo2 - lo1).to_radians());
        let a = (dp / 2.0).sin().powi(2) + p1.cos() * p2.cos() * (dl / 2.0).sin().powi(2);
        2.0 * a.sqrt().asin() * EARTH_RADIUS_M / 1e3
    };
    for (spec_text, along_track) in [(text, true), (geo, false)] {
        let spec = parse_mission_spec(&spec_text, &path).unwrap();
        let o = run_mission(&spec, &mut |_| {}).unwrap();
        let r = o.entry_result.as_ref().unwrap();
        let g = o.entry_guidance.as_ref().expect("a guided entry");
        let e = o.entry.unwrap();
        assert_eq!(r.status, Status::Landed, "{:?}", r.message);
        let target = (g.target_latitude_deg, g.target_longitude_deg);
        let entry = (e.latitude_rad.to_degrees(), e.longitude_rad.to_degrees());
        if along_track {
            assert!((km(entry, target) - 3000.0).abs() < 1e-6, "{target:?}");
        } else {
            assert_eq!(target, (-26.0, 160.0));
        }
        let splash = (
            r.splash_latitude_deg.unwrap(),
            r.splash_longitude_deg.unwrap(),
        );
        let miss = km(splash, target);
        // Measured: 0.71 km (3,000 km down the track) and 0.55 km (the fixed point).
        assert!(miss < 1.0, "missed by {miss} km");
        assert!((g.miss_km.unwrap() - miss).abs() < 1e-6);
        assert!(r.g_max_entry < 9.0, "{} g", r.g_max_entry);
    }
}

#[test]
fn without_the_correction_the_return_misses_the_earth_and_says_so() {
    let text = std::fs::read_to_string(spec_path())
        .unwrap()
        .replace("dv_m_s = \"target\"", "dv_m_s = 0.0");
    assert!(text.contains("dv_m_s = 0.0"));
    let spec = parse_mission_spec(&text, &spec_path()).unwrap();
    let o = run_mission(&spec, &mut |_| {}).unwrap();
    assert_eq!(o.status, "missed_earth", "{:?}", o.message);
    assert!(o.entry.is_none());
}

#[test]
fn mission_command_writes_its_tables_and_refuses_bad_specs() {
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("lunar-cli");
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let out = root.join("out");
    let run = Command::new(env!("CARGO_BIN_EXE_reentry"))
        .args([
            "mission",
            spec_path().to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    for f in [
        "mission/summary.parquet",
        "mission/cislunar.parquet",
        "trajectories/entry.parquet",
        "sweep/cases.parquet",
        "figures/lunar-fig6.png",
        "figures/lunar-fig7.png",
        "figures/lunar-fig11.png",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let bad = root.join("bad.toml");
    std::fs::write(&bad, "[escape]\nphase_deg = \"sometime\"\n[sweep]\n").unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_reentry"))
        .args([
            "mission",
            bad.to_str().unwrap(),
            "--output",
            root.join("x").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("`escape.phase_deg`"), "{err}");
    std::fs::write(&bad, "[escape]\nphase = 10\n[sweep]\n").unwrap();
    let run = Command::new(env!("CARGO_BIN_EXE_reentry"))
        .args(["mission", bad.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("unknown field `phase`"));
}
