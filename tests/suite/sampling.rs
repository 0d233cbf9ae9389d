//! Integration tests of `reentry::campaign::sampling`.
//!
//! Statistical checks use fixed seeds (so they are deterministic) and bounds of at
//! least 5 standard errors of the statistic under test (so a correct implementation
//! cannot fail them by bad luck when a seed or an algorithm detail changes).

// Reference values are quoted to 17 significant digits, as computed.
#![allow(clippy::excessive_precision)]

use reentry::campaign::sampling::dist::{normal_cdf, normal_quantile, normal_sf, quantile, sample};
use reentry::campaign::sampling::gauss_markov::{
    fill_profile, sigma_at, DEFAULT_CORRELATION_KM, DEFAULT_SIGMA_PCT,
};
use reentry::campaign::sampling::lhs::{lhs_unit, permute};
use reentry::campaign::sampling::rng::{hash, purpose, stream, unit};
use reentry::campaign::sampling::sobol::{scrambled, sobol_point, MAX_DIM};
use reentry::campaign::spec::model::Distribution;

use rand::Rng;

// ------------------------------------------------------------------------------------
// rng
// ------------------------------------------------------------------------------------

#[test]
fn purpose_is_const_fnv1a() {
    const P: u64 = purpose("alpha_deg");
    assert_eq!(P, purpose("alpha_deg"));
    assert_eq!(purpose(""), 0xcbf2_9ce4_8422_2325);
    assert_eq!(purpose("a"), 0xaf63_dc4c_8601_ec8c);
    assert_eq!(purpose("foobar"), 0x8594_4171_f739_67e8);
    assert_ne!(purpose("dispersion.mass_pct"), purpose("dispersion.cd_pct"));
}

#[test]
fn streams_are_reproducible_and_distinct() {
    let p = purpose("dispersion.mass_pct");
    let mut a = stream(7, 42, p);
    let mut b = stream(7, 42, p);
    for _ in 0..100 {
        assert_eq!(a.next_u64(), b.next_u64());
    }
    // Changing any one input changes the stream.
    let first = |s: u64, k: u64, q: u64| stream(s, k, q).next_u64();
    let base = first(7, 42, p);
    assert_ne!(base, first(8, 42, p));
    assert_ne!(base, first(7, 43, p));
    assert_ne!(base, first(7, 42, purpose("dispersion.cd_pct")));
    // Swapped roles do not collide.
    assert_ne!(first(1, 2, 3), first(2, 1, 3));
    assert_ne!(first(1, 2, 3), first(1, 3, 2));
}

#[test]
fn golden_values_pin_the_streams() {
    // Bit-exact values: any change here changes every campaign's numbers.
    assert_eq!(stream(1, 2, 3).next_u64(), GOLDEN_STREAM);
    assert_eq!(unit(1, 2, 3, 4).to_bits(), GOLDEN_UNIT);
    assert_eq!(scrambled(5, 3, 11).to_bits(), GOLDEN_SOBOL);
    assert_eq!(lhs_unit(17, 100, 2, 11).to_bits(), GOLDEN_LHS);
}

const GOLDEN_STREAM: u64 = 0xa2dd_641d_0b16_ba82;
const GOLDEN_UNIT: u64 = 0x3fdc_9596_81f8_b2a2; // 0.44663012211348463
const GOLDEN_SOBOL: u64 = 0x3fd8_32d8_7d5b_3d08; // 0.37810337297283114
const GOLDEN_LHS: u64 = 0x3fe8_fa99_52cc_8e54; // 0.7805906884354479

#[test]
fn first_words_of_adjacent_streams_look_uniform() {
    // The first output of 2^16 streams with consecutive keys: each of the 64 bits
    // should be set in half of them (5σ: ±5·√(n/4)).
    let n = 1u64 << 16;
    let mut counts = [0u64; 64];
    for key in 0..n {
        let w = stream(0, key, 0).next_u64();
        for (bit, c) in counts.iter_mut().enumerate() {
            *c += (w >> bit) & 1;
        }
    }
    let tol = 5.0 * (n as f64 / 4.0).sqrt();
    for (bit, &c) in counts.iter().enumerate() {
        assert!((c as f64 - n as f64 / 2.0).abs() < tol, "bit {bit}: {c}");
    }
}

#[test]
fn unit_is_uniform_on_half_open_interval() {
    let n = 200_000u64;
    let p = purpose("test.unit");
    let mut sum = 0.0;
    let mut sum2 = 0.0;
    for k in 0..n {
        let u = unit(3, k, p, k % 7);
        assert!((0.0..1.0).contains(&u));
        sum += u;
        sum2 += u * u;
    }
    let mean = sum / n as f64;
    let var = sum2 / n as f64 - mean * mean;
    assert!((mean - 0.5).abs() < 5.0 * (1.0 / 12.0 / n as f64).sqrt());
    // Var(U²) = 1/5 − 1/9 = 4/45.
    assert!((var - 1.0 / 12.0).abs() < 5.0 * (4.0 / 45.0 / n as f64).sqrt());
    // Different dimensions of the same (seed, key, purpose) differ.
    assert_ne!(unit(3, 9, p, 0), unit(3, 9, p, 1));
    assert_ne!(hash(3, 9, p, 0), hash(3, 9, p, 1));
}

// ------------------------------------------------------------------------------------
// dist: Φ and Φ⁻¹
// ------------------------------------------------------------------------------------

fn assert_rel(got: f64, want: f64, tol: f64) {
    let err = if want == 0.0 {
        got.abs()
    } else {
        ((got - want) / want).abs()
    };
    assert!(err <= tol, "got {got:e}, want {want:e}, rel err {err:e}");
}

#[test]
fn normal_quantile_known_values() {
    assert_eq!(normal_quantile(0.5), 0.0);
    assert_rel(normal_quantile(0.975), 1.959963984540054, 1e-15);
    assert_rel(normal_quantile(0.025), -1.959963984540054, 1e-15);
    assert_rel(normal_quantile(0.841_344_746_068_542_9), 1.0, 1e-15);
    assert_rel(normal_quantile(1e-10), -6.361340902404056, 1e-15);
    assert_eq!(normal_quantile(0.0), f64::NEG_INFINITY);
    assert_eq!(normal_quantile(1.0), f64::INFINITY);
    assert!(normal_quantile(f64::NAN).is_nan());
}

#[test]
fn normal_quantile_is_antisymmetric_and_monotone() {
    // p = k/2^12 and 1 − p are both exact.
    let mut last = f64::NEG_INFINITY;
    for k in 1..4096 {
        let p = k as f64 / 4096.0;
        let x = normal_quantile(p);
        assert!(x > last);
        last = x;
        let y = normal_quantile(1.0 - p);
        assert!(
            (x + y).abs() <= 1e-15 * x.abs().max(1e-300),
            "p = {p}: {x} {y}"
        );
    }
}

#[test]
fn normal_cdf_known_values_and_round_trip() {
    assert_eq!(normal_cdf(0.0), 0.5);
    assert_rel(normal_cdf(1.0), 0.841_344_746_068_542_95, 2e-16);
    assert_rel(normal_cdf(3.0), 0.998_650_101_968_369_91, 2e-16);
    assert_rel(normal_cdf(-5.0), 2.866_515_718_791_939_1e-7, 1e-15);
    assert_rel(normal_cdf(-10.0), 7.619_853_024_160_526_1e-24, 1e-15);
    assert_rel(normal_cdf(-20.0), 2.753_624_118_606_233_7e-89, 1e-15);
    assert_rel(normal_cdf(-37.0), 5.725_571_222_524_576_8e-300, 1e-15);
    assert_rel(normal_sf(20.0), 2.753_624_118_606_233_7e-89, 1e-15);
    assert_eq!(normal_cdf(f64::NEG_INFINITY), 0.0);
    assert_eq!(normal_cdf(f64::INFINITY), 1.0);
    // Φ(Φ⁻¹(p)) = p across 300 decades of the lower tail. The round trip amplifies
    // a relative error ε in x by d ln Φ / d ln x ≈ x², hence the tolerance.
    for e in 1..300 {
        let p = 10f64.powi(-e) * 3.3;
        let x = normal_quantile(p);
        assert_rel(normal_cdf(x), p, 1e-15 * (1.0 + x * x));
    }
    for k in 1..1000 {
        let p = k as f64 / 1000.0;
        let x = normal_quantile(p);
        assert_rel(normal_cdf(x), p, 1e-15 * (1.0 + x * x));
    }
}

// ------------------------------------------------------------------------------------
// dist: quantile of each variant
// ------------------------------------------------------------------------------------

#[test]
fn quantile_uniform_and_normal() {
    let u = Distribution::Uniform {
        min: -2.0,
        max: 6.0,
    };
    assert_eq!(quantile(&u, 0.0), -2.0);
    assert_eq!(quantile(&u, 0.25), 0.0);
    assert_eq!(quantile(&u, 1.0), 6.0);
    let n = Distribution::Normal {
        mean: 10.0,
        sd: 2.0,
    };
    assert_eq!(quantile(&n, 0.5), 10.0);
    assert_rel(quantile(&n, 0.975), 10.0 + 2.0 * 1.959963984540054, 1e-15);
    let fixed = Distribution::Normal { mean: 4.0, sd: 0.0 };
    assert_eq!(quantile(&fixed, 0.0), 4.0);
}

/// CDF of N(0,1) truncated to [a, b], in the tail-safe form for the bounds' side.
fn truncated_cdf(a: f64, b: f64, x: f64) -> f64 {
    if a >= 0.0 {
        (normal_sf(a) - normal_sf(x)) / (normal_sf(a) - normal_sf(b))
    } else {
        (normal_cdf(x) - normal_cdf(a)) / (normal_cdf(b) - normal_cdf(a))
    }
}

#[test]
fn truncated_quantile_inverts_its_cdf_including_far_tails() {
    let cases = [
        (-1.0, 2.0),
        (0.0, 1.0),
        (-3.0, 3.0),
        (5.0, 6.0),
        (-6.0, -5.0),
        (8.0, f64::INFINITY),
        (f64::NEG_INFINITY, -8.0),
        (20.0, 20.5),
        (1e-3, 2e-3),
    ];
    for &(a, b) in &cases {
        let d = Distribution::TruncatedNormal {
            mean: 0.0,
            sd: 1.0,
            min: a,
            max: b,
        };
        let mut last = f64::NEG_INFINITY;
        for k in 1..200 {
            let u = k as f64 / 200.0;
            let x = quantile(&d, u);
            assert!(x >= a && x <= b, "[{a}, {b}] u = {u}: {x}");
            assert!(x >= last, "not monotone on [{a}, {b}] at u = {u}");
            last = x;
            let back = truncated_cdf(a, b, x);
            assert!(
                (back - u).abs() < 1e-11,
                "[{a}, {b}] u = {u}: x = {x}, F(x) = {back}"
            );
        }
        for (u, end) in [(0.0, a), (1.0, b)] {
            let x = quantile(&d, u);
            if end.is_finite() {
                assert!(
                    (x - end).abs() <= 1e-12 * end.abs().max(1.0),
                    "[{a}, {b}] at {u}: {x}"
                );
            } else {
                assert_eq!(x, end);
            }
        }
    }
}

#[test]
fn truncated_quantile_beyond_double_tail_masses() {
    // Q(40) ≈ 3.7e-350 is not a double; the log-space path takes over.
    // References from 50-digit arithmetic.
    let d = Distribution::TruncatedNormal {
        mean: 0.0,
        sd: 1.0,
        min: 40.0,
        max: f64::INFINITY,
    };
    assert_rel(quantile(&d, 0.5), 40.017_314_126_764_65, 1e-14);
    assert_rel(quantile(&d, 0.9), 40.057_487_458_036_02, 1e-14);
    let d = Distribution::TruncatedNormal {
        mean: 0.0,
        sd: 1.0,
        min: -50.0,
        max: -45.0,
    };
    assert_rel(quantile(&d, 0.5), -45.015_393_045_228_89, 1e-14);
    assert_rel(quantile(&d, 1e-9), -45.457_961_903_671_695, 1e-12);
}

#[test]
fn truncated_quantile_scaled_and_degenerate() {
    let d = Distribution::TruncatedNormal {
        mean: 100.0,
        sd: 5.0,
        min: 90.0,
        max: 130.0,
    };
    let x = quantile(&d, 0.3);
    assert_rel(truncated_cdf(-2.0, 6.0, (x - 100.0) / 5.0), 0.3, 1e-13);
    let point = Distribution::TruncatedNormal {
        mean: 3.0,
        sd: 1.0,
        min: 2.0,
        max: 2.0,
    };
    assert_eq!(quantile(&point, 0.7), 2.0);
    let zero_sd = Distribution::TruncatedNormal {
        mean: 3.0,
        sd: 0.0,
        min: 4.0,
        max: 5.0,
    };
    assert_eq!(quantile(&zero_sd, 0.7), 4.0);
}

// ------------------------------------------------------------------------------------
// dist: far tails, overflow, the limit of normal draws
// ------------------------------------------------------------------------------------

fn truncated(mean: f64, sd: f64, min: f64, max: f64) -> Distribution {
    Distribution::TruncatedNormal { mean, sd, min, max }
}

#[test]
fn far_truncated_normal_matches_high_precision_references() {
    // N(0, 1e-3²) on [5, 6]: the bounds are 5000 and 6000 sd out. References: 80-digit
    // mpmath, solving Q(z) = Q(a) − u (Q(a) − Q(b)) for z at the exact doubles.
    let d = truncated(0.0, 1e-3, 5.0, 6.0);
    for (u, want) in [
        (0.5, 5.000_000_138_629_428_645),
        (0.9, 5.000_000_460_516_978_970_5),
        (1e-6, 5.000_000_000_000_200_000_1),
        (1.0 - f64::EPSILON / 2.0, 5.000_007_347_354_421_679_8),
    ] {
        let x = quantile(&d, u);
        assert!(
            (x - want).abs() <= 2.0 * f64::EPSILON * want,
            "u = {u}: {x} vs {want}"
        );
    }
    // The mirror image, on the lower side.
    let d = truncated(0.0, 1e-3, -6.0, -5.0);
    for (u, want) in [
        (0.5, -5.000_000_138_629_428_645),
        (1e-6, -5.000_002_763_101_237_596),
    ] {
        let x = quantile(&d, u);
        assert!(
            (x - want).abs() <= 2.0 * f64::EPSILON * 5.0,
            "u = {u}: {x} vs {want}"
        );
    }
    // Narrow and far: 40 sd out, 0.01 sd wide.
    let x = quantile(&truncated(0.0, 1.0, 40.0, 40.01), 0.5);
    assert_rel(x, 40.004_503_239_989_490_699, 1e-15);
}

#[test]
fn far_truncated_normal_tends_to_the_exponential_limit() {
    // Analytic limit: for a bound Δ = min − mean ≫ sd, N(mean, sd²) on [min, max] is
    // min + Exp(rate Δ/sd²), to relative order (x − min)/Δ (1e-16 here): the quantile at u
    // is min − ln(1 − u)·sd²/Δ.
    let (mean, sd) = (-1000.0, 1e-5);
    let d = truncated(mean, sd, 0.0, 1.0);
    let rate = (0.0 - mean) / (sd * sd);
    for u in [1e-12, 1e-3, 0.25, 0.5, 0.9, 0.999, 1.0 - f64::EPSILON / 2.0] {
        let x = quantile(&d, u);
        let want = -(-u).ln_1p() / rate;
        assert_rel(x, want, 1e-13);
    }
}

#[test]
fn truncated_normal_with_a_vanishing_sd_sits_on_the_near_bound() {
    // sd 1e-300: the draws are min + O(sd²/(min − mean)) = 5 + 1e-601, i.e. 5 in a double.
    let d = truncated(0.0, 1e-300, 5.0, 6.0);
    for k in 0..=100 {
        let u = (k as f64 / 100.0).clamp(1e-16, 1.0 - 1e-16);
        assert_eq!(quantile(&d, u), 5.0, "u = {u}");
    }
    let d = truncated(0.0, 1e-300, -6.0, -5.0);
    assert_eq!(quantile(&d, 0.3), -5.0);
    // The standardised bounds overflow to infinity here; the mass is still at the near bound.
    let d = truncated(-1e300, 1e-300, 1e300, 1.5e300);
    assert_eq!(quantile(&d, 0.5), 1e300);
}

#[test]
fn far_truncated_draws_are_finite_distinct_and_inside() {
    let d = truncated(0.0, 1e-3, 5.0, 6.0);
    let mut rng = stream(9, 0, purpose("test.far"));
    let xs: Vec<f64> = (0..10_000).map(|_| sample(&d, &mut rng)).collect();
    assert!(xs.iter().all(|&x| x.is_finite() && (5.0..6.0).contains(&x)));
    // Not stuck on a bound: the mean excess is sd²/Δ = 2e-7 (to 5 standard errors).
    let excess = xs.iter().map(|x| x - 5.0).sum::<f64>() / xs.len() as f64;
    assert!(
        (excess / 2e-7 - 1.0).abs() < 5.0 / 100.0,
        "mean excess {excess}"
    );
}

#[test]
fn uniform_over_the_whole_double_range_does_not_overflow() {
    let d = Distribution::Uniform {
        min: -1.7e308,
        max: 1.7e308,
    };
    assert_eq!(quantile(&d, 0.0), -1.7e308);
    assert_eq!(quantile(&d, 0.5), 0.0);
    assert_rel(quantile(&d, 0.75), 8.5e307, 1e-15);
    assert_eq!(quantile(&d, 1.0), 1.7e308);
    let mut last = f64::NEG_INFINITY;
    for k in 0..=1000 {
        let x = quantile(&d, k as f64 / 1000.0);
        assert!(x.is_finite() && x >= last, "{x}");
        last = x;
    }
}

#[test]
fn normal_draws_are_limited_to_z_max() {
    use reentry::campaign::sampling::dist::{support, Z_MAX};
    use reentry::campaign::sampling::rng::bits_to_open_unit;
    // The extreme uniforms the samplers make, and |Φ⁻¹| there: 8.2095361516013868556
    // (50-digit mpmath), below the limit.
    let (lo, hi) = (bits_to_open_unit(0), bits_to_open_unit(u64::MAX));
    assert_eq!(lo, 2f64.powi(-53));
    assert_eq!(hi, 1.0 - 2f64.powi(-53));
    assert_rel(normal_quantile(lo), -8.209_536_151_601_386_9, 1e-15);
    assert_rel(normal_quantile(hi), 8.209_536_151_601_386_9, 1e-15);
    const { assert!(Z_MAX > 8.209_536_151_601_386_9 && Z_MAX < 8.5) };
    // quantile is finite at 0 and 1 and stays inside the support it advertises.
    let d = Distribution::Normal { mean: 3.0, sd: 2.0 };
    assert_eq!(support(&d), (3.0 - 2.0 * Z_MAX, 3.0 + 2.0 * Z_MAX));
    assert_eq!(quantile(&d, 0.0), support(&d).0);
    assert_eq!(quantile(&d, 1.0), support(&d).1);
    assert_eq!(quantile(&d, lo), 3.0 + 2.0 * normal_quantile(lo));
}

#[test]
fn quantile_is_total() {
    // Parameter sets a spec refuses give NaN, never a panic.
    assert!(quantile(&truncated(0.0, 1.0, 2.0, 1.0), 0.5).is_nan());
    assert!(quantile(&truncated(0.0, 1.0, f64::NAN, 1.0), 0.5).is_nan());
    assert!(quantile(&truncated(f64::NAN, 1.0, 0.0, 1.0), 0.5).is_nan());
    let reversed = Distribution::Uniform { min: 1.0, max: 0.0 };
    assert!(quantile(&reversed, 0.5).is_nan());
    // u outside [0, 1] is taken as the nearest end.
    let u = Distribution::Uniform { min: 0.0, max: 1.0 };
    assert_eq!(quantile(&u, 2.0), 1.0);
    assert_eq!(quantile(&u, -1.0), 0.0);
}

// ------------------------------------------------------------------------------------
// dist: sampling
// ------------------------------------------------------------------------------------

const N_DRAWS: usize = 200_000;

/// Kolmogorov–Smirnov critical value at significance 1e-4 for `n` draws
/// (asymptotic: √(−ln(α/2)/2)/√n).
fn ks_critical(n: usize) -> f64 {
    (-(1e-4f64 / 2.0).ln() / 2.0).sqrt() / (n as f64).sqrt()
}

fn ks_statistic(sorted: &[f64], cdf: impl Fn(f64) -> f64) -> f64 {
    let n = sorted.len() as f64;
    sorted
        .iter()
        .enumerate()
        .map(|(i, &x)| {
            let f = cdf(x);
            (f - i as f64 / n).abs().max(((i + 1) as f64 / n - f).abs())
        })
        .fold(0.0, f64::max)
}

/// Draws N_DRAWS from `d`, checks mean and variance against the true values within 5
/// standard errors, the support, and the KS statistic against `cdf`.
fn check_sampling(
    d: &Distribution,
    seed: u64,
    mean: f64,
    var: f64,
    support: (f64, f64),
    cdf: impl Fn(f64) -> f64,
) {
    let mut rng = stream(seed, 0, purpose("test.sample"));
    let mut xs: Vec<f64> = (0..N_DRAWS).map(|_| sample(d, &mut rng)).collect();
    let n = N_DRAWS as f64;
    let m = xs.iter().sum::<f64>() / n;
    let s2 = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    let m4 = xs.iter().map(|x| (x - m).powi(4)).sum::<f64>() / n;
    assert!(
        (m - mean).abs() < 5.0 * (var / n).sqrt(),
        "{d:?}: mean {m} vs {mean}"
    );
    // sd of the sample variance ≈ √((μ4 − σ⁴)/n), μ4 estimated from the sample.
    let sd_s2 = ((m4 - var * var).max(0.0) / n).sqrt();
    assert!(
        (s2 - var).abs() < 5.0 * sd_s2,
        "{d:?}: variance {s2} vs {var}"
    );
    assert!(
        xs.iter().all(|&x| x >= support.0 && x <= support.1),
        "{d:?}: out of support"
    );
    xs.sort_by(f64::total_cmp);
    let ks = ks_statistic(&xs, cdf);
    assert!(
        ks < ks_critical(N_DRAWS),
        "{d:?}: KS {ks} >= {}",
        ks_critical(N_DRAWS)
    );
}

/// Mean and variance of N(μ, σ²) truncated to [lo, hi].
fn truncated_moments(mu: f64, sd: f64, lo: f64, hi: f64) -> (f64, f64) {
    let (a, b) = ((lo - mu) / sd, (hi - mu) / sd);
    let phi = |x: f64| (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt();
    let z = if a >= 0.0 {
        normal_sf(a) - normal_sf(b)
    } else {
        normal_cdf(b) - normal_cdf(a)
    };
    let xphi = |x: f64| if x.is_finite() { x * phi(x) } else { 0.0 };
    let r = (phi(a) - phi(b)) / z;
    let mean = mu + sd * r;
    let var = sd * sd * (1.0 + (xphi(a) - xphi(b)) / z - r * r);
    (mean, var)
}

#[test]
fn sample_uniform() {
    let d = Distribution::Uniform { min: 2.0, max: 5.0 };
    check_sampling(&d, 1, 3.5, 9.0 / 12.0, (2.0, 5.0), |x| {
        ((x - 2.0) / 3.0).clamp(0.0, 1.0)
    });
}

#[test]
fn sample_normal() {
    let d = Distribution::Normal {
        mean: -3.0,
        sd: 0.5,
    };
    check_sampling(&d, 2, -3.0, 0.25, (f64::NEG_INFINITY, f64::INFINITY), |x| {
        normal_cdf((x + 3.0) / 0.5)
    });
}

#[test]
fn sample_truncated_normal() {
    for (seed, (mu, sd, lo, hi)) in [
        (10.0, 2.0, 7.0, 12.0),
        (0.0, 1.0, 5.0, 6.0),
        (0.0, 1.0, -6.0, -5.0),
        (1.0, 3.0, 1.0, f64::INFINITY),
    ]
    .into_iter()
    .enumerate()
    {
        let d = Distribution::TruncatedNormal {
            mean: mu,
            sd,
            min: lo,
            max: hi,
        };
        let (mean, var) = truncated_moments(mu, sd, lo, hi);
        let (a, b) = ((lo - mu) / sd, (hi - mu) / sd);
        check_sampling(&d, 3 + seed as u64, mean, var, (lo, hi), |x| {
            truncated_cdf(a, b, (x - mu) / sd).clamp(0.0, 1.0)
        });
    }
}

#[test]
fn sample_consumes_one_word_per_draw() {
    let d = Distribution::TruncatedNormal {
        mean: 0.0,
        sd: 1.0,
        min: 5.0,
        max: 6.0,
    };
    let mut a = stream(1, 1, 1);
    let mut b = stream(1, 1, 1);
    for _ in 0..10 {
        sample(&d, &mut a);
        b.next_u64();
    }
    assert_eq!(a.next_u64(), b.next_u64());
}

// ------------------------------------------------------------------------------------
// sobol
// ------------------------------------------------------------------------------------

#[test]
fn sobol_first_points_by_hand() {
    // Natural order, x_i = XOR of v_k over the set bits k of i.
    // dim 1 (van der Corput): v = 1/2, 1/4, 1/8, …
    let d1 = [0.0, 0.5, 0.25, 0.75, 0.125, 0.625, 0.375, 0.875];
    // dim 2 (s = 1, a = 0, m = 1; m_k = 3, 5, 15 …): v = 1/2, 3/4, 5/8.
    //   i=3: 1/2 ⊕ 3/4 = .10 ⊕ .11 = .01 = 1/4; i=4: 5/8; i=5: .100 ⊕ .101 = 1/8;
    //   i=6: .110 ⊕ .101 = .011 = 3/8; i=7: .100 ⊕ .011 = .111 = 7/8.
    let d2 = [0.0, 0.5, 0.75, 0.25, 0.625, 0.125, 0.375, 0.875];
    // dim 3 (s = 2, a = 1, m = 1, 3; m_3 = 3): v = 1/2, 3/4, 3/8.
    //   i=3: 1/4; i=4: 3/8; i=5: .100 ⊕ .011 = 7/8; i=6: .110 ⊕ .011 = 5/8;
    //   i=7: .001 ⊕ .011 … = .010 ⊕ .011 = .001 = 1/8.
    let d3 = [0.0, 0.5, 0.75, 0.25, 0.375, 0.875, 0.625, 0.125];
    for i in 0..8 {
        assert_eq!(sobol_point(i as u64, 0), d1[i], "dim 1, point {i}");
        assert_eq!(sobol_point(i as u64, 1), d2[i], "dim 2, point {i}");
        assert_eq!(sobol_point(i as u64, 2), d3[i], "dim 3, point {i}");
    }
}

/// Every dyadic box 2^-k × 2^-(m-k) holds exactly one of the 2^m points.
fn assert_02_net(xs: &[f64], ys: &[f64], m: u32, what: &str) {
    let n = 1usize << m;
    let mut seen = vec![false; n];
    for k in 0..=m {
        seen.iter_mut().for_each(|s| *s = false);
        for (&x, &y) in xs[..n].iter().zip(&ys[..n]) {
            let bx = (x * (1u64 << k) as f64) as usize;
            let by = (y * (1u64 << (m - k)) as f64) as usize;
            let cell = (bx << (m - k)) | by;
            assert!(
                !seen[cell],
                "{what}: m = {m}, k = {k}: box {bx},{by} holds two points"
            );
            seen[cell] = true;
        }
    }
}

#[test]
fn sobol_dims_1_2_are_0m2_nets_plain_and_scrambled() {
    let n = 1usize << 10;
    let plain: Vec<(f64, f64)> = (0..n as u64)
        .map(|i| (sobol_point(i, 0), sobol_point(i, 1)))
        .collect();
    let (xs, ys): (Vec<f64>, Vec<f64>) = plain.into_iter().unzip();
    for m in 1..=10 {
        assert_02_net(&xs, &ys, m, "plain");
    }
    for seed in [0u64, 1, 0xdead_beef, u64::MAX] {
        let xs: Vec<f64> = (0..n as u64).map(|i| scrambled(i, 0, seed)).collect();
        let ys: Vec<f64> = (0..n as u64).map(|i| scrambled(i, 1, seed)).collect();
        for m in 1..=10 {
            assert_02_net(&xs, &ys, m, &format!("scrambled, seed {seed}"));
        }
    }
}

#[test]
fn sobol_one_dimensional_projections_are_stratified() {
    let mut seen = vec![false; 1 << 12];
    for dim in 0..MAX_DIM {
        for m in [1u32, 4, 7, 12] {
            let n = 1u64 << m;
            for scramble in [None, Some(0x5eed_u64)] {
                seen[..n as usize].iter_mut().for_each(|s| *s = false);
                for i in 0..n {
                    let x = match scramble {
                        None => sobol_point(i, dim),
                        Some(seed) => scrambled(i, dim, seed),
                    };
                    assert!((0.0..1.0).contains(&x));
                    let cell = (x * n as f64) as usize;
                    assert!(
                        !seen[cell],
                        "dim {dim}, m = {m}, {scramble:?}: cell {cell} twice"
                    );
                    seen[cell] = true;
                }
            }
        }
    }
}

#[test]
fn sobol_seeds_change_the_points() {
    for dim in 0..MAX_DIM {
        let differing = (0..64u64)
            .filter(|&i| scrambled(i, dim, 1) != scrambled(i, dim, 2))
            .count();
        assert_eq!(differing, 64, "dim {dim}");
    }
    // Dimensions are scrambled independently: the same plain coordinates (dims 1 and
    // 2 share v_1 = 1/2) do not map to the same scrambled ones.
    assert_ne!(scrambled(1, 0, 9), scrambled(1, 1, 9));
}

#[test]
fn scrambled_sobol_means_are_one_half() {
    let n = 1u64 << 14;
    for dim in 0..MAX_DIM {
        let mean = (0..n).map(|i| scrambled(i, dim, 77)).sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 1e-3, "dim {dim}: mean {mean}");
    }
}

#[test]
#[should_panic(expected = "Sobol' dimension")]
fn sobol_rejects_too_many_dimensions() {
    sobol_point(0, MAX_DIM);
}

// ------------------------------------------------------------------------------------
// lhs
// ------------------------------------------------------------------------------------

#[test]
fn permute_is_a_bijection() {
    for n in [1u64, 2, 3, 7, 64, 1000, 4097] {
        for key in [0u64, 1, 42, 0x9e37_79b9_7f4a_7c15, u64::MAX] {
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let j = permute(i, n, key);
                assert!(j < n, "n = {n}, key = {key}: {i} -> {j}");
                assert!(!seen[j as usize], "n = {n}, key = {key}: {j} hit twice");
                seen[j as usize] = true;
            }
        }
    }
}

#[test]
fn permute_handles_huge_domains() {
    for n in [u64::MAX, (1 << 63) + 1, 1 << 40] {
        let mut out: Vec<u64> = (0..1000).map(|i| permute(i * (n / 1000), n, 5)).collect();
        assert!(out.iter().all(|&j| j < n));
        out.sort_unstable();
        out.dedup();
        assert_eq!(out.len(), 1000);
    }
}

#[test]
fn permute_depends_on_the_key() {
    let n = 1000;
    let same = (0..n)
        .filter(|&i| permute(i, n, 1) == permute(i, n, 2))
        .count();
    // Two independent random permutations agree in ~1 place.
    assert!(same < 20, "{same} fixed agreements");
}

#[test]
fn lhs_strata_hold_one_sample_each() {
    let n = 1000u64;
    let mut seen = vec![false; n as usize];
    for dim in 0..6 {
        seen.iter_mut().for_each(|s| *s = false);
        for i in 0..n {
            let x = lhs_unit(i, n, dim, 123);
            assert!((0.0..1.0).contains(&x));
            let s = (x * n as f64) as usize;
            assert!(!seen[s], "dim {dim}: stratum {s} twice");
            seen[s] = true;
        }
    }
}

#[test]
fn lhs_dimensions_use_different_permutations() {
    let n = 1000u64;
    let stratum = |i, dim| (lhs_unit(i, n, dim, 9) * n as f64) as u64;
    for (d0, d1) in [(0, 1), (1, 2), (0, 5)] {
        let same = (0..n).filter(|&i| stratum(i, d0) == stratum(i, d1)).count();
        assert!(same < 20, "dims {d0}, {d1}: {same} agreements");
    }
    // And seeds change them too.
    let same = (0..n)
        .filter(|&i| {
            (lhs_unit(i, n, 0, 1) * 1000.0) as u64 == (lhs_unit(i, n, 0, 2) * 1000.0) as u64
        })
        .count();
    assert!(same < 20);
}

// ------------------------------------------------------------------------------------
// gauss_markov
// ------------------------------------------------------------------------------------

const PROFILES: usize = 20_000;
const NODES: usize = 61;
const STEP_KM: f64 = 2.0;

/// Sample correlation of columns i and j of the normalised profiles.
fn correlation(u: &[[f64; NODES]], i: usize, j: usize) -> f64 {
    let n = u.len() as f64;
    let (mi, mj) = (
        u.iter().map(|r| r[i]).sum::<f64>() / n,
        u.iter().map(|r| r[j]).sum::<f64>() / n,
    );
    let mut sij = 0.0;
    let mut sii = 0.0;
    let mut sjj = 0.0;
    for r in u {
        let (a, b) = (r[i] - mi, r[j] - mj);
        sij += a * b;
        sii += a * a;
        sjj += b * b;
    }
    sij / (sii * sjj).sqrt()
}

#[test]
fn density_profile_statistics() {
    let p = purpose("test.density_profile");
    let sigma: Vec<f64> = (0..NODES)
        .map(|k| sigma_at(&DEFAULT_SIGMA_PCT, k as f64 * STEP_KM))
        .collect();
    // Normalised profiles u_k = δ_k / σ_k.
    let mut u = vec![[0.0; NODES]; PROFILES];
    let mut out = [0.0; NODES];
    for (case, row) in u.iter_mut().enumerate() {
        let mut rng = stream(2024, case as u64, p);
        fill_profile(
            &mut rng,
            &DEFAULT_SIGMA_PCT,
            DEFAULT_CORRELATION_KM,
            STEP_KM,
            &mut out,
        );
        for k in 0..NODES {
            row[k] = out[k] / sigma[k];
        }
    }
    let n = PROFILES as f64;
    for k in 0..NODES {
        let mean = u.iter().map(|r| r[k]).sum::<f64>() / n;
        let var = u.iter().map(|r| (r[k] - mean).powi(2)).sum::<f64>() / (n - 1.0);
        assert!(mean.abs() < 5.0 / n.sqrt(), "node {k}: mean {mean}");
        // sd of the sample variance of N(0, 1): √(2/(n−1)).
        assert!(
            (var - 1.0).abs() < 5.0 * (2.0 / (n - 1.0)).sqrt(),
            "node {k}: var {var}"
        );
    }
    let phi = (-STEP_KM / DEFAULT_CORRELATION_KM).exp();
    for lag in [1usize, 5] {
        let rho = phi.powi(lag as i32);
        // sd of a sample correlation ≈ (1 − ρ²)/√n.
        let tol = 5.0 * (1.0 - rho * rho) / n.sqrt() + 1e-3;
        for k in 0..NODES - lag {
            let r = correlation(&u, k, k + lag);
            assert!((r - rho).abs() < tol, "lag {lag} at node {k}: {r} vs {rho}");
        }
    }
}

#[test]
fn density_profile_scales_with_sigma_and_is_reproducible() {
    let p = purpose("test.density_profile");
    let mut a = [0.0; 40];
    let mut b = [0.0; 40];
    fill_profile(&mut stream(5, 6, p), &DEFAULT_SIGMA_PCT, 10.0, 3.0, &mut a);
    fill_profile(&mut stream(5, 6, p), &DEFAULT_SIGMA_PCT, 10.0, 3.0, &mut b);
    assert_eq!(a, b);
    // Doubling every sigma doubles the profile (same normals drawn).
    let doubled: Vec<(f64, f64)> = DEFAULT_SIGMA_PCT
        .iter()
        .map(|&(z, s)| (z, 2.0 * s))
        .collect();
    fill_profile(&mut stream(5, 6, p), &doubled, 10.0, 3.0, &mut b);
    for (x, y) in a.iter().zip(&b) {
        assert!((2.0 * x - y).abs() <= 1e-15 * y.abs());
    }
    // Infinite correlation length: one scale factor per profile.
    fill_profile(
        &mut stream(5, 7, p),
        &[(0.0, 5.0)],
        f64::INFINITY,
        3.0,
        &mut a,
    );
    assert!(a.iter().all(|&x| x == a[0]));
    // No table, no perturbation.
    fill_profile(&mut stream(5, 8, p), &[], 10.0, 3.0, &mut a);
    assert!(a.iter().all(|&x| x == 0.0));
}

#[test]
fn density_profile_zero_correlation_length_is_white() {
    let p = purpose("test.white");
    let n = 20_000;
    let mut u = vec![[0.0; NODES]; n];
    let mut out = [0.0; NODES];
    for (case, row) in u.iter_mut().enumerate() {
        fill_profile(
            &mut stream(1, case as u64, p),
            &[(0.0, 100.0)],
            0.0,
            1.0,
            &mut out,
        );
        row.copy_from_slice(&out);
    }
    for k in 0..NODES - 1 {
        let r = correlation(&u, k, k + 1);
        assert!(r.abs() < 5.0 / (n as f64).sqrt(), "node {k}: {r}");
    }
}

// ------------------------------------------------------------------------------------
// correlated dispersions (Gaussian copula)
// ------------------------------------------------------------------------------------

fn dispersed_spec(correlation: &str) -> reentry::campaign::spec::CampaignSpec {
    let text = format!(
        "name = \"copula\"\nseed = 11\nvehicles = [\"truncated-sphere\"]\n\
         [design]\nkind = \"monte-carlo\"\nsamples = 20000\n\
         [factors]\nalpha_deg = -20.0\ngamma_deg = -6.13\n\
         [dispersions]\ncd_pct = {{ distribution = \"normal\", sd = 5.0 }}\n\
         cl_pct = {{ distribution = \"uniform\", min = -10.0, max = 10.0 }}\n\
         mass_pct = {{ distribution = \"truncated-normal\", sd = 2.0, min = -3.0, max = 3.0 }}\n\
         gamma_deg = {{ distribution = \"normal\", sd = 0.05 }}\n{correlation}"
    );
    reentry::campaign::spec::parse_spec(&text, std::path::Path::new("copula.toml")).unwrap()
}

/// The normal scores of a correlated pair have the correlation asked for, each marginal stays
/// as given (the uniform's quartiles, the normal's sd), and a dispersion outside the matrix
/// draws exactly what it draws without one.
#[test]
fn correlated_dispersions_keep_their_marginals_and_take_the_correlation() {
    use reentry::campaign::expand::Expansion;
    let rho = 0.8;
    let spec = dispersed_spec(&format!(
        "correlation = [[\"cd_pct\", \"cl_pct\", {rho}], [\"cl_pct\", \"mass_pct\", -0.3]]\n"
    ));
    let free = dispersed_spec("");
    assert_ne!(spec.spec_hash(), free.spec_hash());
    let (exp, exp_free) = (Expansion::new(&spec), Expansion::new(&free));
    let n = 20_000u64;
    let (mut zc, mut zl, mut zm) = (Vec::new(), Vec::new(), Vec::new());
    let mut cl_below = [0usize; 3];
    for id in 0..n {
        let i = exp.case(id).inputs;
        let f = exp_free.case(id).inputs;
        let (cd, cl, mass) = (
            i.dispersion("cd_pct").unwrap(),
            i.dispersion("cl_pct").unwrap(),
            i.dispersion("mass_pct").unwrap(),
        );
        // The first member of the matrix (in the table's order: mass) keeps its draw exactly;
        // gamma is outside the matrix.
        assert_eq!(mass, f.dispersion("mass_pct").unwrap());
        assert_eq!(i.dispersion("gamma_deg"), f.dispersion("gamma_deg"));
        for (q, c) in [-5.0, 0.0, 5.0].iter().zip(cl_below.iter_mut()) {
            *c += usize::from(cl < *q);
        }
        zc.push(cd / 5.0);
        zl.push(normal_quantile((cl + 10.0) / 20.0));
        // The truncated normal's CDF on [-3, 3] with sd 2, inverted to a score.
        let (a, b) = (normal_cdf(-1.5), normal_cdf(1.5));
        zm.push(normal_quantile((normal_cdf(mass / 2.0) - a) / (b - a)));
    }
    let corr = |x: &[f64], y: &[f64]| {
        let m = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        let (mx, my) = (m(x), m(y));
        let cov: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
        let vx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
        let vy: f64 = y.iter().map(|b| (b - my).powi(2)).sum();
        cov / (vx * vy).sqrt()
    };
    // Standard error of a sample correlation: (1 − ρ²)/√n; 5 of them.
    let se = |r: f64| 5.0 * (1.0 - r * r) / (n as f64).sqrt();
    let r_cl = corr(&zc, &zl);
    assert!((r_cl - rho).abs() < se(rho), "cd–cl {r_cl}");
    let r_lm = corr(&zl, &zm);
    assert!((r_lm + 0.3).abs() < se(0.3), "cl–mass {r_lm}");
    // Not given: 0 (cd and mass are correlated only through cl: 0.8 × −0.3 = −0.24 would be
    // the partial chain, but the matrix's cd–mass entry is 0 and the copula honours it).
    let r_cm = corr(&zc, &zm);
    assert!(r_cm.abs() < se(0.0), "cd–mass {r_cm}");
    // Marginals: the uniform's quartiles (binomial sd √(n p (1−p))), the normal's sd.
    for (c, p) in cl_below.iter().zip([0.25, 0.5, 0.75]) {
        let sd = (n as f64 * p * (1.0 - p)).sqrt();
        assert!(
            (*c as f64 - n as f64 * p).abs() < 5.0 * sd,
            "cl below: {c} of {n}"
        );
    }
    let sd = (zc.iter().map(|z| z * z).sum::<f64>() / n as f64).sqrt();
    assert!(
        (sd - 1.0).abs() < 5.0 / (2.0 * n as f64).sqrt(),
        "cd sd {sd}"
    );
}

/// A matrix that is not positive definite, and pairs that name no dispersed scalar, are
/// refused at their line, with what would fix them.
#[test]
fn a_correlation_that_cannot_be_drawn_is_refused_with_its_fix() {
    let refused = |correlation: &str| {
        let text = format!(
            "name = \"copula\"\nseed = 11\nvehicles = [\"truncated-sphere\"]\n\
             [design]\nkind = \"monte-carlo\"\nsamples = 10\n\
             [factors]\nalpha_deg = -20.0\ngamma_deg = -6.13\n\
             [dispersions]\ncd_pct = {{ distribution = \"normal\", sd = 5.0 }}\n\
             cl_pct = {{ distribution = \"normal\", sd = 5.0 }}\n\
             mass_pct = {{ distribution = \"normal\", sd = 1.0 }}\ncorrelation = {correlation}\n"
        );
        reentry::campaign::spec::parse_spec(&text, std::path::Path::new("c.toml")).unwrap_err()
    };
    // Eigenvalues 1.9, 1.9, −0.8: every correlation times less than 1/1.8 = 0.5555… fixes it.
    let e = refused(
        "[[\"cd_pct\", \"cl_pct\", 0.9], [\"cd_pct\", \"mass_pct\", 0.9], [\"cl_pct\", \"mass_pct\", -0.9]]",
    );
    assert_eq!(e.field.as_deref(), Some("dispersions.correlation"), "{e}");
    assert!(e.to_string().contains("not positive definite"), "{e}");
    assert!(e.to_string().contains("smallest eigenvalue is -0.8"), "{e}");
    assert!(e.to_string().contains("less than 0.5555 "), "{e}");
    for (pairs, field, fragment) in [
        (
            "[[\"cd_pct\", \"gamma_deg\", 0.5]]",
            "dispersions.correlation[0]",
            "\"gamma_deg\" is not dispersed",
        ),
        (
            "[[\"cd_pct\", \"cl_pct\", 0.5], [\"cd_pct\", \"alpha\", 0.5]]",
            "dispersions.correlation[1]",
            "\"alpha\" is not a scalar dispersion",
        ),
        (
            "[[\"cd_pct\", \"cd_pct\", 0.5]]",
            "dispersions.correlation[0]",
            "paired with itself",
        ),
        (
            "[[\"cd_pct\", \"cl_pct\", 1.5]]",
            "dispersions.correlation[0]",
            "between -1 and 1, got 1.5",
        ),
        (
            "[[\"cd_pct\", \"cl_pct\", 0.5], [\"cl_pct\", \"cd_pct\", 0.2]]",
            "dispersions.correlation[1]",
            "paired twice",
        ),
        (
            "[[\"cd_pct\", \"cl_pct\", 1.0]]",
            "dispersions.correlation",
            "not positive definite",
        ),
    ] {
        let e = refused(pairs);
        assert_eq!(e.field.as_deref(), Some(field), "{pairs}: {e}");
        assert!(e.to_string().contains(fragment), "{pairs}: {e}");
    }
}
