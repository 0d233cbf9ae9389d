//! Time scales and the Earth's orientation, for the cislunar phase of the mission.
//!
//! - Calendar date → Julian day (Meeus, *Astronomical Algorithms*, ch. 7, Gregorian calendar).
//! - Scales: UTC as given; UT1 ≈ UTC (|UT1 − UTC| < 0.9 s by definition of UTC, ≈ 0.4 km of
//!   Earth rotation at the equator at worst); TT = UTC + 69.184 s (37 leap seconds since
//!   2017-01-01 plus TT − TAI = 32.184 s); TDB ≈ TT (the periodic difference is below 2 ms).
//! - Earth orientation, ICRF (GCRS) → Earth-fixed (ITRS): the Earth rotation angle (IERS
//!   Conventions 2003/2010, Eq. 5.15) about the celestial intermediate pole, and — unless only
//!   the rotation angle is asked for — the pole's motion in the GCRS by precession–nutation
//!   through the CIP coordinates X, Y (polynomial part of IAU 2006/2000A plus the four largest
//!   nutation terms) and the CIO locator s ≈ −XY/2. Polar motion (< 0.5″, ≈ 15 m) is left out.
//!
//! Why precession–nutation is on by default: from J2000 to 2026 the pole has moved by
//! X ≈ 2004.19″ · 0.262 ≈ 525″ ≈ 0.146° (the ~0.36° of general precession is mostly a shift
//! of the equinox along the equator, which the CIO-based rotation angle does not see), so
//! with the rotation angle alone an entry point is misplaced by up to ~0.15° (≈ 16 km) in
//! latitude and longitude. With the truncated series the residual is about 1″ (≈ 30 m).

use nalgebra::{Matrix3, Vector3};

/// Julian day of the J2000.0 epoch (2000-01-01 12:00 TT).
pub const J2000_JD: f64 = 2_451_545.0;
/// Seconds per day.
pub const SECONDS_PER_DAY: f64 = 86_400.0;
/// Days per Julian century.
pub const DAYS_PER_CENTURY: f64 = 36_525.0;
/// TT − UTC since 2017-01-01 (37 leap seconds + 32.184 s), s.
pub const TT_MINUS_UTC_S: f64 = 69.184;
/// Radians per arcsecond.
pub const ARCSEC: f64 = std::f64::consts::PI / (180.0 * 3600.0);

/// Julian day of a Gregorian calendar date and time of day (Meeus ch. 7). `day` may carry a
/// fraction; `hour`, `minute`, `second` are added to it.
pub fn julian_day(year: i32, month: u32, day: u32, hour: u32, minute: u32, second: f64) -> f64 {
    let (mut y, mut m) = (year as f64, month as f64);
    if month <= 2 {
        y -= 1.0;
        m += 12.0;
    }
    let a = (y / 100.0).floor();
    let b = 2.0 - a + (a / 4.0).floor();
    let frac = (hour as f64 + minute as f64 / 60.0 + second / 3600.0) / 24.0;
    (365.25 * (y + 4716.0)).floor() + (30.6001 * (m + 1.0)).floor() + day as f64 + frac + b - 1524.5
}

/// An instant, kept as a UTC Julian day, with the other scales derived from it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Epoch {
    pub jd_utc: f64,
}

impl Epoch {
    pub fn from_calendar_utc(
        year: i32,
        month: u32,
        day: u32,
        hour: u32,
        minute: u32,
        second: f64,
    ) -> Self {
        Self {
            jd_utc: julian_day(year, month, day, hour, minute, second),
        }
    }

    /// Parses `YYYY-MM-DD`, `YYYY-MM-DDTHH:MM` or `YYYY-MM-DDTHH:MM:SS[.s]` (a space may replace
    /// the `T`; an optional trailing `Z` or ` UTC`), as UTC.
    pub fn parse_utc(text: &str) -> Result<Self, String> {
        let t = text.trim();
        let t = t
            .strip_suffix('Z')
            .or_else(|| t.strip_suffix(" UTC"))
            .unwrap_or(t);
        let (date, time) = match t.split_once(['T', ' ']) {
            Some((d, tm)) => (d, Some(tm)),
            None => (t, None),
        };
        let bad = || format!("{text:?} is not a date: expected YYYY-MM-DD[THH:MM[:SS]] (UTC)");
        let d: Vec<&str> = date.split('-').collect();
        if d.len() != 3 {
            return Err(bad());
        }
        let year: i32 = d[0].parse().map_err(|_| bad())?;
        let month: u32 = d[1].parse().map_err(|_| bad())?;
        let day: u32 = d[2].parse().map_err(|_| bad())?;
        let (mut hour, mut minute, mut second) = (0u32, 0u32, 0.0f64);
        if let Some(tm) = time {
            let p: Vec<&str> = tm.split(':').collect();
            if p.len() < 2 || p.len() > 3 {
                return Err(bad());
            }
            hour = p[0].parse().map_err(|_| bad())?;
            minute = p[1].parse().map_err(|_| bad())?;
            if p.len() == 3 {
                second = p[2].parse().map_err(|_| bad())?;
            }
        }
        let days_in_month = match month {
            1 | 3 | 5 | 7 | 8 | 10 | 12 => 31,
            4 | 6 | 9 | 11 => 30,
            2 if (year % 4 == 0 && year % 100 != 0) || year % 400 == 0 => 29,
            2 => 28,
            _ => return Err(format!("{text:?}: month {month} is not 1–12")),
        };
        if day == 0 || day > days_in_month {
            return Err(format!("{text:?}: day {day} is not in 1–{days_in_month}"));
        }
        if hour > 23 || minute > 59 || !(0.0..60.0).contains(&second) {
            return Err(format!("{text:?}: time of day out of range"));
        }
        if !(1900..=2100).contains(&year) {
            return Err(format!(
                "{text:?}: year {year} is outside 1900–2100, where the time scales here hold"
            ));
        }
        Ok(Self::from_calendar_utc(
            year, month, day, hour, minute, second,
        ))
    }

    /// The instant `dt_s` seconds later.
    pub fn plus_seconds(self, dt_s: f64) -> Self {
        Self {
            jd_utc: self.jd_utc + dt_s / SECONDS_PER_DAY,
        }
    }

    /// UT1 Julian day (UT1 ≈ UTC).
    pub fn jd_ut1(self) -> f64 {
        self.jd_utc
    }

    /// TT Julian day.
    pub fn jd_tt(self) -> f64 {
        self.jd_utc + TT_MINUS_UTC_S / SECONDS_PER_DAY
    }

    /// TDB Julian day (TDB ≈ TT).
    pub fn jd_tdb(self) -> f64 {
        self.jd_tt()
    }

    /// TDB seconds since J2000.0: the time argument of the ephemerides.
    pub fn tdb_seconds(self) -> f64 {
        (self.jd_utc - J2000_JD) * SECONDS_PER_DAY + TT_MINUS_UTC_S
    }

    /// Julian centuries of TT since J2000.0.
    pub fn tt_centuries(self) -> f64 {
        (self.jd_tt() - J2000_JD) / DAYS_PER_CENTURY
    }

    /// Calendar date and time (UTC) as `YYYY-MM-DD HH:MM:SS`.
    pub fn to_calendar_string(self) -> String {
        let (y, mo, d, h, mi, s) = calendar_from_jd(self.jd_utc);
        format!("{y:04}-{mo:02}-{d:02} {h:02}:{mi:02}:{s:02}")
    }
}

/// Gregorian calendar date of a Julian day (Meeus ch. 7), to the nearest second.
pub fn calendar_from_jd(jd: f64) -> (i32, u32, u32, u32, u32, u32) {
    let secs_total = ((jd + 0.5).fract() * SECONDS_PER_DAY).round();
    let mut z = (jd + 0.5).floor();
    let mut secs = secs_total;
    if secs >= SECONDS_PER_DAY {
        secs -= SECONDS_PER_DAY;
        z += 1.0;
    }
    let alpha = ((z - 1_867_216.25) / 36_524.25).floor();
    let a = z + 1.0 + alpha - (alpha / 4.0).floor();
    let b = a + 1524.0;
    let c = ((b - 122.1) / 365.25).floor();
    let d = (365.25 * c).floor();
    let e = ((b - d) / 30.6001).floor();
    let day = b - d - (30.6001 * e).floor();
    let month = if e < 14.0 { e - 1.0 } else { e - 13.0 };
    let year = if month > 2.0 { c - 4716.0 } else { c - 4715.0 };
    let s = secs as u32;
    (
        year as i32,
        month as u32,
        day as u32,
        s / 3600,
        (s % 3600) / 60,
        s % 60,
    )
}

/// Earth rotation angle, rad in [0, 2π) (IERS Conventions, Eq. 5.15):
/// θ = 2π (0.7790572732640 + 1.00273781191135448 · (JD_UT1 − 2451545.0)).
/// The day count is split into whole and fractional days to keep the precision.
pub fn earth_rotation_angle(jd_ut1: f64) -> f64 {
    let du = jd_ut1 - J2000_JD;
    let turns = du.fract() + 0.779_057_273_264_0 + 0.002_737_811_911_354_48 * du;
    turns.rem_euclid(1.0) * std::f64::consts::TAU
}

/// Rate of the Earth rotation angle, rad/s (2π · 1.00273781191135448 per UT1 day).
#[allow(clippy::excessive_precision)] // the published constant, as published
pub const EARTH_ROTATION_ANGLE_RATE_RAD_S: f64 =
    std::f64::consts::TAU * 1.002_737_811_911_354_48 / SECONDS_PER_DAY;

/// The celestial intermediate pole in the GCRS and the CIO locator, rad: (X, Y, s) at `t` Julian
/// centuries of TT since J2000. Polynomial part of IAU 2006/2000A (IERS Conventions 2010,
/// Eq. 5.16) plus the nutation terms of the four largest IAU 1980 nutation terms (Meeus
/// Table 22.A), X ≈ Δψ sin ε0 and Y ≈ Δε; accuracy about 1″.
pub fn cip_xys(t: f64) -> (f64, f64, f64) {
    let (dpsi, deps) = nutation_leading(t);
    let eps0 = 84_381.406 * ARCSEC;
    let x_arcsec = -0.016_617 + 2_004.191_898 * t - 0.429_782_9 * t * t - 0.198_618_34 * t * t * t;
    let y_arcsec = -0.006_951 - 0.025_896 * t - 22.407_274_7 * t * t + 0.001_900_59 * t * t * t;
    let x = x_arcsec * ARCSEC + dpsi * eps0.sin();
    let y = y_arcsec * ARCSEC + deps;
    let s = -0.5 * x * y + (0.000_094 + 0.003_808_65 * t) * ARCSEC;
    (x, y, s)
}

/// Nutation in longitude and obliquity, rad, from the four largest terms of the IAU 1980
/// series (Meeus Table 22.A; coefficients in 0.0001″): good to about 0.5″.
pub fn nutation_leading(t: f64) -> (f64, f64) {
    let deg = std::f64::consts::PI / 180.0;
    // Meeus ch. 22 fundamental arguments, degrees.
    let d = (297.850_36 + 445_267.111_480 * t) * deg;
    let f = (93.271_91 + 483_202.017_538 * t) * deg;
    let om = (125.044_52 - 1_934.136_261 * t) * deg;
    // (argument, Δψ sin coeff, Δψ T-rate, Δε cos coeff, Δε T-rate)
    let terms = [
        (om, -171_996.0, -174.2, 92_025.0, 8.9),
        (2.0 * (f - d + om), -13_187.0, -1.6, 5_736.0, -3.1),
        (2.0 * (f + om), -2_274.0, -0.2, 977.0, -0.5),
        (2.0 * om, 2_062.0, 0.2, -895.0, 0.5),
    ];
    let (mut dpsi, mut deps) = (0.0, 0.0);
    for (arg, ps, pt, ec, et) in terms {
        dpsi += (ps + pt * t) * arg.sin();
        deps += (ec + et * t) * arg.cos();
    }
    (dpsi * 1e-4 * ARCSEC, deps * 1e-4 * ARCSEC)
}

/// Rotation of the frame about axis 3 by `a` (a vector's components in the rotated frame).
pub fn r3(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Rotation of the frame about axis 2 by `a`.
pub fn r2(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c)
}

/// Rotation of the frame about axis 1 by `a`.
pub fn r1(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, s, 0.0, -s, c)
}

/// Precession matrix P (IAU 1976, Lieske; Meeus ch. 21): r_mean_of_date = P · r_J2000, at `t`
/// Julian centuries of TT since J2000. P = R3(−z) R2(θ) R3(−ζ).
pub fn precession_matrix(t: f64) -> Matrix3<f64> {
    let zeta = (2306.2181 * t + 0.301_88 * t * t + 0.017_998 * t * t * t) * ARCSEC;
    let z = (2306.2181 * t + 1.094_68 * t * t + 0.018_203 * t * t * t) * ARCSEC;
    let theta = (2004.3109 * t - 0.426_65 * t * t - 0.041_833 * t * t * t) * ARCSEC;
    r3(-z) * r2(theta) * r3(-zeta)
}

/// Mean obliquity of the ecliptic, rad (IAU 1980; Meeus Eq. 22.2), `t` centuries of TT.
pub fn mean_obliquity(t: f64) -> f64 {
    (84_381.448 - 46.8150 * t - 0.000_59 * t * t + 0.001_813 * t * t * t) * ARCSEC
}

/// How the Earth's orientation is modelled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum EarthOrientation {
    /// Earth rotation angle about the CIP, with the CIP's precession–nutation (default).
    #[default]
    PrecessionNutation,
    /// Earth rotation angle about the GCRS z axis only.
    RotationAngleOnly,
}

/// The matrix that takes GCRS (ICRF axes) components to Earth-fixed (ITRS, polar motion
/// neglected) components at `epoch`: r_itrs = R3(θ − s) · Qᵀ(X, Y) · r_gcrs, with Q the
/// IERS Eq. 5.10 matrix of the CIP; or R3(θ) alone.
pub fn gcrs_to_itrs(epoch: Epoch, model: EarthOrientation) -> Matrix3<f64> {
    let era = earth_rotation_angle(epoch.jd_ut1());
    match model {
        EarthOrientation::RotationAngleOnly => r3(era),
        EarthOrientation::PrecessionNutation => {
            let (x, y, s) = cip_xys(epoch.tt_centuries());
            let z = (1.0 - x * x - y * y).sqrt();
            let a = 1.0 / (1.0 + z);
            // Q (GCRS ← CIRS) without the R3(s) factor, IERS Eq. 5.10.
            let q = Matrix3::new(
                1.0 - a * x * x,
                -a * x * y,
                x,
                -a * x * y,
                1.0 - a * y * y,
                y,
                -x,
                -y,
                1.0 - a * (x * x + y * y),
            );
            r3(era - s) * q.transpose()
        }
    }
}

/// Earth-fixed position and Earth-relative velocity from GCRS position and velocity, with the
/// Earth rotating at `omega_rad_s` about the Earth-fixed z axis: v_rel = M v − ω × (M r).
pub fn to_earth_fixed(
    m: &Matrix3<f64>,
    r: &Vector3<f64>,
    v: &Vector3<f64>,
    omega_rad_s: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    let rf = m * r;
    let w = Vector3::new(0.0, 0.0, omega_rad_s);
    let vf = m * v - w.cross(&rf);
    (rf, vf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn julian_days_from_meeus() {
        // Meeus Example 7.a: 1957 Oct 4.81 = JD 2436116.31.
        let jd = julian_day(1957, 10, 4, 0, 0, 0.0) + 0.81;
        assert!((jd - 2_436_116.31).abs() < 1e-9);
        // J2000.0
        assert_eq!(julian_day(2000, 1, 1, 12, 0, 0.0), J2000_JD);
        // The paper's epoch, 2026-03-26 00:00 UTC: 9581 days after 2000-01-01 00:00 (26 years of
        // 365 days, 7 leap days 2000–2024, and the 84 days of Jan–Mar 25 2026).
        assert_eq!(julian_day(2026, 3, 26, 0, 0, 0.0), 2_451_544.5 + 9581.0);
        let (y, mo, d, h, mi, s) = calendar_from_jd(2_461_125.5 + 0.25);
        assert_eq!((y, mo, d, h, mi, s), (2026, 3, 26, 6, 0, 0));
    }

    #[test]
    fn rotation_angle_at_j2000_is_the_published_constant() {
        // θ(J2000) = 2π · 0.7790572732640 = 280.46061837504°
        let era = earth_rotation_angle(J2000_JD).to_degrees();
        assert!((era - 280.460_618_375_04).abs() < 1e-9, "{era}");
        // One UT1 day later the Earth has turned 1.00273781191135448 revolutions.
        let d = earth_rotation_angle(J2000_JD + 1.0).to_degrees() - era;
        assert!((d - 0.002_737_811_911_354_48 * 360.0).abs() < 1e-8, "{d}");
    }

    #[test]
    fn cip_agrees_with_the_lieske_mean_pole() {
        // Without nutation the CIP is the mean pole of date, the third row of P: compare with
        // the independent IAU 1976 precession angles (Meeus ch. 21) to 0.1″ (the two precession
        // models differ by 0.12″ per century in the pole, plus the 0.017″ frame bias).
        for t in [0.1, 0.2623, 0.5] {
            let p = precession_matrix(t);
            let (x, y, _) = cip_xys(t);
            let (dpsi, deps) = nutation_leading(t);
            let xm = x - dpsi * (84_381.406 * ARCSEC).sin();
            let ym = y - deps;
            assert!((xm - p[(2, 0)]).abs() < 0.1 * ARCSEC, "{t}");
            assert!((ym - p[(2, 1)]).abs() < 0.1 * ARCSEC, "{t}");
        }
    }

    #[test]
    fn orientation_matrix_is_a_rotation_and_the_pole_maps_to_z() {
        let e = Epoch::parse_utc("2026-03-26T00:00").unwrap();
        let m = gcrs_to_itrs(e, EarthOrientation::PrecessionNutation);
        assert!((m * m.transpose() - Matrix3::identity()).norm() < 1e-14);
        let (x, y, _) = cip_xys(e.tt_centuries());
        let pole = Vector3::new(x, y, (1.0 - x * x - y * y).sqrt());
        assert!((m * pole - Vector3::z()).norm() < 1e-14);
    }

    #[test]
    fn parse_dates() {
        let e = Epoch::parse_utc("2026-03-26").unwrap();
        assert_eq!(e.jd_utc, 2_461_125.5);
        assert_eq!(
            Epoch::parse_utc("2026-03-26T06:00:00Z").unwrap().jd_utc,
            2_461_125.75
        );
        assert!(Epoch::parse_utc("2026-02-30").is_err());
        assert!(Epoch::parse_utc("26 March").is_err());
    }
}
