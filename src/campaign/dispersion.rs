//! The scalar dispersions, each declared once: its `[dispersions]` key, its `cases` column
//! (also the case option, the Python keyword and, in kebab case, the `reentry case` flag), its
//! unit, what it may draw, and how it changes the case. The spec front-end, the sampler, the
//! single-case checks, the `cases` schema, the plan printout, `reentry case` and Python's
//! `fly()` all read this table, so a new dispersion is one entry here and the use of its
//! [`Flown`] field. The density profile (a vector, not a scalar) is apart.

use super::sampling::rng;
use crate::kernel::EntryVehicle;

/// What a dispersion's number is: how the spec checks its distribution and a case its value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Form {
    /// A percent departure of a positive nominal, in (−100, MAX_DISPERSION_PCT] %.
    Percent,
    /// A percent departure of a nominal of either sign, within ±MAX_DISPERSION_PCT %.
    SignedPercent,
    /// Added to the design value, in the column's unit; checked as flown against its [`Base`].
    Added,
    /// Drawn as a percent departure, stored (and given to a case) as the factor 1 + x/100,
    /// in (0, 1 + MAX_DISPERSION_PCT/100].
    Factor,
}

/// The design value a dispersion is added to or scales, whose flown value must stay in its
/// own domain (checked by the spec for every design value, and by a case for its own).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Base {
    Mass,
    Gamma,
    Velocity,
    Heading,
}

/// One scalar dispersion.
pub struct Dispersion {
    /// The `[dispersions]` key; its draws are the random stream `dispersion.<key>`.
    pub key: &'static str,
    /// The `cases` column and case option.
    pub column: &'static str,
    /// The unit of the key and the column (`%`, `deg`, `m/s`; none for a factor column).
    pub unit: &'static str,
    pub form: Form,
    pub base: Option<Base>,
    /// One line for `--help`, the Python stub and the docs.
    pub doc: &'static str,
    /// The random stream's purpose (see [`rng::purpose`]).
    pub purpose: u64,
    /// Applies the stored value to the case being assembled.
    pub apply: fn(&mut Flown, f64),
}

impl Dispersion {
    /// The stored value of a draw (the factor of a [`Form::Factor`]).
    pub fn stored(&self, drawn: f64) -> f64 {
        match self.form {
            Form::Factor => 1.0 + drawn / 100.0,
            _ => drawn,
        }
    }

    /// The unit of the `[dispersions]` key (a factor is drawn as a percent departure).
    pub const fn key_unit(&self) -> &'static str {
        match self.form {
            Form::Factor => "%",
            _ => self.unit,
        }
    }

    /// The stored value of "not dispersed".
    pub const fn none(&self) -> f64 {
        match self.form {
            Form::Factor => 1.0,
            _ => 0.0,
        }
    }
}

/// What the dispersions change, in edge units: the design case going in, the flown case out
/// ([`expand::assemble`](super::expand::assemble) forms the case from it).
#[derive(Clone, Copy, Debug)]
pub struct Flown {
    pub vehicle: EntryVehicle,
    pub parachute_cd_factor: f64,
    pub density_scale: f64,
    pub gamma_deg: f64,
    pub velocity_m_s: f64,
    /// Kept apart from the heading: the row adds it to the heading as given, the flight to
    /// the heading reduced modulo 360.
    pub d_heading_deg: f64,
}

macro_rules! dispersion {
    ($key:literal, $column:literal, $unit:literal, $form:ident, $base:expr, $doc:literal, $apply:expr) => {
        Dispersion {
            key: $key,
            column: $column,
            unit: $unit,
            form: Form::$form,
            base: $base,
            doc: $doc,
            purpose: rng::purpose(concat!("dispersion.", $key)),
            apply: $apply,
        }
    };
}

/// The scalar dispersions, in the order of the `cases` columns (a schema contract: append).
pub const DISPERSIONS: [Dispersion; 8] = [
    dispersion!(
        "density_scale_pct",
        "density_scale",
        "",
        Factor,
        None,
        "whole-profile density factor (default 1, in (0, 11])",
        |f, x| f.density_scale = x
    ),
    dispersion!(
        "mass_pct",
        "d_mass_pct",
        "%",
        Percent,
        Some(Base::Mass),
        "entry mass, % of the nominal (default 0)",
        |f, x| f.vehicle.mass_kg *= 1.0 + x / 100.0
    ),
    dispersion!(
        "cd_pct",
        "d_cd_pct",
        "%",
        Percent,
        None,
        "drag coefficient, % (default 0)",
        |f, x| f.vehicle.c_d *= 1.0 + x / 100.0
    ),
    dispersion!(
        "cl_pct",
        "d_cl_pct",
        "%",
        SignedPercent,
        None,
        "lift coefficient, % (default 0)",
        |f, x| f.vehicle.c_l *= 1.0 + x / 100.0
    ),
    dispersion!(
        "gamma_deg",
        "d_gamma_deg",
        "deg",
        Added,
        Some(Base::Gamma),
        "flight-path angle added to the entry's, degrees (default 0)",
        |f, x| f.gamma_deg += x
    ),
    dispersion!(
        "velocity_m_s",
        "d_velocity_m_s",
        "m/s",
        Added,
        Some(Base::Velocity),
        "entry speed added to the entry's, m/s (default 0)",
        |f, x| f.velocity_m_s += x
    ),
    dispersion!(
        "heading_deg",
        "d_heading_deg",
        "deg",
        Added,
        Some(Base::Heading),
        "heading added to the entry's, degrees (default 0)",
        |f, x| f.d_heading_deg += x
    ),
    dispersion!(
        "parachute_cd_pct",
        "d_parachute_cd_pct",
        "%",
        Percent,
        None,
        "both parachutes' drag coefficients, % (default 0)",
        |f, x| f.parachute_cd_factor *= 1.0 + x / 100.0
    ),
];

/// How many scalar dispersions there are.
pub const COUNT: usize = DISPERSIONS.len();

/// The position of the whole-profile density scale (read apart by the study's labels).
pub const DENSITY_SCALE: usize = 0;

/// The position of the dispersion with `key` (a `[dispersions]` key or a column).
pub fn position(key: &str) -> Option<usize> {
    DISPERSIONS
        .iter()
        .position(|d| d.key == key || d.column == key)
}

/// The stored values of a case that is not dispersed.
pub const NONE: [f64; COUNT] = {
    let mut v = [0.0; COUNT];
    let mut i = 0;
    while i < COUNT {
        v[i] = DISPERSIONS[i].none();
        i += 1;
    }
    v
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_columns_and_streams_are_distinct_and_named_by_unit() {
        for (i, a) in DISPERSIONS.iter().enumerate() {
            for b in &DISPERSIONS[i + 1..] {
                assert!(a.key != b.key && a.column != b.column && a.purpose != b.purpose);
            }
            // A column carries its unit in its name (a factor has none).
            let suffix = match a.unit {
                "%" => "_pct",
                "deg" => "_deg",
                "m/s" => "_m_s",
                "" => "",
                other => panic!("unit {other} of {} has no column suffix", a.key),
            };
            // A factor is drawn as a percent departure.
            let key_suffix = if a.form == Form::Factor {
                "_pct"
            } else {
                suffix
            };
            assert!(
                a.column.ends_with(suffix) && a.key.ends_with(key_suffix),
                "{}",
                a.key
            );
            assert_eq!(a.form == Form::Factor, a.unit.is_empty(), "{}", a.key);
        }
        assert_eq!(DISPERSIONS[DENSITY_SCALE].form, Form::Factor);
    }
}
