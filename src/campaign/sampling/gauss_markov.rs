//! Altitude-correlated density perturbation profile: a first-order Gauss–Markov
//! (Ornstein–Uhlenbeck) process in altitude.
//!
//! u(z) has zero mean, unit variance and correlation exp(−|Δz| / L). On the uniform
//! grid z_k = k·Δz it is sampled exactly (no discretisation error) by the AR(1)
//! recursion
//!
//! ```text
//! u_0 ~ N(0, 1),   u_{k+1} = φ u_k + √(1 − φ²) w_k,   w_k ~ N(0, 1),   φ = exp(−Δz / L)
//! ```
//!
//! and the perturbation of ln ρ is δ(z_k) = σ(z_k)·u_k, with σ(z) piecewise linear in a
//! table of (altitude km, 1σ percent) pairs and held constant beyond its ends. The
//! perturbed density is ρ(z)·exp(δ(z)) (or ρ(z)·(1 + δ(z)) to first order).

use rand_distr::{Distribution as _, StandardNormal};

use super::dist::Z_MAX;

/// Representative 1σ of the total (ln) density perturbation, percent, against altitude,
/// km: [`DEFAULT_SIGMA_PCT`], with [`DEFAULT_CORRELATION_KM`].
///
/// These are round, representative magnitudes of Earth-GRAM's 1σ total density
/// perturbations, which grow from ~1–2 % near the surface to ~10–20 % in the lower
/// thermosphere, with a vertical correlation length of order 10 km. They are **not**
/// GRAM output: for real analyses replace them with profiles from Earth-GRAM runs for
/// the site and season of interest.
pub const DEFAULT_SIGMA_PCT: [(f64, f64); 5] = [
    (0.0, 1.0),
    (20.0, 2.0),
    (50.0, 4.0),
    (80.0, 8.0),
    (120.0, 15.0),
];

/// Representative vertical correlation length of the density perturbations, km (order
/// 10 km; see [`DEFAULT_SIGMA_PCT`] for the caveats — not GRAM output).
pub const DEFAULT_CORRELATION_KM: f64 = 10.0;

/// Linear interpolation in a sorted-by-altitude table, held constant beyond the ends.
/// `seg` is a starting guess for the segment, advanced and returned (for monotone scans).
#[inline]
fn interp_from(sigma_pct: &[(f64, f64)], z_km: f64, mut seg: usize) -> (f64, usize) {
    let n = sigma_pct.len();
    match n {
        0 => return (0.0, 0),
        1 => return (sigma_pct[0].1, 0),
        _ => {}
    }
    if z_km <= sigma_pct[0].0 {
        return (sigma_pct[0].1, 0);
    }
    if z_km >= sigma_pct[n - 1].0 {
        return (sigma_pct[n - 1].1, n - 2);
    }
    if seg > n - 2 || sigma_pct[seg].0 > z_km {
        seg = 0;
    }
    while sigma_pct[seg + 1].0 < z_km {
        seg += 1;
    }
    let (z0, s0) = sigma_pct[seg];
    let (z1, s1) = sigma_pct[seg + 1];
    let value = if z1 > z0 {
        s0 + (s1 - s0) * (z_km - z0) / (z1 - z0)
    } else {
        s1
    };
    (value, seg)
}

/// σ(z) as a fraction (0.03 for 3 %): the table `sigma_pct` of (altitude km, sigma %)
/// pairs, sorted by increasing altitude, linearly interpolated and held constant
/// beyond its ends. An empty table gives 0 (no perturbation).
pub fn sigma_at(sigma_pct: &[(f64, f64)], z_km: f64) -> f64 {
    debug_assert!(is_sorted(sigma_pct), "sigma table not sorted by altitude");
    0.01 * interp_from(sigma_pct, z_km, 0).0
}

fn is_sorted(table: &[(f64, f64)]) -> bool {
    table.windows(2).all(|w| w[0].0 <= w[1].0)
}

/// Writes one realisation of the ln-density perturbation δ(z_k) = σ(z_k)·u_k, as a
/// fraction, at the `out.len()` nodes z_k = k·`step_km` (k = 0, 1, …).
///
/// `correlation_km` is the correlation length L (∞ gives one fully correlated scale
/// factor per profile, 0 gives independent nodes). Draws `out.len()` standard
/// normals (`rand_distr::StandardNormal`, limited to ±[`Z_MAX`]) from `rng`, in node order;
/// allocates nothing.
///
/// Bound: with |w| ≤ Z_MAX, |u_k| ≤ Z_MAX·(φ^k + √(1 − φ²)(1 − φ^k)/(1 − φ)) ≤ Z_MAX·(1 + √(2k))
/// for every φ, so |δ(z_k)| ≤ 0.01·σ_max·Z_MAX·(1 + √(2k)), σ_max in percent. Over the
/// campaign's 76 nodes (k ≤ 75) that is 1.1·σ_max: with the spec's cap of σ ≤ 100 %,
/// |δ| ≤ 110 and exp(δ) stays finite and positive.
pub fn fill_profile<R: rand::Rng + ?Sized>(
    rng: &mut R,
    sigma_pct: &[(f64, f64)],
    correlation_km: f64,
    step_km: f64,
    out: &mut [f64],
) {
    debug_assert!(is_sorted(sigma_pct), "sigma table not sorted by altitude");
    debug_assert!(correlation_km >= 0.0, "negative correlation length");
    let ratio = step_km.abs() / correlation_km; // +∞ if L = 0 (and Δz > 0), 0 if L = ∞
    let phi = if ratio.is_nan() { 1.0 } else { (-ratio).exp() };
    // √(1 − φ²) = √(−expm1(−2Δz/L)), exact even when Δz ≪ L.
    let innovation = if ratio.is_nan() {
        0.0
    } else {
        (-(-2.0 * ratio).exp_m1()).sqrt()
    };
    let mut u = 0.0;
    let mut seg = 0;
    for (k, slot) in out.iter_mut().enumerate() {
        // Limited like every other normal draw, so that |u_k| ≤ Z_MAX·(1 + √(2k)) whatever the
        // generator's tail does (the limit changes a draw with probability ~1e-16).
        let w: f64 = StandardNormal.sample(rng);
        let w = w.clamp(-Z_MAX, Z_MAX);
        u = if k == 0 { w } else { phi * u + innovation * w };
        let (sigma, s) = interp_from(sigma_pct, k as f64 * step_km, seg);
        seg = s;
        *slot = 0.01 * sigma * u;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sigma_table_interpolation() {
        let t = &DEFAULT_SIGMA_PCT;
        assert_eq!(sigma_at(t, -5.0), 0.01);
        assert_eq!(sigma_at(t, 0.0), 0.01);
        assert!((sigma_at(t, 10.0) - 0.015).abs() < 1e-15);
        assert!((sigma_at(t, 65.0) - 0.06).abs() < 1e-15);
        assert_eq!(sigma_at(t, 120.0), 0.15);
        assert_eq!(sigma_at(t, 300.0), 0.15);
        assert_eq!(sigma_at(&[], 10.0), 0.0);
        assert_eq!(sigma_at(&[(50.0, 3.0)], 10.0), 0.03);
    }

    #[test]
    fn scan_matches_direct_lookup() {
        let t = &DEFAULT_SIGMA_PCT;
        let mut seg = 0;
        for k in 0..300 {
            let z = k as f64 * 0.5 - 10.0;
            let (v, s) = interp_from(t, z, seg);
            seg = s;
            assert_eq!(v, interp_from(t, z, 0).0, "z = {z}");
        }
    }
}
