//! Built-in analytic lunar ephemeris: the truncated ELP-2000/82 series of Meeus,
//! *Astronomical Algorithms* (2nd ed., 1998), ch. 47, Tables 47.A and 47.B.
//!
//! The series give the geocentric ecliptic longitude λ and latitude β referred to the mean
//! equinox and ecliptic of date, and the distance Δ, from the Delaunay arguments D, M, M′, F
//! (with the E factor on the terms in M) plus the additive Venus, Jupiter and flattening
//! terms. The position is then taken to the equator of date with the mean obliquity (IAU
//! 1980) and back to J2000 equatorial axes with the transpose of the IAU 1976 precession
//! matrix ([`precession_matrix`]); the ~23 mas frame bias between J2000 and the ICRF is below
//! the series' accuracy and left out. Meeus quotes about 10″ in longitude and 4″ in latitude
//! (≈ 20 km and 7 km at the Moon's distance); against JPL DE421 over 2026 the position error
//! is stated in `docs/lunar-return.md` and bounded (50 km) by `tests/suite/ephemeris.rs`.
//!
//! The velocity is the central difference of the position over ±[`VELOCITY_HALF_STEP_S`]:
//! with the Moon's ~2.7e-6 rad/s motion its truncation error is ~1e-6 m/s.

use nalgebra::Vector3;

use super::{EphemerisState, MoonEphemeris};
use crate::physics::time::{
    mean_obliquity, precession_matrix, r1, DAYS_PER_CENTURY, SECONDS_PER_DAY,
};

/// Half-width of the central difference that gives the velocity, s.
pub const VELOCITY_HALF_STEP_S: f64 = 60.0;

/// Table 47.A: multiples of D, M, M′, F; Σl coefficient (1e-6°, sine); Σr coefficient
/// (1e-3 km, cosine).
#[rustfmt::skip]
const LONGITUDE_DISTANCE: [(i8, i8, i8, i8, i32, i32); 60] = [
    (0, 0, 1, 0, 6288774, -20905355),
    (2, 0, -1, 0, 1274027, -3699111),
    (2, 0, 0, 0, 658314, -2955968),
    (0, 0, 2, 0, 213618, -569925),
    (0, 1, 0, 0, -185116, 48888),
    (0, 0, 0, 2, -114332, -3149),
    (2, 0, -2, 0, 58793, 246158),
    (2, -1, -1, 0, 57066, -152138),
    (2, 0, 1, 0, 53322, -170733),
    (2, -1, 0, 0, 45758, -204586),
    (0, 1, -1, 0, -40923, -129620),
    (1, 0, 0, 0, -34720, 108743),
    (0, 1, 1, 0, -30383, 104755),
    (2, 0, 0, -2, 15327, 10321),
    (0, 0, 1, 2, -12528, 0),
    (0, 0, 1, -2, 10980, 79661),
    (4, 0, -1, 0, 10675, -34782),
    (0, 0, 3, 0, 10034, -23210),
    (4, 0, -2, 0, 8548, -21636),
    (2, 1, -1, 0, -7888, 24208),
    (2, 1, 0, 0, -6766, 30824),
    (1, 0, -1, 0, -5163, -8379),
    (1, 1, 0, 0, 4987, -16675),
    (2, -1, 1, 0, 4036, -12831),
    (2, 0, 2, 0, 3994, -10445),
    (4, 0, 0, 0, 3861, -11650),
    (2, 0, -3, 0, 3665, 14403),
    (0, 1, -2, 0, -2689, -7003),
    (2, 0, -1, 2, -2602, 0),
    (2, -1, -2, 0, 2390, 10056),
    (1, 0, 1, 0, -2348, 6322),
    (2, -2, 0, 0, 2236, -9884),
    (0, 1, 2, 0, -2120, 5751),
    (0, 2, 0, 0, -2069, 0),
    (2, -2, -1, 0, 2048, -4950),
    (2, 0, 1, -2, -1773, 4130),
    (2, 0, 0, 2, -1595, 0),
    (4, -1, -1, 0, 1215, -3958),
    (0, 0, 2, 2, -1110, 0),
    (3, 0, -1, 0, -892, 3258),
    (2, 1, 1, 0, -810, 2616),
    (4, -1, -2, 0, 759, -1897),
    (0, 2, -1, 0, -713, -2117),
    (2, 2, -1, 0, -700, 2354),
    (2, 1, -2, 0, 691, 0),
    (2, -1, 0, -2, 596, 0),
    (4, 0, 1, 0, 549, -1423),
    (0, 0, 4, 0, 537, -1117),
    (4, -1, 0, 0, 520, -1571),
    (1, 0, -2, 0, -487, -1739),
    (2, 1, 0, -2, -399, 0),
    (0, 0, 2, -2, -381, -4421),
    (1, 1, 1, 0, 351, 0),
    (3, 0, -2, 0, -340, 0),
    (4, 0, -3, 0, 330, 0),
    (2, -1, 2, 0, 327, 0),
    (0, 2, 1, 0, -323, 1165),
    (1, 1, -1, 0, 299, 0),
    (2, 0, 3, 0, 294, 0),
    (2, 0, -1, -2, 0, 8752),
];

/// Table 47.B: multiples of D, M, M′, F; Σb coefficient (1e-6°, sine).
#[rustfmt::skip]
const LATITUDE: [(i8, i8, i8, i8, i32); 60] = [
    (0, 0, 0, 1, 5128122),
    (0, 0, 1, 1, 280602),
    (0, 0, 1, -1, 277693),
    (2, 0, 0, -1, 173237),
    (2, 0, -1, 1, 55413),
    (2, 0, -1, -1, 46271),
    (2, 0, 0, 1, 32573),
    (0, 0, 2, 1, 17198),
    (2, 0, 1, -1, 9266),
    (0, 0, 2, -1, 8822),
    (2, -1, 0, -1, 8216),
    (2, 0, -2, -1, 4324),
    (2, 0, 1, 1, 4200),
    (2, 1, 0, -1, -3359),
    (2, -1, -1, 1, 2463),
    (2, -1, 0, 1, 2211),
    (2, -1, -1, -1, 2065),
    (0, 1, -1, -1, -1870),
    (4, 0, -1, -1, 1828),
    (0, 1, 0, 1, -1794),
    (0, 0, 0, 3, -1749),
    (0, 1, -1, 1, -1565),
    (1, 0, 0, 1, -1491),
    (0, 1, 1, 1, -1475),
    (0, 1, 1, -1, -1410),
    (0, 1, 0, -1, -1344),
    (1, 0, 0, -1, -1335),
    (0, 0, 3, 1, 1107),
    (4, 0, 0, -1, 1021),
    (4, 0, -1, 1, 833),
    (0, 0, 1, -3, 777),
    (4, 0, -2, 1, 671),
    (2, 0, 0, -3, 607),
    (2, 0, 2, -1, 596),
    (2, -1, 1, -1, 491),
    (2, 0, -2, 1, -451),
    (0, 0, 3, -1, 439),
    (2, 0, 2, 1, 422),
    (2, 0, -3, -1, 421),
    (2, 1, -1, 1, -366),
    (2, 1, 0, 1, -351),
    (4, 0, 0, 1, 331),
    (2, -1, 1, 1, 315),
    (2, -2, 0, -1, 302),
    (0, 0, 1, 3, -283),
    (2, 1, 1, -1, -229),
    (1, 1, 0, -1, 223),
    (1, 1, 0, 1, 223),
    (0, 1, -2, -1, -220),
    (2, 1, -1, -1, -220),
    (1, 0, 1, 1, -185),
    (2, -1, -2, -1, 181),
    (0, 1, 2, 1, -177),
    (4, 0, -2, -1, 176),
    (4, -1, -1, -1, 166),
    (1, 0, 1, -1, -164),
    (4, 0, 1, -1, 132),
    (1, 0, -1, -1, -119),
    (4, -1, 0, -1, 115),
    (2, -2, 0, 1, 107),
];

/// Geocentric ecliptic coordinates of date: (λ, β, Δ) in rad, rad, m, at `t` Julian centuries
/// of TDB since J2000.
pub(crate) fn ecliptic_of_date(t: f64) -> (f64, f64, f64) {
    let deg = std::f64::consts::PI / 180.0;
    let t2 = t * t;
    let t3 = t2 * t;
    let t4 = t3 * t;
    // Mean elements (Meeus Eqs. 47.1–47.5), degrees.
    let lp = 218.316_447_7 + 481_267.881_234_21 * t - 0.001_578_6 * t2 + t3 / 538_841.0
        - t4 / 65_194_000.0;
    let d = 297.850_192_1 + 445_267.111_403_4 * t - 0.001_881_9 * t2 + t3 / 545_868.0
        - t4 / 113_065_000.0;
    let m = 357.529_109_2 + 35_999.050_290_9 * t - 0.000_153_6 * t2 + t3 / 24_490_000.0;
    let mp = 134.963_396_4 + 477_198.867_505_5 * t + 0.008_741_4 * t2 + t3 / 69_699.0
        - t4 / 14_712_000.0;
    let f = 93.272_095_0 + 483_202.017_523_3 * t - 0.003_653_9 * t2 - t3 / 3_526_000.0
        + t4 / 863_310_000.0;
    let a1 = 119.75 + 131.849 * t;
    let a2 = 53.09 + 479_264.290 * t;
    let a3 = 313.45 + 481_266.484 * t;
    let e = 1.0 - 0.002_516 * t - 0.000_007_4 * t2;
    let e_factor = |mult: i8| match mult.unsigned_abs() {
        0 => 1.0,
        1 => e,
        _ => e * e,
    };
    let (d, m, mp, f) = (
        (d % 360.0) * deg,
        (m % 360.0) * deg,
        (mp % 360.0) * deg,
        (f % 360.0) * deg,
    );
    let arg = |cd: i8, cm: i8, cmp: i8, cf: i8| {
        f64::from(cd) * d + f64::from(cm) * m + f64::from(cmp) * mp + f64::from(cf) * f
    };

    let (mut sl, mut sr, mut sb) = (0.0, 0.0, 0.0);
    for &(cd, cm, cmp, cf, l, r) in &LONGITUDE_DISTANCE {
        let (s, c) = arg(cd, cm, cmp, cf).sin_cos();
        let k = e_factor(cm);
        sl += f64::from(l) * k * s;
        sr += f64::from(r) * k * c;
    }
    for &(cd, cm, cmp, cf, b) in &LATITUDE {
        sb += f64::from(b) * e_factor(cm) * arg(cd, cm, cmp, cf).sin();
    }
    let lp_r = (lp % 360.0) * deg;
    let a1r = (a1 % 360.0) * deg;
    sl += 3958.0 * a1r.sin() + 1962.0 * (lp_r - f).sin() + 318.0 * ((a2 % 360.0) * deg).sin();
    sb += -2235.0 * lp_r.sin()
        + 382.0 * ((a3 % 360.0) * deg).sin()
        + 175.0 * (a1r - f).sin()
        + 175.0 * (a1r + f).sin()
        + 127.0 * (lp_r - mp).sin()
        - 115.0 * (lp_r + mp).sin();

    let lambda = (lp + sl * 1e-6) * deg;
    let beta = sb * 1e-6 * deg;
    let distance_m = (385_000.56 + sr * 1e-3) * 1e3;
    (lambda, beta, distance_m)
}

/// Geocentric position of the Moon, ICRF (J2000 equatorial) axes, m, at `tdb_s` TDB seconds
/// since J2000.
pub(crate) fn moon_position(tdb_s: f64) -> Vector3<f64> {
    let t = tdb_s / SECONDS_PER_DAY / DAYS_PER_CENTURY;
    let (lambda, beta, dist) = ecliptic_of_date(t);
    let (sl, cl) = lambda.sin_cos();
    let (sb, cb) = beta.sin_cos();
    let ecl = Vector3::new(dist * cb * cl, dist * cb * sl, dist * sb);
    // Ecliptic of date → equator of date: rotate the frame by −ε about x.
    let eq_date = r1(-mean_obliquity(t)) * ecl;
    precession_matrix(t).transpose() * eq_date
}

/// The analytic ephemeris as a [`MoonEphemeris`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MeeusMoon;

impl MoonEphemeris for MeeusMoon {
    fn state(&self, tdb_s: f64) -> EphemerisState {
        let h = VELOCITY_HALF_STEP_S;
        let p = moon_position(tdb_s);
        let v = (moon_position(tdb_s + h) - moon_position(tdb_s - h)) / (2.0 * h);
        EphemerisState {
            position_m: p,
            velocity_m_s: v,
        }
    }

    fn position(&self, tdb_s: f64) -> Vector3<f64> {
        moon_position(tdb_s)
    }

    fn describe(&self) -> String {
        "analytic (Meeus ch. 47, truncated ELP-2000/82)".to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::time::J2000_JD;

    #[test]
    fn meeus_example_47a() {
        // Meeus Example 47.a: 1992 April 12, 0h TD, JDE 2448724.5:
        // λ = 133.162655°, β = −3.229126°, Δ = 368409.7 km.
        let t = (2_448_724.5 - J2000_JD) / 36_525.0;
        let (l, b, d) = ecliptic_of_date(t);
        assert!((l.to_degrees().rem_euclid(360.0) - 133.162_655).abs() < 2e-6);
        assert!((b.to_degrees() - -3.229_126).abs() < 2e-6);
        assert!((d / 1e3 - 368_409.7).abs() < 0.1);
    }
}
