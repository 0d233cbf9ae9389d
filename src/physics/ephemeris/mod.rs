//! The Moon's geocentric position and velocity (ICRF axes, SI), from one of two sources:
//!
//! - [`meeus`]: the built-in analytic series (Meeus ch. 47, truncated ELP-2000/82), the
//!   default, so that everything works offline;
//! - [`horizons`]: a JPL Horizons VECTORS export, the paper's method (Section IV.A.1), read
//!   between `$$SOE` and `$$EOE` (text or CSV layout) and interpolated by [`interp`] with cubic
//!   Hermite polynomials on positions and velocities (the paper interpolated linearly).
//!
//! The time argument is TDB seconds since J2000.0 ([`crate::physics::time::Epoch::tdb_seconds`]).
//! For propagation, [`interp::HermiteTable::sample`] tabulates any source once over the
//! mission window (1 h nodes: interpolation error below 1 cm), so that the right-hand side
//! costs a table look-up rather than 120 sines.

pub mod horizons;
pub mod interp;
pub mod meeus;

use nalgebra::Vector3;

pub use horizons::{parse_horizons, read_horizons, HorizonsError};
pub use interp::HermiteTable;
pub use meeus::MeeusMoon;

/// Position and velocity of a body relative to the Earth's centre.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EphemerisState {
    pub position_m: Vector3<f64>,
    pub velocity_m_s: Vector3<f64>,
}

/// A source of the Moon's geocentric state.
pub trait MoonEphemeris: Send + Sync {
    /// Position and velocity at `tdb_s` TDB seconds since J2000.
    fn state(&self, tdb_s: f64) -> EphemerisState;

    /// Position only (may be cheaper).
    fn position(&self, tdb_s: f64) -> Vector3<f64> {
        self.state(tdb_s).position_m
    }

    /// One line naming the source, for reports and file metadata.
    fn describe(&self) -> String;
}
