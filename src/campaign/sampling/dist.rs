//! Inverse CDFs and draws for [`Distribution`], plus the standard normal CDF and
//! quantile they are built on.
//!
//! Everything goes through the inverse CDF, so a uniform from any source — a keyed
//! hash, a Latin-hypercube stratum, a scrambled Sobol' coordinate or a generator —
//! maps to the distribution the same way, and [`sample`] is just [`quantile`] of one
//! uniform. That keeps draws reproducible independently of `rand_distr`'s algorithms.
//!
//! Accuracy (checked against 50-digit references): [`normal_quantile`] is Wichura's
//! AS241 (PPND16), < 1e-15 relative over (0, 1) down to subnormal p; [`normal_cdf`]
//! uses Cody's rational Chebyshev approximations of erfc (Math. Comp. 23, 1969;
//! coefficients of his CALERF), < 1e-15 relative in both tails until Φ underflows.

// The published coefficients are kept digit for digit, beyond f64 precision.
#![allow(clippy::excessive_precision)]

use crate::campaign::spec::model::Distribution;

use super::rng::bits_to_open_unit;

const FRAC_1_SQRT_PI: f64 = 0.564_189_583_547_756_286_95;
/// √(2/π).
const SQRT_2_OVER_PI: f64 = 0.797_884_560_802_865_355_88;

/// Evaluates a polynomial with coefficients in increasing order of power.
#[inline]
fn poly(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &ci| acc * x + ci)
}

// ---------------------------------------------------------------------------------
// erfc (W. J. Cody, "Rational Chebyshev approximations for the error function",
// Math. Comp. 23 (1969) 631–637; coefficients of his CALERF routine, 1990 version).
// ---------------------------------------------------------------------------------

/// |x| ≤ 0.46875: erf(x) = x·A(x²)/B(x²).
const ERF_A: [f64; 5] = [
    3.209_377_589_138_469_47e3,
    3.774_852_376_853_020_21e2,
    1.138_641_541_510_501_56e2,
    3.161_123_743_870_565_60,
    1.857_777_061_846_031_53e-1,
];
const ERF_B: [f64; 5] = [
    2.844_236_833_439_170_62e3,
    1.282_616_526_077_372_28e3,
    2.440_246_379_344_441_73e2,
    2.360_129_095_234_412_09e1,
    1.0,
];
/// 0.46875 < x ≤ 4: erfc(x)·e^{x²} = C(x)/D(x).
const ERFC_C: [f64; 9] = [
    1.230_339_354_797_997_25e3,
    2.051_078_377_826_071_47e3,
    1.712_047_612_634_070_58e3,
    8.819_522_212_417_690_90e2,
    2.986_351_381_974_001_31e2,
    6.611_919_063_714_162_95e1,
    8.883_149_794_388_375_94,
    5.641_884_969_886_700_89e-1,
    2.153_115_354_744_038_46e-8,
];
const ERFC_D: [f64; 9] = [
    1.230_339_354_803_749_42e3,
    3.439_367_674_143_721_64e3,
    4.362_619_090_143_247_16e3,
    3.290_799_235_733_459_63e3,
    1.621_389_574_566_690_19e3,
    5.371_811_018_620_098_58e2,
    1.176_939_508_913_124_99e2,
    1.574_492_611_070_983_47e1,
    1.0,
];
/// x > 4: erfc(x)·e^{x²} = (1/√π − z·P(z)/Q(z)) / x with z = 1/x².
const ERFC_P: [f64; 6] = [
    6.587_491_615_298_378_03e-4,
    1.608_378_514_874_227_66e-2,
    1.257_817_261_112_292_46e-1,
    3.603_448_999_498_044_39e-1,
    3.053_266_349_612_323_44e-1,
    1.631_538_713_730_209_78e-2,
];
const ERFC_Q: [f64; 6] = [
    2.335_204_976_268_691_85e-3,
    6.051_834_131_244_131_91e-2,
    5.279_051_029_514_284_12e-1,
    1.872_952_849_923_460_47,
    2.568_520_192_289_822_42,
    1.0,
];

/// Scaled complementary error function e^{y²}·erfc(y) for y > 0.46875.
#[inline]
fn erfcx_tail(y: f64) -> f64 {
    if y <= 4.0 {
        poly(&ERFC_C, y) / poly(&ERFC_D, y)
    } else {
        let z = 1.0 / (y * y);
        (FRAC_1_SQRT_PI - z * poly(&ERFC_P, z) / poly(&ERFC_Q, z)) / y
    }
}

/// e^{-y²} without the error that rounding y² would bring: y² is split as
/// ŷ² + (y − ŷ)(y + ŷ) with ŷ = y truncated to a multiple of 1/16 (ŷ² exact).
#[inline]
fn exp_neg_sq(y: f64) -> f64 {
    let yh = (y * 16.0).trunc() / 16.0;
    let del = (y - yh) * (y + yh);
    (-yh * yh).exp() * (-del).exp()
}

/// erf(x) for |x| ≤ 0.46875 (relative accuracy, also near 0).
#[inline]
fn erf_small(x: f64) -> f64 {
    let z = x * x;
    x * poly(&ERF_A, z) / poly(&ERF_B, z)
}

/// Complementary error function erfc(x) = 1 − erf(x), accurate in relative terms in
/// both tails (erfc(x) for large x is computed directly, never as 1 − erf).
pub fn erfc(x: f64) -> f64 {
    if x.is_nan() {
        return f64::NAN;
    }
    let y = x.abs();
    if y <= 0.46875 {
        return 1.0 - erf_small(x);
    }
    let r = if y >= 27.3 {
        0.0 // erfc(27.3) ≈ 1e-326 is below the smallest subnormal (and y may be ∞)
    } else {
        exp_neg_sq(y) * erfcx_tail(y)
    };
    if x < 0.0 {
        2.0 - r
    } else {
        r
    }
}

/// e^{y²}·erfc(y) for y ≥ 0 (finite for every y, ~1/(y√π) for large y).
fn erfcx_pos(y: f64) -> f64 {
    debug_assert!(y >= 0.0);
    if y <= 0.46875 {
        (1.0 - erf_small(y)) * (y * y).exp()
    } else {
        erfcx_tail(y)
    }
}

/// Q(x) = 1 − Φ(x) for x ≥ 0.
///
/// Computed as ½·erfcx(x/√2)·e^{−x²/2} with e^{−x²/2} taken from x itself (split as
/// in [`exp_neg_sq`]), so the rounding of x/√2 — which erfc(x/√2) would amplify by
/// ~x² in the tail — only enters the slowly varying erfcx factor.
fn sf_pos(x: f64) -> f64 {
    let z = x * std::f64::consts::FRAC_1_SQRT_2;
    if z <= 0.46875 {
        return 0.5 - 0.5 * erf_small(z);
    }
    if x >= 38.5 {
        return 0.0; // Q(38.5) ≈ 1e-324 underflows (and x may be ∞)
    }
    let xh = (x * 16.0).trunc() / 16.0;
    let del = (x - xh) * (x + xh);
    0.5 * erfcx_tail(z) * (-0.5 * xh * xh).exp() * (-0.5 * del).exp()
}

/// Standard normal CDF Φ(x), accurate in relative terms in both tails (~1e-15).
pub fn normal_cdf(x: f64) -> f64 {
    if x < 0.0 {
        sf_pos(-x)
    } else {
        1.0 - sf_pos(x)
    }
}

/// Standard normal upper tail Q(x) = 1 − Φ(x) = Φ(−x), accurate for large x.
pub fn normal_sf(x: f64) -> f64 {
    normal_cdf(-x)
}

/// (Φ(x), Q(x), Φ(x) − ½), each to full relative accuracy, from one evaluation.
fn normal_parts(x: f64) -> (f64, f64, f64) {
    let z = x * std::f64::consts::FRAC_1_SQRT_2;
    if z.abs() <= 0.46875 {
        let h = 0.5 * erf_small(z);
        (0.5 + h, 0.5 - h, h)
    } else if x < 0.0 {
        let t = sf_pos(-x);
        (t, 1.0 - t, t - 0.5)
    } else {
        let t = sf_pos(x);
        (1.0 - t, t, 0.5 - t)
    }
}

// ---------------------------------------------------------------------------------
// Φ⁻¹: M. J. Wichura, "Algorithm AS 241: The percentage points of the normal
// distribution", Applied Statistics 37 (1988) 477–484 (PPND16).
// ---------------------------------------------------------------------------------

const AS241_A: [f64; 8] = [
    3.387_132_872_796_366_608_0,
    1.331_416_678_917_843_774_5e2,
    1.971_590_950_306_551_442_7e3,
    1.373_169_376_550_946_112_5e4,
    4.592_195_393_154_987_145_7e4,
    6.726_577_092_700_870_085_3e4,
    3.343_057_558_358_812_810_5e4,
    2.509_080_928_730_122_672_7e3,
];
const AS241_B: [f64; 8] = [
    1.0,
    4.231_333_070_160_091_125_2e1,
    6.871_870_074_920_579_083_0e2,
    5.394_196_021_424_751_107_7e3,
    2.121_379_430_158_659_586_7e4,
    3.930_789_580_009_271_061_0e4,
    2.872_908_573_572_194_267_4e4,
    5.226_495_278_852_854_561_0e3,
];
const AS241_C: [f64; 8] = [
    1.423_437_110_749_683_577_34,
    4.630_337_846_156_545_295_90,
    5.769_497_221_460_691_405_50,
    3.647_848_324_763_204_605_04,
    1.270_458_252_452_368_382_58,
    2.417_807_251_774_506_117_70e-1,
    2.272_384_498_926_918_458_33e-2,
    7.745_450_142_783_414_076_40e-4,
];
const AS241_D: [f64; 8] = [
    1.0,
    2.053_191_626_637_758_821_87,
    1.676_384_830_183_803_849_40,
    6.897_673_349_851_000_045_50e-1,
    1.481_039_764_274_800_745_90e-1,
    1.519_866_656_361_645_719_66e-2,
    5.475_938_084_995_344_946_00e-4,
    1.050_750_071_644_416_843_24e-9,
];
const AS241_E: [f64; 8] = [
    6.657_904_643_501_103_777_20,
    5.463_784_911_164_114_369_90,
    1.784_826_539_917_291_335_80,
    2.965_605_718_285_048_912_30e-1,
    2.653_218_952_657_612_309_30e-2,
    1.242_660_947_388_078_438_60e-3,
    2.711_555_568_743_487_578_15e-5,
    2.010_334_399_292_288_132_65e-7,
];
const AS241_F: [f64; 8] = [
    1.0,
    5.998_322_065_558_879_376_90e-1,
    1.369_298_809_227_358_053_10e-1,
    1.487_536_129_085_061_485_25e-2,
    7.868_691_311_456_132_591_00e-4,
    1.846_318_317_510_054_681_80e-5,
    1.421_511_758_316_445_888_70e-7,
    2.044_263_103_389_939_785_64e-15,
];

/// Φ⁻¹(½ + q) for |q| ≤ 0.425.
#[inline]
fn as241_central(q: f64) -> f64 {
    let r = 0.180625 - q * q;
    q * poly(&AS241_A, r) / poly(&AS241_B, r)
}

/// −Φ⁻¹(p) for a lower-tail probability p < 0.075, given as r = √(−ln p) (> 1.6).
#[inline]
fn as241_tail(r: f64) -> f64 {
    if r == f64::INFINITY {
        r
    } else if r <= 5.0 {
        let t = r - 1.6;
        poly(&AS241_C, t) / poly(&AS241_D, t)
    } else {
        let t = r - 5.0;
        poly(&AS241_E, t) / poly(&AS241_F, t)
    }
}

/// Inverse standard normal CDF Φ⁻¹(p) (Wichura's AS241, < 1e-15 relative).
///
/// Returns −∞ for p ≤ 0, +∞ for p ≥ 1 and NaN for NaN.
pub fn normal_quantile(p: f64) -> f64 {
    if p.is_nan() {
        return f64::NAN;
    }
    if p <= 0.0 {
        return f64::NEG_INFINITY;
    }
    if p >= 1.0 {
        return f64::INFINITY;
    }
    let q = p - 0.5;
    if q.abs() <= 0.425 {
        as241_central(q)
    } else if q < 0.0 {
        -as241_tail((-p.ln()).sqrt())
    } else {
        // 1 − p is exact here (p ∈ [0.5, 1], Sterbenz).
        as241_tail((-(1.0 - p).ln()).sqrt())
    }
}

/// ln(g(a + e)/g(a)) for a ≥ 30, where g(x) = x·√π·erfcx(x/√2) = 1 + Σ cₙ tⁿ, t = 1/x²,
/// cₙ = (−1)ⁿ (2n − 1)!! (the asymptotic series; |Σ| ≤ 1.1e-3 there and nine terms leave
/// 1e-19). The difference of the sums is formed as (t₁ − t₀)·Σ cₙ (t₁ⁿ − t₀ⁿ)/(t₁ − t₀), with
/// t₁ − t₀ = −(e/a)(2 + e/a)/(a + e)² exact to rounding, so no cancellation is left: the
/// result keeps its relative precision however small e is.
fn ln_erfcx_asymptotic_ratio(a: f64, e: f64) -> f64 {
    let b = a + e;
    let (t0, t1) = (1.0 / (a * a), 1.0 / (b * b));
    let dt = -(e / a) * ((2.0 + e / a) / (b * b));
    let (mut c, mut g0, mut t0n) = (1.0, 0.0, 1.0);
    // h = (t₁ⁿ − t₀ⁿ)/(t₁ − t₀) = Σ_{k<n} t₁ᵏ t₀ⁿ⁻¹⁻ᵏ, by h ← t₀·h + t₁ⁿ⁻¹.
    let (mut h, mut t1k, mut dsum) = (0.0, 1.0, 0.0);
    for n in 1..=8 {
        c *= -((2 * n - 1) as f64);
        h = t0 * h + t1k;
        t1k *= t1;
        dsum += c * h;
        t0n *= t0;
        g0 += c * t0n;
    }
    (dt * dsum / (1.0 + g0)).ln_1p()
}

/// Gauss–Legendre nodes and weights on [−1, 1], 8 points (positive half; 22-digit values of
/// the roots of P₈ computed with mpmath).
const GAUSS_LEGENDRE_8: [(f64, f64); 4] = [
    (0.183_434_642_495_649_804_9, 0.362_683_783_378_361_982_97),
    (0.525_532_409_916_328_985_8, 0.313_706_645_877_887_287_34),
    (0.796_666_477_413_626_739_6, 0.222_381_034_453_374_470_54),
    (0.960_289_856_497_536_231_7, 0.101_228_536_290_376_259_15),
];

/// The inverse Mills ratio φ(x)/Q(x) = −d ln Q/dx, for x ≥ 0.
#[inline]
fn inverse_mills(x: f64) -> f64 {
    SQRT_2_OVER_PI / erfcx_pos(x * std::f64::consts::FRAC_1_SQRT_2)
}

/// ln(Q(a + e) / Q(a)) for a ≥ 0 and e ≥ 0: the log of the tail mass beyond a + e relative to
/// that beyond a, to a few ulps in relative terms for every a and e. It never forms a² (which
/// overflows beyond 1.3e154) or a tail mass (which underflows beyond 38):
///
/// * a ≥ 30: with Q(x) = ½·erfcx(x/√2)·e^{−x²/2}, −e(a + e/2) − ln(1 + e/a) plus the
///   asymptotic series of erfcx (see [`ln_erfcx_asymptotic_ratio`]);
/// * a < 30, e ≤ 1: −∫ φ/Q over [a, a + e] by 8-point Gauss–Legendre (φ/Q is analytic, its
///   nearest complex singularity 2.8 away, so the rule is exact to ~1e-17);
/// * a < 30, e > 1: the ratio of two erfcx values (then |result| > 0.79, so their ~1e-16
///   errors are relative ones).
fn ln_tail_ratio(a: f64, e: f64) -> f64 {
    if e <= 0.0 {
        return 0.0;
    }
    if a >= 30.0 {
        return -(e / a).ln_1p() + ln_erfcx_asymptotic_ratio(a, e) - e * (a + 0.5 * e);
    }
    if e <= 1.0 {
        let (mid, half) = (a + 0.5 * e, 0.5 * e);
        let integral: f64 = GAUSS_LEGENDRE_8
            .iter()
            .map(|&(x, w)| w * (inverse_mills(mid - half * x) + inverse_mills(mid + half * x)))
            .sum();
        return -half * integral;
    }
    let y0 = a * std::f64::consts::FRAC_1_SQRT_2;
    let y1 = (a + e) * std::f64::consts::FRAC_1_SQRT_2;
    (erfcx_pos(y1) / erfcx_pos(y0)).ln() - e * (a + 0.5 * e)
}

/// The excess e ∈ [0, `e_max`] over the near bound a ≥ 0 with ln(Q(a + e)/Q(a)) = `target`
/// (≤ 0): the far-tail inverse CDF in the form that needs no tail mass as a double.
///
/// ln Q is concave, so Newton's method started right of the root stays right of it and
/// converges monotonically. Two starts lie right of the root, and the nearer is taken: the
/// root of the tangent at e = 0, e = −target/(φ/Q)(a) (a concave function lies below its
/// tangent), close for a small excess; and the root of the quadratic part alone,
/// e·(a + e/2) = −target, i.e. e = √(a² − 2·target) − a (formed as a ratio with `hypot`,
/// overflow-free; the erfcx factor only lowers the ratio), close for a large one. For large
/// a this is the exponential limit: a·e → Exp(1) in distribution.
fn tail_excess(a: f64, e_max: f64, target: f64) -> f64 {
    if target >= 0.0 || target.is_nan() {
        return 0.0;
    }
    if target == f64::NEG_INFINITY {
        return e_max;
    }
    let two_l = -2.0 * target;
    let tangent = -target / inverse_mills(a);
    let quadratic = two_l / (a + a.hypot(two_l.sqrt()));
    let mut e = tangent.min(quadratic).min(e_max);
    for _ in 0..100 {
        let g = ln_tail_ratio(a, e) - target;
        if g >= 0.0 || g.is_nan() {
            break;
        }
        // |d/de ln Q(a + e)| = φ/Q.
        let slope = inverse_mills(a + e);
        let next = (e + g / slope).max(0.0);
        if next >= e || next.is_nan() {
            break;
        }
        let step = e - next;
        e = next;
        if step <= 2.0 * f64::EPSILON * e {
            break;
        }
    }
    e
}

/// The excess over the near bound a ≥ 0 of the quantile at `u` of N(0,1) truncated to
/// [a, a + w]: with R = Q(a + w)/Q(a), solves ln(Q(a + e)/Q(a)) = ln(1 − u(1 − R)) counted
/// from a (`from_top = false`), or = ln(R + u(1 − R)) counted from the far end (`from_top =
/// true`, for the mirrored lower tail; no 1 − u is formed). The width w is given, not formed
/// from the standardised bounds, so a truncation narrow against its distance from the mean
/// (mean 1e300, sd 1e299 on [0, 1]) keeps its shape.
fn tail_excess_at(a: f64, w: f64, u: f64, from_top: bool) -> f64 {
    if a == f64::INFINITY {
        return 0.0; // all the mass sits at the near bound
    }
    let ln_r = if w == f64::INFINITY {
        f64::NEG_INFINITY
    } else {
        ln_tail_ratio(a, w)
    };
    let one_minus_r = -ln_r.exp_m1();
    let target = if from_top {
        (ln_r.exp() + u * one_minus_r).ln()
    } else {
        (-u * one_minus_r).ln_1p()
    };
    tail_excess(a, w, target).min(w)
}

/// `x` limited to [lo, hi] without the panics of `f64::clamp` (lo > hi or a NaN bound give a
/// value, not an abort).
#[inline]
fn limit(x: f64, lo: f64, hi: f64) -> f64 {
    x.max(lo).min(hi)
}

/// The point a fraction `t` ∈ [0, 1] of the way from `lo` to `hi` (lo < hi), inside [lo, hi]
/// and finite for any finite bounds: `lo + t (hi − lo)`, or `(1 − t) lo + t hi` where hi − lo
/// would overflow (bounds of opposite signs, so neither term can).
pub(crate) fn lerp(lo: f64, hi: f64, t: f64) -> f64 {
    let width = hi - lo;
    let x = if width.is_finite() {
        lo + t * width
    } else {
        (1.0 - t) * lo + t * hi
    };
    limit(x, lo, hi)
}

/// The quantile at `u` of N(0,1) truncated to [a, b] (a < b, either may be infinite); used
/// for truncations around the mean (a < 0 < b), whose mass is at least of order the width.
///
/// With M = Φ(b) − Φ(a), the target Φ(x) = Φ(a) + uM is formed in whichever of three
/// forms keeps its relative accuracy — centred (Φ − ½, near the middle), lower-tail
/// mass Φ(a) + uM, or upper-tail mass Q(a) − uM — and fed to the matching branch of
/// AS241, so no bound is ever lost to 1 − Φ cancellation: truncation to [5, 6] or
/// [−6, −5] is as accurate as no truncation.
fn std_truncated_quantile(a: f64, b: f64, u: f64) -> f64 {
    let (pa, qa, ca) = normal_parts(a);
    let (pb, qb, cb) = normal_parts(b);
    let mass = if a >= 0.0 {
        qa - qb
    } else if b <= 0.0 {
        pb - pa
    } else {
        cb - ca
    };
    let c = ca + u * mass;
    // The tail masses are ≥ 0 in exact arithmetic; rounding must not make one negative
    // (whose log is NaN) next to u = 1.
    let z = if c.abs() <= 0.425 {
        as241_central(c)
    } else if c < 0.0 {
        -as241_tail((-(pa + u * mass).max(0.0).ln()).sqrt())
    } else {
        as241_tail((-(qa - u * mass).max(0.0).ln()).sqrt())
    };
    limit(z, a, b)
}

/// The largest |z| a normal draw takes: the standard normal quantile is limited to
/// [−Z_MAX, Z_MAX], so a normal with mean m and sd s draws only from m ± Z_MAX·s (see
/// [`support`]).
///
/// Every uniform fed to a quantile lies in [2⁻⁵³, 1 − 2⁻⁵³]: [`sample`] uses
/// [`bits_to_open_unit`] (odd multiples of 2⁻⁵³), and the design uniforms are multiples of
/// 2⁻⁵³ below 1 held off 0 by 2⁻⁵³. The largest |Φ⁻¹(u)| they reach is
/// |Φ⁻¹(2⁻⁵³)| = 8.2095361516013869 (50-digit reference; AS241 gives the same double), so the
/// limit never changes a draw; it makes the bound a guarantee and [`quantile`] finite at
/// u = 0 and 1. The Gauss–Markov density profile limits its normals to the same value.
pub const Z_MAX: f64 = 8.3;

/// The values [`quantile`] can return for `d`, as (lowest, highest): the bounds of a uniform or
/// truncated normal, and mean ∓ Z_MAX·sd for a normal, formed exactly as [`quantile`] forms
/// its extremes (so the bounds are attained, not approximated).
pub fn support(d: &Distribution) -> (f64, f64) {
    match *d {
        Distribution::Uniform { min, max } | Distribution::TruncatedNormal { min, max, .. } => {
            (min, max)
        }
        Distribution::Normal { mean, sd } => (mean + sd * -Z_MAX, mean + sd * Z_MAX),
    }
}

/// The inverse CDF of `d` at `u` ∈ [0, 1]. Total: it never panics, and for the parameter sets
/// a spec accepts (finite, sd > 0, min < max) it is finite, inside [`support`] and
/// non-decreasing in u. Parameters a spec refuses (NaN, min > max) give NaN.
///
/// * `Uniform`: `min + u (max − min)`, or `(1 − u) min + u max` where max − min would overflow;
///   limited to [min, max].
/// * `Normal`: `mean + sd Φ⁻¹(u)` with Φ⁻¹ limited to ±[`Z_MAX`].
/// * `TruncatedNormal` around its mean (min < mean < max): the normal's inverse CDF on
///   [Φ(α), Φ(β)], α, β the standardised bounds, with the target probability formed on
///   whichever side keeps it accurate (AS241).
/// * `TruncatedNormal` with the mean outside [min, max]: the near bound plus sd times the
///   excess over it, which solves ln(Q(α + e)/Q(α)) = ln(1 − u(1 − R)) in log space
///   (`tail_excess`): no tail mass is formed, so bounds any number of sd out (mean 0,
///   sd 1e-3 on [5, 6], or sd 1e-300) keep full precision, and for α → ∞ it tends to the
///   exponential limit α·e → Exp(1). Always within [min, max]; infinite bounds are allowed.
///
/// A zero sd gives the mean (limited to [min, max] for the truncated normal).
pub fn quantile(d: &Distribution, u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    match *d {
        Distribution::Uniform { min, max } => {
            if min == max {
                return min;
            }
            if min > max || min.is_nan() || max.is_nan() {
                return f64::NAN;
            }
            lerp(min, max, u)
        }
        Distribution::Normal { mean, sd } => {
            if sd == 0.0 {
                mean
            } else {
                mean + sd * normal_quantile(u).clamp(-Z_MAX, Z_MAX)
            }
        }
        Distribution::TruncatedNormal { mean, sd, min, max } => {
            if min > max || min.is_nan() || max.is_nan() || mean.is_nan() || sd.is_nan() {
                return f64::NAN;
            }
            let sd = sd.abs();
            if sd == 0.0 || min == max {
                return limit(mean, min, max);
            }
            let a = (min - mean) / sd;
            let b = (max - mean) / sd;
            // With the mean outside [min, max], the draw is the near bound plus sd times the
            // excess over it, solved in log space: exact however far out the bounds lie, and
            // no cancellation in mean + sd·z.
            let x = if a >= 0.0 {
                min + sd * tail_excess_at(a, (max - min) / sd, u, false)
            } else if b <= 0.0 {
                max - sd * tail_excess_at(-b, (max - min) / sd, u, true)
            } else {
                mean + sd * std_truncated_quantile(a, b, u)
            };
            limit(x, min, max)
        }
    }
}

/// One Monte Carlo draw from `d`: [`quantile`] of a uniform in the open interval (0, 1)
/// made from one `next_u64` of `rng` (52 bits, never 0 or 1, so never infinite).
///
/// Exactly one word is consumed per draw, whatever the variant, so the position of
/// later draws in a stream never depends on which distributions came before.
pub fn sample<R: rand::Rng + ?Sized>(d: &Distribution, rng: &mut R) -> f64 {
    quantile(d, bits_to_open_unit(rng.next_u64()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn erfc_small_values() {
        assert_eq!(erfc(0.0), 1.0);
        assert!((erfc(1.0) / 0.157_299_207_050_285_13 - 1.0).abs() < 4e-16);
        assert!((erfc(-1.0) - 1.842_700_792_949_714_9).abs() < 4e-16);
    }

    #[test]
    fn ln_tail_ratio_matches_the_ratio_of_tail_masses() {
        // Below the far tail: exact to ~1e-15 absolute. References from 60-digit mpmath,
        // log(erfc((a+e)/√2)/erfc(a/√2)) at the exact doubles a, e.
        for (a, e, want) in [
            (3.0, 0.5, -1.758_339_086_833_743_391_7),
            (8.0, 1e-3, -0.008_121_860_950_342_991_223_8),
            (20.0, 1e-3, -0.020_050_251_836_937_496_376),
            (20.0, 7.0, -164.798_987_097_559_088_64),
        ] {
            let got = ln_tail_ratio(a, e);
            assert!(
                (got - want).abs() <= 4e-15 * (1.0 + want.abs()),
                "a={a}, e={e}: {got} vs {want}"
            );
        }
        // The far tail, where neither mass is a double, down to tiny excesses. References
        // from 80-digit mpmath, log(erfc((a+e)/√2)/erfc(a/√2)) at the exact doubles a, e.
        for (a, e, want) in [
            (40.0, 0.5, -20.137_407_230_284_230_191),
            (40.0, 1e-9, -4.002_496_884_770_695_488_2e-8),
            (36.0, 1e-12, -3.602_773_507_528_155_946_1e-11),
            (30.0, 2.5, -78.204_879_181_337_102_804),
            (1e3, 1e-15, -1.000_000_999_998_000_088_2e-12),
            (5000.0, 2e-4, -1.000_000_059_999_996_047_9),
            (1e5, 1e-5, -1.000_000_000_150_000_081_8),
            (1e8, 3e-8, -3.000_000_000_000_000_481_9),
            (1e10, 3e-10, -2.999_999_999_999_999_980_1),
        ] {
            let got = ln_tail_ratio(a, e);
            assert!(
                (got / want - 1.0).abs() < 4e-15,
                "a={a}, e={e}: {got} vs {want}"
            );
        }
        assert!(ln_tail_ratio(1.7e308, 1e-308).is_finite());
    }
}
