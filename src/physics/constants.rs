//! Earth constants of the paper's entry model (Section IV.B) and the standard gravity used to
//! express loads in g.

/// Equatorial radius, m (WGS-84); the paper's spherical Earth.
pub const EARTH_RADIUS_M: f64 = 6_378_137.0;
/// Earth's gravitational parameter, m³/s².
pub const EARTH_MU_M3_S2: f64 = 3.986_004_418e14;
/// Earth's rotation rate, rad/s.
pub const EARTH_OMEGA_RAD_S: f64 = 7.292_115_9e-5;
/// Standard gravity, m/s², the unit of the load factor (9 G limit).
pub(crate) const G0_M_S2: f64 = 9.806_65;
