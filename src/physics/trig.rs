//! `sin_cos` for the equations of motion: inline and branch-free where the libm call is
//! neither. A right-hand side takes three (γ, ψ, latitude); through glibc's `sincos` they
//! were 40 % of an unguided case's instructions on a general heading, and the call can be
//! neither inlined nor overlapped with the rest of the right-hand side.
//!
//! The method is the classic one (fdlibm's, as in musl and glibc's slow path): the argument
//! reduced by the nearest multiple of π/2 in two parts (Cody–Waite), then the minimax
//! polynomials of fdlibm's `__kernel_sin` and `__kernel_cos` on [−π/4, π/4], and the quadrant
//! picked without a branch. Within 1 ulp of the correctly rounded result for |x| < 2²⁰ π/2
//! (tested against `f64::sin_cos` below); beyond that, and for non-finite x, it is
//! `f64::sin_cos` itself.

/// π/2 to 33 bits, so that n·PIO2_HI is exact for |n| < 2²⁰.
const PIO2_HI: f64 = 1.570_796_326_734_125_6;
/// π/2 − PIO2_HI.
const PIO2_LO: f64 = 6.077_100_506_506_192e-11;
/// Where the two-part reduction stops being exact enough: |x| below 2²⁰ · π/2.
const REDUCE_MAX: f64 = 1_647_099.0;
/// 1.5 · 2⁵²: adding and removing it rounds a double below 2⁵¹ to the nearest integer.
const ROUND: f64 = 6_755_399_441_055_744.0;

// fdlibm k_sin.c (the decimal values of its hex constants, shortest round-trip): sin(x) ≈ x + x³(S1 + x² P(x²)) on [−π/4, π/4].
const S1: f64 = -1.666_666_666_666_663_2e-1;
const S2: f64 = 8.333_333_333_322_49e-3;
const S3: f64 = -1.984_126_982_985_795e-4;
const S4: f64 = 2.755_731_370_707_006_8e-6;
const S5: f64 = -2.505_076_025_340_686_3e-8;
const S6: f64 = 1.589_690_995_211_55e-10;
// fdlibm k_cos.c: cos(x) ≈ 1 − x²/2 + x⁴ Q(x²) on [−π/4, π/4].
const C1: f64 = 4.166_666_666_666_66e-2;
const C2: f64 = -1.388_888_888_887_411e-3;
const C3: f64 = 2.480_158_728_947_673e-5;
const C4: f64 = -2.755_731_435_139_066_3e-7;
const C5: f64 = 2.087_572_321_298_175e-9;
const C6: f64 = -1.135_964_755_778_819_5e-11;

/// The polynomials on [−π/4, π/4]: (sin r, cos r).
#[inline(always)]
fn kernels(r: f64) -> (f64, f64) {
    let z = r * r;
    let w = z * z;
    let sr = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let s = r + z * r * (S1 + z * sr);
    let cr = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let one_minus = 1.0 - hz;
    let c = one_minus + (((1.0 - one_minus) - hz) + z * cr);
    (s, c)
}

/// (sin x, cos x).
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    let ax = x.abs();
    // Within [−π/4, π/4] (the flight-path angle and the latitude nearly always, the
    // heading often) no reduction: the kernels alone.
    if ax <= std::f64::consts::FRAC_PI_4 {
        return kernels(x);
    }
    // One comparison that sends NaN to libm too (an `is_nan` costs two instructions more).
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(ax < REDUCE_MAX) {
        return x.sin_cos();
    }
    // n = round(2x/π) by the 1.5·2⁵² trick: its low bits are n's, two's complement.
    let shifted = x * std::f64::consts::FRAC_2_PI + ROUND;
    let q = shifted.to_bits();
    let n = shifted - ROUND;
    let (s, c) = kernels((x - n * PIO2_HI) - n * PIO2_LO);
    // Quadrant n mod 4: (s, c), (c, −s), (−s, −c), (−c, s).
    let swap = q & 1 == 1;
    let (a, b) = if swap { (c, s) } else { (s, c) };
    let sin_sign = if q & 2 == 2 { -1.0 } else { 1.0 };
    let cos_sign = if q.wrapping_add(1) & 2 == 2 {
        -1.0
    } else {
        1.0
    };
    (sin_sign * a, cos_sign * b)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place (of the larger magnitude), 0 for equal values.
    fn ulps(a: f64, b: f64) -> f64 {
        if a == b {
            return 0.0;
        }
        let scale = a.abs().max(b.abs());
        (a - b).abs() / (scale * f64::EPSILON)
    }

    /// Against libm over the arguments a flight gives it (|γ|, latitude ≤ π/2, ψ over a few
    /// turns), and far out to the reduction's bound: within 1 ulp for sin and cos wherever
    /// the value is not itself tiny, and within one ulp of 1 (2.2e-16) absolute everywhere.
    #[test]
    fn agrees_with_libm() {
        let mut worst_ulp: f64 = 0.0;
        let mut worst_abs: f64 = 0.0;
        let mut check = |x: f64| {
            let (s, c) = sin_cos(x);
            let (ls, lc) = x.sin_cos();
            for (v, l) in [(s, ls), (c, lc)] {
                worst_abs = worst_abs.max((v - l).abs());
                if l.abs() > 1e-3 {
                    worst_ulp = worst_ulp.max(ulps(v, l));
                }
            }
        };
        let n = 200_000;
        for i in 0..=n {
            check(-20.0 + 40.0 * i as f64 / n as f64);
        }
        for i in 0..=n {
            check(-REDUCE_MAX + 2.0 * REDUCE_MAX * i as f64 / n as f64 * 0.999_999);
        }
        // Near the quadrant boundaries and zero, where the reduction cancels.
        for k in -8..=8 {
            let b = k as f64 * std::f64::consts::FRAC_PI_2;
            for e in [0.0, 1e-300, 1e-12, 1e-8, -1e-12, -1e-8] {
                check(b + e);
            }
        }
        assert!(worst_ulp <= 1.0, "{worst_ulp} ulp");
        assert!(worst_abs <= f64::EPSILON, "{worst_abs} absolute");
    }

    #[test]
    fn the_quadrants_and_the_edges() {
        use std::f64::consts::{FRAC_PI_2, PI};
        let close = |(s, c): (f64, f64), (es, ec): (f64, f64)| {
            assert!((s - es).abs() < 1e-15 && (c - ec).abs() < 1e-15, "{s} {c}");
        };
        close(sin_cos(0.0), (0.0, 1.0));
        close(sin_cos(FRAC_PI_2), (1.0, 0.0));
        close(sin_cos(PI), (0.0, -1.0));
        close(sin_cos(-FRAC_PI_2), (-1.0, 0.0));
        close(sin_cos(3.0 * FRAC_PI_2), (-1.0, 0.0));
        // Beyond the reduction and non-finite: libm's answer.
        assert_eq!(sin_cos(1e10), 1e10f64.sin_cos());
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        let (s, c) = sin_cos(f64::INFINITY);
        assert!(s.is_nan() && c.is_nan());
    }
}
