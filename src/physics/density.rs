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

/// Most nodes a density profile may have (the campaign's has 76); the profile's factors live
/// in fixed arrays so that building a dispersed atmosphere for a case allocates nothing.
pub const MAX_PROFILE_NODES: usize = 128;

/// A dispersed atmosphere: the standard table scaled as a whole and perturbed by an
/// altitude-correlated profile, ρ(h) = ρ_std(h) · s · F(h).
///
/// The profile is the ln-density perturbation δⱼ at nodes every `step_m` from 0 m. Between
/// nodes, F is the C1 cubic Hermite through the node values exp(δⱼ) with slopes exp(δⱼ)·mⱼ,
/// mⱼ the Catmull–Rom slope of δ there (half the central difference); beyond the grid it is
/// held at the end values. At the nodes, F is exactly exp(δⱼ) in value and equals exp of the
/// Catmull–Rom interpolant of δ in slope; the step-size control sees no kinks.
///
/// Why F and not exp of an interpolated δ: `exp` at every lookup was a third of a campaign's
/// run time, and the node factors are computed once per case instead. The process is only
/// defined at the nodes, and both are C1 fills between them; they differ there by up to 5e-4
/// of ρ for a Gauss–Markov profile of 4 % sd (10 km correlation, 2 km nodes) and 1e-2 at
/// 15 %, small against the dispersion itself. F stays positive unless neighbouring nodes
/// differ by more than about 3 in ln ρ (a factor of 20); it is floored at 1e-6 there.
pub struct DispersedAtmosphere<'a> {
    base: &'a AtmosphereTable,
    scale: f64,
    profile: Option<Profile>,
}

/// exp(δ) and its slope per node interval at each node.
struct Profile {
    inv_step: f64,
    n: usize,
    factor: [f64; MAX_PROFILE_NODES],
    slope: [f64; MAX_PROFILE_NODES],
}

impl<'a> DispersedAtmosphere<'a> {
    /// `base` scaled by `scale` and, if given, perturbed by the ln-density `profile` at nodes
    /// every `step_m` from 0 m (at least 2 and at most [`MAX_PROFILE_NODES`] of them).
    pub fn new(
        base: &'a AtmosphereTable,
        scale: f64,
        profile: Option<&[f64]>,
        step_m: f64,
    ) -> Self {
        let profile = profile.map(|p| {
            let n = p.len();
            assert!(
                (2..=MAX_PROFILE_NODES).contains(&n),
                "a density profile has 2 to {MAX_PROFILE_NODES} nodes, not {n}"
            );
            let mut factor = [0.0; MAX_PROFILE_NODES];
            let mut slope = [0.0; MAX_PROFILE_NODES];
            for j in 0..n {
                // Catmull–Rom slope of δ at node j (one-sided at the ends).
                let m = 0.5 * (p[(j + 1).min(n - 1)] - p[j.saturating_sub(1)]);
                factor[j] = p[j].exp();
                slope[j] = factor[j] * m;
            }
            Profile {
                inv_step: 1.0 / step_m,
                n,
                factor,
                slope,
            }
        });
        Self {
            base,
            scale,
            profile,
        }
    }

    /// s · F(h).
    #[inline]
    fn factor(&self, h: f64) -> f64 {
        let Some(p) = &self.profile else {
            return self.scale;
        };
        let x = h * p.inv_step;
        let last = p.n - 1;
        let f = if x <= 0.0 {
            p.factor[0]
        } else if x >= last as f64 {
            p.factor[last]
        } else {
            let i = (x as usize).min(last - 1);
            let t = x - i as f64;
            let (t2, t3) = (t * t, t * t * t);
            (2.0 * t3 - 3.0 * t2 + 1.0) * p.factor[i]
                + (t3 - 2.0 * t2 + t) * p.slope[i]
                + (-2.0 * t3 + 3.0 * t2) * p.factor[i + 1]
                + (t3 - t2) * p.slope[i + 1]
        };
        self.scale * f.max(1e-6)
    }
}

impl DensityModel for DispersedAtmosphere<'_> {
    #[inline]
    fn density(&self, altitude_m: f64) -> f64 {
        self.base.density(altitude_m) * self.factor(altitude_m)
    }
    #[inline]
    fn density_and_sound_speed(&self, altitude_m: f64) -> (f64, f64) {
        let (rho, a) = self.base.density_and_sound_speed(altitude_m);
        (rho * self.factor(altitude_m), a)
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

    /// exp of the Catmull–Rom interpolant of δ (the model as defined), for comparison.
    fn exact_factor(p: &[f64], step_m: f64, h: f64) -> f64 {
        let n = p.len();
        let x = (h / step_m).clamp(0.0, (n - 1) as f64);
        let i = (x as usize).min(n - 2);
        let t = x - i as f64;
        let (y0, y1, y2, y3) = (
            p[i.saturating_sub(1)],
            p[i],
            p[i + 1],
            p[(i + 2).min(n - 1)],
        );
        let (m1, m2) = (0.5 * (y2 - y0), 0.5 * (y3 - y1));
        let (t2, t3) = (t * t, t * t * t);
        ((2.0 * t3 - 3.0 * t2 + 1.0) * y1
            + (t3 - 2.0 * t2 + t) * m1
            + (-2.0 * t3 + 3.0 * t2) * y2
            + (t3 - t2) * m2)
            .exp()
    }

    #[test]
    fn dispersed_density_scales_and_interpolates_the_profile() {
        let base = standard_table();
        let flat = DispersedAtmosphere::new(base, 1.1, None, 2000.0);
        assert!((flat.density(50_000.0) / base.density(50_000.0) - 1.1).abs() < 1e-14);
        // A linear δ (0.01 per node): exp(δ) is e^(0.01 h / 2000). The cubic Hermite through
        // its node values and slopes is within Δ⁴·e^δ/384 = 2.9e-11 of it (Δ = 0.01).
        let p: Vec<f64> = (0..10).map(|k| 0.01 * k as f64).collect();
        let d = DispersedAtmosphere::new(base, 1.0, Some(&p), 2000.0);
        let h = 7_300.0; // between nodes 3 and 4
        let want = (0.01 * h / 2000.0f64).exp();
        assert!((d.density(h) / base.density(h) - want).abs() < 3e-11);
        // Exact at the nodes; held beyond the last one.
        assert!((d.density(8_000.0) / base.density(8_000.0) - 0.04f64.exp()).abs() < 1e-12);
        assert!((d.density(90_000.0) / base.density(90_000.0) - 0.09f64.exp()).abs() < 1e-12);
    }

    #[test]
    fn the_factor_is_c1_and_within_the_hermite_bound_of_exp_of_the_profile() {
        // A rough profile: node-to-node changes up to ±0.2 in ln ρ (far beyond a 5 % sd).
        let p: Vec<f64> = (0..76)
            .map(|k| 0.1 * (1.7 * k as f64).sin() + 0.05 * (0.3 * k as f64).cos())
            .collect();
        let base = standard_table();
        let d = DispersedAtmosphere::new(base, 1.0, Some(&p), 2000.0);
        let factor = |h: f64| d.density(h) / base.density(h);
        for i in 0..p.len() - 1 {
            // On interval i, δ is the cubic c(t) = y1 + m1 t + a t² + b t³ (Catmull–Rom) and
            // f = exp(c); cubic Hermite interpolation errs by at most max|f⁗|/384, with
            // f⁗ = e^c (c′⁴ + 6c′²c″ + 3c″² + 4c′c‴) (the standard bound, node units).
            let (y0, y1, y2) = (p[i.saturating_sub(1)], p[i], p[i + 1]);
            let y3 = p[(i + 2).min(p.len() - 1)];
            let (m1, m2) = (0.5 * (y2 - y0), 0.5 * (y3 - y1));
            let a = 3.0 * (y2 - y1) - 2.0 * m1 - m2;
            let b = 2.0 * (y1 - y2) + m1 + m2;
            let (mut bound, mut worst) = (0.0f64, 0.0f64);
            for k in 0..=200 {
                let t = k as f64 / 200.0;
                let c = y1 + m1 * t + a * t * t + b * t * t * t;
                let (c1, c2, c3) = (
                    m1 + 2.0 * a * t + 3.0 * b * t * t,
                    2.0 * a + 6.0 * b * t,
                    6.0 * b,
                );
                let f4 =
                    c.exp() * (c1.powi(4) + 6.0 * c1 * c1 * c2 + 3.0 * c2 * c2 + 4.0 * c1 * c3);
                bound = bound.max(f4.abs() / 384.0);
                let h = 2000.0 * (i as f64 + t);
                worst = worst.max((factor(h) - exact_factor(&p, 2000.0, h)).abs());
            }
            assert!(
                worst <= bound * 1.01 + 1e-13,
                "interval {i}: {worst:e} > bound {bound:e}"
            );
        }
        // C1 at every interior node: one-sided slopes agree to the O(f″·e) of the differences
        // (a slope mismatch would show at the size of the slope itself).
        for j in 1..p.len() - 1 {
            let h = 2000.0 * j as f64;
            let e = 1e-2;
            let left = (factor(h) - factor(h - e)) / e;
            let right = (factor(h + e) - factor(h)) / e;
            assert!(
                (left - right).abs() < 1e-2 * left.abs().max(1e-7),
                "kink at node {j}: {left} vs {right}"
            );
        }
    }

    #[test]
    fn the_factor_stays_positive_for_an_absurd_profile() {
        // Nodes 10, 0, 0, 10, 0, 0, … in ln ρ: between two zeros the fill starts with slope
        // 0.5 (0 − 10) = −5 and ends with +5 against values of 1, so the cubic Hermite is
        // 1 − 0.625 − 0.625 = −0.25 half-way (hand calculation); the floor keeps ρ positive.
        let p: Vec<f64> = (0..12)
            .map(|k| if k % 3 == 0 { 10.0 } else { 0.0 })
            .collect();
        let base = standard_table();
        let d = DispersedAtmosphere::new(base, 1.0, Some(&p), 2000.0);
        for k in 0..2000 {
            let h = 10.0 * k as f64;
            assert!(d.density(h) > 0.0, "ρ({h}) = {}", d.density(h));
        }
    }
}
