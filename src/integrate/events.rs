//! Events located on a step's continuous extension: sign changes of a scalar function of the
//! state (a Mach number reaching 1, an altitude reaching 0) and interior maxima (peak load,
//! peak heat rate), so that neither is rounded to a step boundary.

/// Direction in which an event function must cross zero to count.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    Falling,
    Rising,
    Either,
}

impl Direction {
    /// Whether `g0 → g1` is a crossing in this direction (zero at the start does not count:
    /// the previous step already reported it).
    #[inline]
    pub fn crosses(self, g0: f64, g1: f64) -> bool {
        match self {
            Direction::Falling => g0 > 0.0 && g1 <= 0.0,
            Direction::Rising => g0 < 0.0 && g1 >= 0.0,
            Direction::Either => (g0 > 0.0 && g1 <= 0.0) || (g0 < 0.0 && g1 >= 0.0),
        }
    }
}

/// Zero of `g` in `[a, b]`, given end values `ga`, `gb` of opposite sign, to within `t_tol`.
/// `g` is typically an event function evaluated on a step's continuous extension.
/// Illinois-modified regula falsi: bracketing, hence never lost, and superlinear on the
/// smooth functions met here.
pub fn locate_zero<G: FnMut(f64) -> f64>(
    mut g: G,
    a: f64,
    b: f64,
    ga: f64,
    gb: f64,
    t_tol: f64,
) -> f64 {
    let (mut a, mut b) = (a, b);
    let (mut ga, mut gb) = (ga, gb);
    if gb == 0.0 {
        return b;
    }
    let mut side = 0i8;
    for _ in 0..200 {
        if (b - a).abs() <= t_tol {
            break;
        }
        let mut c = (a * gb - b * ga) / (gb - ga);
        // Guard against stagnation at an end: fall back to bisection.
        if !(c > a.min(b) && c < a.max(b)) {
            c = 0.5 * (a + b);
        }
        let gc = g(c);
        if gc == 0.0 {
            return c;
        }
        if (gc > 0.0) == (gb > 0.0) {
            b = c;
            gb = gc;
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            ga = gc;
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        }
    }
    // Return the end on the "after" side, so the event has happened at the returned time.
    b
}

/// Maximum of `f` over `[a, b]` by golden-section search to `t_tol`; returns `(t, f(t))`.
/// Meant for a bracket known to hold a single interior maximum.
pub(crate) fn maximize<F: FnMut(f64) -> f64>(mut f: F, a: f64, b: f64, t_tol: f64) -> (f64, f64) {
    const INV_PHI: f64 = 0.618_033_988_749_894_8;
    let (mut a, mut b) = (a, b);
    let mut x1 = b - INV_PHI * (b - a);
    let mut x2 = a + INV_PHI * (b - a);
    let mut f1 = f(x1);
    let mut f2 = f(x2);
    while (b - a) > t_tol {
        if f1 < f2 {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + INV_PHI * (b - a);
            f2 = f(x2);
        } else {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - INV_PHI * (b - a);
            f1 = f(x1);
        }
    }
    if f1 > f2 {
        (x1, f1)
    } else {
        (x2, f2)
    }
}

/// Maximum of a smooth `f` over `[a, b]` by Brent's method (golden section with parabolic
/// steps; Brent 1973, ch. 5) to `t_tol`; returns `(t, f(t))`. On a smooth peak the parabolic
/// steps converge superlinearly: about 8 evaluations where golden section needs about 25 for
/// the same bracket. It falls back on golden steps where the parabola is not trusted, so it
/// is never much worse. Meant, like [`maximize`], for a bracket holding one maximum.
pub(crate) fn maximize_smooth<F: FnMut(f64) -> f64>(
    mut f: F,
    a: f64,
    b: f64,
    t_tol: f64,
) -> (f64, f64) {
    // Written as a minimization of -f, as Brent states it.
    const GOLD: f64 = 0.381_966_011_250_105_1; // (3 − √5) / 2
    let (mut a, mut b) = (a.min(b), a.max(b));
    let mut x = a + GOLD * (b - a);
    let (mut w, mut v) = (x, x);
    let mut fx = -f(x);
    let (mut fw, mut fv) = (fx, fx);
    // d: the last step; e: the step before it (a parabola is trusted only if it moves less
    // than half of that, which rules out a parabolic crawl).
    let (mut d, mut e) = (0.0f64, 0.0f64);
    loop {
        let m = 0.5 * (a + b);
        let tol1 = f64::EPSILON.sqrt() * x.abs() * 1e-4 + t_tol / 3.0;
        let tol2 = 2.0 * tol1;
        if (x - m).abs() <= tol2 - 0.5 * (b - a) {
            return (x, -fx);
        }
        let mut parabolic = false;
        if e.abs() > tol1 {
            let r = (x - w) * (fx - fv);
            let q0 = (x - v) * (fx - fw);
            let mut p = (x - v) * q0 - (x - w) * r;
            let mut q = 2.0 * (q0 - r);
            if q > 0.0 {
                p = -p;
            } else {
                q = -q;
            }
            let e_prev = e;
            e = d;
            if p.abs() < (0.5 * q * e_prev).abs() && p > q * (a - x) && p < q * (b - x) {
                d = p / q;
                let u = x + d;
                if u - a < tol2 || b - u < tol2 {
                    d = tol1.copysign(m - x);
                }
                parabolic = true;
            }
        }
        if !parabolic {
            e = if x >= m { a - x } else { b - x };
            d = GOLD * e;
        }
        let u = if d.abs() >= tol1 {
            x + d
        } else {
            x + tol1.copysign(d)
        };
        let fu = -f(u);
        if fu <= fx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            (v, fv, w, fw, x, fx) = (w, fw, x, fx, u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv, w, fw) = (w, fw, u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Counts evaluations of `f`.
    fn counted(
        f: impl Fn(f64) -> f64,
    ) -> (impl FnMut(f64) -> f64, std::rc::Rc<std::cell::Cell<u32>>) {
        let n = std::rc::Rc::new(std::cell::Cell::new(0));
        let m = n.clone();
        (
            move |t| {
                m.set(m.get() + 1);
                f(t)
            },
            n,
        )
    }

    #[test]
    fn brent_finds_a_smooth_peak_in_few_evaluations() {
        // Peak of t·exp(−t/τ) at t = τ, value τ/e (hand calculation).
        let tau = 3.7;
        let f = |t: f64| t * (-t / tau).exp();
        let (g, ng) = counted(f);
        let (tg, _) = maximize(g, 0.0, 10.0, 1e-4);
        let (b, nb) = counted(f);
        let (tb, vb) = maximize_smooth(b, 0.0, 10.0, 1e-4);
        assert!((tb - tau).abs() < 1e-4, "t = {tb}");
        // Within 1e-4 of the peak the value is off by at most f''·δ²/2 ≈ 5e-10.
        assert!((vb - tau / std::f64::consts::E).abs() < 1e-9);
        assert!((tg - tau).abs() < 1e-4);
        assert!(
            nb.get() * 2 < ng.get(),
            "Brent {} vs golden {}",
            nb.get(),
            ng.get()
        );
    }

    #[test]
    fn brent_reaches_a_maximum_at_the_end_of_the_bracket() {
        // Monotone on the bracket: the maximum is the end b = 1.5.
        let (t, v) = maximize_smooth(|t: f64| t.sin(), 0.0, 1.5, 1e-6);
        assert!((t - 1.5).abs() < 1e-5, "t = {t}");
        assert!((v - 1.5f64.sin()).abs() < 1e-6);
        let (t, _) = maximize_smooth(|t: f64| -t, 0.0, 1.5, 1e-6);
        assert!(t.abs() < 1e-5, "t = {t}");
    }
}
