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
pub fn maximize<F: FnMut(f64) -> f64>(mut f: F, a: f64, b: f64, t_tol: f64) -> (f64, f64) {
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
