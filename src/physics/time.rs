//! Time scales and the Earth's orientation, for the cislunar phase of the mission.
//!
//! - Calendars and scales are `hifitime`'s (the time library of nyx and anise): UTC with its
//!   leap seconds, TAI, TT = TAI + 32.184 s, TDB with its periodic term (< 2 ms), Julian days.
//!   UT1 ≈ UTC (|UT1 − UTC| < 0.9 s by definition of UTC, ≈ 0.4 km of Earth rotation at the
//!   equator at worst).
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
pub(crate) const DAYS_PER_CENTURY: f64 = 36_525.0;
/// Radians per arcsecond.
pub(crate) const ARCSEC: f64 = std::f64::consts::PI / (180.0 * 3600.0);
/// Years an epoch may lie in: from 1972, when UTC took its leap seconds (before it, `hifitime`
/// takes UTC for TAI, 10 s off by 1971), to 2100; past the last leap second `hifitime` knows
/// of, none is added (the IERS announces them six months ahead).
pub const EPOCH_YEARS: std::ops::RangeInclusive<i32> = 1972..=2100;

/// An instant. The time scales (UTC with its leap seconds, TAI, TT, TDB) are `hifitime`'s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Epoch(hifitime::Epoch);

impl Epoch {
    /// Parses `YYYY-MM-DD`, `YYYY-MM-DDTHH:MM` or `YYYY-MM-DDTHH:MM:SS[.s]` (a space may replace
    /// the `T`; an optional trailing `Z` or ` UTC`), as UTC, in [`EPOCH_YEARS`].
    ///
    /// Only the fields are split here; the calendar (month lengths, leap years, leap seconds)
    /// is hifitime's. Its own string parser is not used: it takes other scales and offsets a
    /// mission epoch must not carry, and its errors do not say which field is wrong.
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
        let month: u8 = d[1].parse().map_err(|_| bad())?;
        let day: u8 = d[2].parse().map_err(|_| bad())?;
        let (mut hour, mut minute, mut second) = (0u8, 0u8, 0.0f64);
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
        if !(1..=12).contains(&month) {
            return Err(format!("{text:?}: month {month} is not 1–12"));
        }
        if hour > 23 || minute > 59 || !(0.0..60.0).contains(&second) {
            return Err(format!("{text:?}: time of day out of range"));
        }
        if !EPOCH_YEARS.contains(&year) {
            return Err(format!(
                "{text:?}: year {year} is outside {}–{}, where UTC has known leap seconds",
                EPOCH_YEARS.start(),
                EPOCH_YEARS.end()
            ));
        }
        // Whole seconds and nanoseconds: `second` < 60, so both fit.
        let whole = second.floor();
        let nanos = (((second - whole) * 1e9).round() as u32).min(999_999_999);
        hifitime::Epoch::maybe_from_gregorian_utc(
            year,
            month,
            day,
            hour,
            minute,
            whole as u8,
            nanos,
        )
        // Held in TAI, so that adding seconds adds SI seconds (across leap seconds too).
        .map(|e| Self(e.to_time_scale(hifitime::TimeScale::TAI)))
        .map_err(|_| format!("{text:?}: day {day} is not a day of {year}-{month:02}"))
    }

    /// The instant `dt_s` SI seconds later.
    pub(crate) fn plus_seconds(self, dt_s: f64) -> Self {
        Self(self.0 + hifitime::Unit::Second * dt_s)
    }

    /// UTC Julian day.
    pub(crate) fn jd_utc(self) -> f64 {
        self.0.to_jde_utc_days()
    }

    /// UT1 Julian day (UT1 ≈ UTC: |UT1 − UTC| < 0.9 s by the definition of UTC).
    pub(crate) fn jd_ut1(self) -> f64 {
        self.jd_utc()
    }

    /// TT Julian day.
    pub fn jd_tt(self) -> f64 {
        self.0.to_jde_tt_days()
    }

    /// TDB Julian day.
    pub fn jd_tdb(self) -> f64 {
        self.0.to_jde_tdb_days()
    }

    /// TDB seconds since J2000.0: the time argument of the ephemerides.
    pub fn tdb_seconds(self) -> f64 {
        self.0.to_tdb_seconds()
    }

    /// Julian centuries of TT since J2000.0.
    pub(crate) fn tt_centuries(self) -> f64 {
        self.0.to_tt_centuries_j2k()
    }

    /// Calendar date and time (UTC) as `YYYY-MM-DD HH:MM:SS`, to the nearest second.
    pub fn to_calendar_string(self) -> String {
        let (y, mo, d, h, mi, s, _) =
            (self.0 + hifitime::Unit::Millisecond * 500).to_gregorian_utc();
        format!("{y:04}-{mo:02}-{d:02} {h:02}:{mi:02}:{s:02}")
    }
}

/// TDB seconds since J2000.0 of a UTC Julian day (tables given in UT, e.g. by Horizons).
pub(crate) fn tdb_seconds_of_jd_utc(jd_utc: f64) -> f64 {
    if !jd_utc.is_finite() {
        // hifitime panics on a non-finite duration; the callers refuse these first.
        return f64::NAN;
    }
    hifitime::Epoch::from_jde_utc(jd_utc).to_tdb_seconds()
}

/// Earth rotation angle, rad in [0, 2π) (IERS Conventions, Eq. 5.15):
/// θ = 2π (0.7790572732640 + 1.00273781191135448 · (JD_UT1 − 2451545.0)).
/// The day count is split into whole and fractional days to keep the precision.
pub(crate) fn earth_rotation_angle(jd_ut1: f64) -> f64 {
    let du = jd_ut1 - J2000_JD;
    let turns = du.fract() + 0.779_057_273_264_0 + 0.002_737_811_911_354_48 * du;
    turns.rem_euclid(1.0) * std::f64::consts::TAU
}

/// The celestial intermediate pole in the GCRS and the CIO locator, rad: (X, Y, s) at `t` Julian
/// centuries of TT since J2000. Polynomial part of IAU 2006/2000A (IERS Conventions 2010,
/// Eq. 5.16) plus the nutation terms of the four largest IAU 1980 nutation terms (Meeus
/// Table 22.A), X ≈ Δψ sin ε0 and Y ≈ Δε; accuracy about 1″.
pub(crate) fn cip_xys(t: f64) -> (f64, f64, f64) {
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
pub(crate) fn nutation_leading(t: f64) -> (f64, f64) {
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
pub(crate) fn r3(a: f64) -> Matrix3<f64> {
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
pub(crate) fn mean_obliquity(t: f64) -> f64 {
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
pub(crate) fn to_earth_fixed(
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
    fn time_scales_follow_the_leap_seconds() {
        // IERS Bulletin C: TAI − UTC = 36 s from 2015-07-01, 37 s from 2017-01-01; TT = TAI +
        // 32.184 s. Julian days from the calendar: 2026-03-26 00:00 is 9581 days after
        // 2000-01-01 00:00 (26 × 365 days, 7 leap days 2000–2024, 84 days of Jan–Mar 25).
        let e = Epoch::parse_utc("2026-03-26").unwrap();
        assert_eq!(e.jd_utc(), 2_451_544.5 + 9581.0);
        let tt_minus_utc = |e: Epoch| (e.jd_tt() - e.jd_utc()) * SECONDS_PER_DAY;
        assert!((tt_minus_utc(e) - 69.184).abs() < 1e-4);
        let before = Epoch::parse_utc("2016-12-31T23:59:00").unwrap();
        assert!((tt_minus_utc(before) - 68.184).abs() < 1e-4);
        // Across the leap second a minute of UTC lasted 61 SI seconds.
        let after = Epoch::parse_utc("2017-01-01T00:00:00").unwrap();
        assert_eq!(
            before.plus_seconds(61.0).to_calendar_string(),
            "2017-01-01 00:00:00"
        );
        assert_eq!(after.to_calendar_string(), "2017-01-01 00:00:00");
        assert_eq!(
            Epoch::parse_utc("2026-03-26T06:00:00Z").unwrap().jd_utc(),
            2_461_125.75
        );
    }

    #[test]
    fn tdb_differs_from_tt_by_the_periodic_term() {
        // TDB − TT ≈ 0.001657 sin g + 0.000014 sin 2g s, g = 357.53° + 0.98560028° · (JD − J2000)
        // (Explanatory Supplement / USNO Circular 179 approximation, good to ~30 µs).
        for date in [
            "2026-01-01",
            "2026-04-03",
            "2026-07-04",
            "2026-10-01",
            "2030-06-15",
        ] {
            let e = Epoch::parse_utc(date).unwrap();
            let g = (357.53 + 0.985_600_28 * (e.jd_tt() - J2000_JD)).to_radians();
            let expected = 0.001_657 * g.sin() + 0.000_014 * (2.0 * g).sin();
            let tt_s = (e.jd_tt() - J2000_JD) * SECONDS_PER_DAY;
            let got = e.tdb_seconds() - tt_s;
            // Compared through Julian days in f64 (≈ 40 µs resolution at JD 2.46e6).
            assert!((got - expected).abs() < 1e-4, "{date}: {got} vs {expected}");
        }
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
        assert!(Epoch::parse_utc("2026-02-30").is_err());
        assert!(Epoch::parse_utc("2024-02-29").is_ok());
        assert!(Epoch::parse_utc("2026-13-01").is_err());
        assert!(Epoch::parse_utc("26 March").is_err());
        assert!(Epoch::parse_utc("1971-12-31").is_err());
        assert!(Epoch::parse_utc("2101-01-01").is_err());
        assert!(Epoch::parse_utc("2026-03-26T24:00").is_err());
    }
}
