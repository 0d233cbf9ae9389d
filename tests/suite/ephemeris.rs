//! The lunar ephemerides against JPL DE421 (a third-party ephemeris).
//!
//! - `analytic_moon_within_50_km_of_de421_over_2026` (ignored; needs `REENTRY_PYTHON` with
//!   jplephem and de421, which `scripts/python-env.sh` installs): runs
//!   `tests/python/de421_moon.py` for the whole of 2026 every 6 h and checks the built-in
//!   Meeus/ELP-2000/82 series against it. Prints the maximum and RMS position error.
//! - The Horizons reader and its Hermite interpolation, on the committed fixture
//!   `tests/data/horizons-moon-de421-2026-03.txt` (DE421 states formatted as a Horizons
//!   VECTORS export, 6 h steps) against DE421 at off-grid times
//!   (`tests/data/de421-moon-offgrid-2026-03.csv`), both written by `de421_moon.py`.

use std::path::{Path, PathBuf};
use std::process::Command;

use nalgebra::Vector3;
use reentry::physics::ephemeris::interp::Interpolation;
use reentry::physics::ephemeris::{read_horizons, MeeusMoon, MoonEphemeris};
use reentry::physics::time::{J2000_JD, SECONDS_PER_DAY};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// Rows `jd_tdb, x, y, z[, vx, vy, vz]` (km, km/s) of a de421_moon.py CSV.
fn read_csv(path: &Path) -> Vec<(f64, Vector3<f64>, Option<Vector3<f64>>)> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|x| x.trim().parse().unwrap()).collect();
            let p = Vector3::new(f[1], f[2], f[3]) * 1e3;
            let v = (f.len() >= 7).then(|| Vector3::new(f[4], f[5], f[6]) * 1e3);
            (f[0], p, v)
        })
        .collect()
}

fn tdb_s(jd: f64) -> f64 {
    (jd - J2000_JD) * SECONDS_PER_DAY
}

#[test]
#[ignore = "needs REENTRY_PYTHON with jplephem and de421 (scripts/test.sh provides it)"]
fn analytic_moon_within_50_km_of_de421_over_2026() {
    let python = std::env::var("REENTRY_PYTHON")
        .expect("REENTRY_PYTHON must name a Python with jplephem and de421");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("ephemeris");
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("de421-moon-2026.csv");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/de421_moon.py");
    let out = Command::new(&python)
        .arg(&script)
        .arg(&csv)
        .args(["--start", "2461041.5", "--days", "365", "--step-hours", "6"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows = read_csv(&csv);
    assert_eq!(rows.len(), 1461);

    let moon = MeeusMoon;
    let (mut max, mut sum2, mut at) = (0.0f64, 0.0, 0.0);
    let (mut max_radial, mut max_angle) = (0.0f64, 0.0f64);
    for (jd, p, _) in &rows {
        let m = moon.position(tdb_s(*jd));
        let e = (m - p).norm();
        sum2 += e * e;
        if e > max {
            max = e;
            at = *jd;
        }
        max_radial = max_radial.max((m.norm() - p.norm()).abs());
        max_angle = max_angle.max(m.angle(p));
    }
    let rms = (sum2 / rows.len() as f64).sqrt();
    println!(
        "analytic Moon vs DE421, 2026, every 6 h ({} epochs): max {:.2} km (JD {at}), RMS {:.2} km; \
         max radial {:.2} km, max angular {:.2}″",
        rows.len(),
        max / 1e3,
        rms / 1e3,
        max_radial / 1e3,
        max_angle.to_degrees() * 3600.0
    );
    // Measured 18.9 km (docs/lunar-return.md); the truncated series' own error budget.
    assert!(max < 22e3, "max error {max} m");
}

#[test]
fn horizons_fixture_interpolates_de421_off_grid() {
    let table = read_horizons(&data("horizons-moon-de421-2026-03.txt")).unwrap();
    assert_eq!(table.len(), 49);
    let truth = read_csv(&data("de421-moon-offgrid-2026-03.csv"));
    let (mut worst_h, mut worst_v, mut worst_l) = (0.0f64, 0.0f64, 0.0f64);
    let linear = table.clone().with_interpolation(Interpolation::Linear);
    for (jd, p, v) in &truth {
        let t = tdb_s(*jd);
        assert!(table.covers(t));
        let s = table.state(t);
        worst_h = worst_h.max((s.position_m - p).norm());
        worst_v = worst_v.max((s.velocity_m_s - v.unwrap()).norm());
        worst_l = worst_l.max((linear.position(t) - p).norm());
    }
    println!(
        "Horizons fixture (6 h nodes) vs DE421 off grid: Hermite {worst_h:.2} m, {worst_v:.2e} m/s; linear {:.1} km",
        worst_l / 1e3
    );
    // Hermite at 6 h: the h⁴ error bound is ~15 m for the Moon's curvature (with its
    // eccentricity and perturbations); linear interpolation (the paper's) errs by up to
    // h² |a| / 8 = 21600² · 2.8e-3 / 8 ≈ 160 km mid-interval.
    assert!(worst_h < 30.0, "{worst_h}");
    assert!(worst_v < 0.02, "{worst_v}");
    assert!(worst_l > 100e3 && worst_l < 250e3, "{worst_l}");
}

#[test]
fn analytic_moon_agrees_with_the_de421_fixture() {
    // The committed DE421 states (March 2026) bound the analytic series too, without Python.
    let truth = read_csv(&data("de421-moon-offgrid-2026-03.csv"));
    let moon = MeeusMoon;
    let mut worst = 0.0f64;
    let mut worst_v = 0.0f64;
    for (jd, p, v) in &truth {
        let s = moon.state(tdb_s(*jd));
        worst = worst.max((s.position_m - p).norm());
        worst_v = worst_v.max((s.velocity_m_s - v.unwrap()).norm());
    }
    println!(
        "analytic Moon vs DE421, March 2026: max {:.2} km, {:.3} m/s",
        worst / 1e3,
        worst_v
    );
    // Measured 9.59 km and 0.040 m/s over March 2026.
    assert!(worst < 12e3, "{worst}");
    assert!(worst_v < 0.06, "{worst_v}");
}
