//! The air a trajectory flies through: any model that gives density and speed of sound at an
//! altitude. The standard table is one; dispersed atmospheres wrap it.

use super::atmosphere::AtmosphereTable;

/// Density (kg/m³) and speed of sound (m/s) as functions of geometric altitude (m).
pub trait DensityModel: Sync {
    fn density(&self, altitude_m: f64) -> f64;
    fn density_and_sound_speed(&self, altitude_m: f64) -> (f64, f64);

    /// Altitudes (m, ascending) where density or speed of sound has a kink: a jump in slope
    /// or curvature. Integrators end steps there ([`crate::integrate::OdeSystem::limit_step`]).
    fn kinks_m(&self) -> &[f64] {
        &[]
    }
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
    #[inline]
    fn kinks_m(&self) -> &[f64] {
        self.kinks_m()
    }
}

/// A dispersed atmosphere: the standard table scaled as a whole and perturbed by an
/// altitude-correlated profile, ρ(h) = ρ_std(h) · s · exp(δ(h)).
///
/// δ is given at nodes every `step_m` from 0 m and interpolated with a C1 cubic
/// (Catmull–Rom) so the step-size control sees no kinks; it is held at the end values outside
/// the grid. Perturbing ln ρ keeps the density positive whatever the draw.
pub struct DispersedAtmosphere<'a> {
    pub base: &'a AtmosphereTable,
    pub scale: f64,
    pub profile: Option<&'a [f64]>,
    pub step_m: f64,
}

impl DispersedAtmosphere<'_> {
    #[inline]
    fn perturbation(&self, h: f64) -> f64 {
        let Some(p) = self.profile else { return 0.0 };
        let n = p.len();
        let x = h / self.step_m;
        if x <= 0.0 {
            return p[0];
        }
        if x >= (n - 1) as f64 {
            return p[n - 1];
        }
        let i = x as usize;
        let t = x - i as f64;
        let y0 = p[i.saturating_sub(1)];
        let y1 = p[i];
        let y2 = p[i + 1];
        let y3 = p[(i + 2).min(n - 1)];
        // Catmull–Rom: Hermite with central-difference slopes.
        let m1 = 0.5 * (y2 - y0);
        let m2 = 0.5 * (y3 - y1);
        let t2 = t * t;
        let t3 = t2 * t;
        (2.0 * t3 - 3.0 * t2 + 1.0) * y1
            + (t3 - 2.0 * t2 + t) * m1
            + (-2.0 * t3 + 3.0 * t2) * y2
            + (t3 - t2) * m2
    }
}

impl DensityModel for DispersedAtmosphere<'_> {
    #[inline]
    fn density(&self, altitude_m: f64) -> f64 {
        let f = match self.profile {
            Some(_) => self.scale * self.perturbation(altitude_m).exp(),
            None => self.scale,
        };
        self.base.density(altitude_m) * f
    }
    #[inline]
    fn density_and_sound_speed(&self, altitude_m: f64) -> (f64, f64) {
        let (rho, a) = self.base.density_and_sound_speed(altitude_m);
        let f = match self.profile {
            Some(_) => self.scale * self.perturbation(altitude_m).exp(),
            None => self.scale,
        };
        (rho * f, a)
    }
    /// The standard table's kinks. The profile's Catmull–Rom nodes are left out: there only the
    /// curvature jumps, by the small amount the profile bends, which costs the error control
    /// nothing measurable.
    #[inline]
    fn kinks_m(&self) -> &[f64] {
        self.base.kinks_m()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::atmosphere::standard_table;

    #[test]
    fn dispersed_density_scales_and_interpolates_the_profile() {
        let base = standard_table();
        let flat = DispersedAtmosphere {
            base,
            scale: 1.1,
            profile: None,
            step_m: 2000.0,
        };
        assert!((flat.density(50_000.0) / base.density(50_000.0) - 1.1).abs() < 1e-14);
        // A linear profile is reproduced exactly by Catmull–Rom between interior nodes.
        let p: Vec<f64> = (0..10).map(|k| 0.01 * k as f64).collect();
        let d = DispersedAtmosphere {
            base,
            scale: 1.0,
            profile: Some(&p),
            step_m: 2000.0,
        };
        let h = 7_300.0; // between nodes 3 and 4
        let want = (0.01 * h / 2000.0f64).exp();
        assert!((d.density(h) / base.density(h) - want).abs() < 1e-12);
        // Exact at the nodes; held beyond the last one.
        assert!((d.density(8_000.0) / base.density(8_000.0) - 0.04f64.exp()).abs() < 1e-12);
        assert!((d.density(90_000.0) / base.density(90_000.0) - 0.09f64.exp()).abs() < 1e-12);
    }
}
