//! The air a trajectory flies through: any model that gives density and speed of sound at an
//! altitude. The standard table is one; dispersed atmospheres wrap it.

use super::atmosphere::AtmosphereTable;

/// Density (kg/m³) and speed of sound (m/s) as functions of geometric altitude (m).
pub trait DensityModel: Sync {
    fn density(&self, altitude_m: f64) -> f64;
    fn density_and_sound_speed(&self, altitude_m: f64) -> (f64, f64);
}

impl DensityModel for AtmosphereTable {
    #[inline]
    fn density(&self, altitude_m: f64) -> f64 {
        AtmosphereTable::density(self, altitude_m)
    }
    #[inline]
    fn density_and_sound_speed(&self, altitude_m: f64) -> (f64, f64) {
        AtmosphereTable::density_and_sound_speed(self, altitude_m)
    }
}
