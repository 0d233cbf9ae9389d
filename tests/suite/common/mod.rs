//! Shared helpers of the integration tests.
#![allow(dead_code)]

use reentry::physics::atmosphere::{ussa1976, AirState};
use reentry::physics::density::DensityModel;

/// Relative difference |a − b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// The atmosphere of the third-party AMAT reference run (shared/reference/README.md): the
/// `fluids` ATMOSPHERE_1976, which is the 1976 standard to 86 km and then holds the
/// 84.852 km' isothermal layer (186.946 K) upward.
pub struct Fluids1976;

impl Fluids1976 {
    pub fn state(z_m: f64) -> AirState {
        const Z86: f64 = 86_000.0;
        if z_m <= Z86 {
            return ussa1976::state(z_m);
        }
        // Isothermal hydrostatics in geopotential altitude from 86 km (g0 M0 / R* per K).
        let base = ussa1976::state(Z86);
        let r0 = 6_356_766.0;
        let geo = |z: f64| r0 * z / (r0 + z);
        let k = 9.80665 * 28.9644 / 8314.32;
        let t = base.temperature_k;
        let f = (-k * (geo(z_m) - geo(Z86)) / t).exp();
        AirState {
            temperature_k: t,
            pressure_pa: base.pressure_pa * f,
            density_kg_m3: base.density_kg_m3 * f,
            speed_of_sound_m_s: base.speed_of_sound_m_s,
        }
    }
}

impl DensityModel for Fluids1976 {
    fn density(&self, altitude_m: f64) -> f64 {
        Self::state(altitude_m).density_kg_m3
    }
    fn density_and_sound_speed(&self, altitude_m: f64) -> (f64, f64) {
        let s = Self::state(altitude_m);
        (s.density_kg_m3, s.speed_of_sound_m_s)
    }
}

/// A fresh, empty directory `group/name` under cargo's per-target scratch directory (each
/// test module has its own group, each test its own name).
pub fn scratch(group: &str, name: &str) -> std::path::PathBuf {
    let d = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(group)
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Great-circle distance in km between a splashdown (degrees) and a target (radians): a
/// guided case's miss recomputed here, independently of the law and of the outcome's own
/// geometry.
pub fn haversine_km(lat_deg: f64, lon_deg: f64, t: &reentry::guidance::Target) -> f64 {
    let (p1, l1) = (lat_deg.to_radians(), lon_deg.to_radians());
    let (p2, l2) = (t.latitude_rad, t.longitude_rad);
    let s = ((p2 - p1) / 2.0).sin().powi(2) + p1.cos() * p2.cos() * ((l2 - l1) / 2.0).sin().powi(2);
    2.0 * reentry::physics::constants::EARTH_RADIUS_M / 1e3 * s.sqrt().asin()
}

/// Runs the `reentry` binary with `args`, stdin closed: its output.
pub fn reentry<I, S>(args: I) -> std::process::Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    std::process::Command::new(env!("CARGO_BIN_EXE_reentry"))
        .args(args)
        .stdin(std::process::Stdio::null())
        .output()
        .unwrap()
}

/// As [`reentry`], failing the test (with the command, its stderr and stdout) unless it
/// succeeds.
pub fn run_ok<I, S>(args: I) -> std::process::Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    let args: Vec<std::ffi::OsString> = args.into_iter().map(|a| a.as_ref().into()).collect();
    let o = reentry(&args);
    assert!(
        o.status.success(),
        "reentry {args:?} failed: {}\n{}",
        String::from_utf8_lossy(&o.stderr),
        String::from_utf8_lossy(&o.stdout)
    );
    o
}
