//! The propagators on problems with closed-form solutions: convergence orders measured from the
//! global error at halved steps (RK4 4; Dormand–Prince 5), the order of their continuous
//! extensions, tolerance proportionality of the adaptive method, and event location on a
//! known root. The expected orders are the methods' theoretical ones; the slopes are measured.

use super::events::locate_zero;
use super::*;

/// The harmonic oscillator x'' = −x as y = (x, v): x = cos t, v = −sin t from (1, 0).
struct Oscillator;

impl OdeSystem<2> for Oscillator {
    fn rhs(&self, _t: f64, y: &State<2>) -> State<2> {
        State::<2>::new(y[1], -y[0])
    }
}

fn exact(t: f64) -> State<2> {
    State::<2>::new(t.cos(), -t.sin())
}

/// y' = y cos t, y(0) = 1: y = exp(sin t) (non-autonomous, non-linear in t).
struct Scalar;

impl OdeSystem<1> for Scalar {
    fn rhs(&self, t: f64, y: &State<1>) -> State<1> {
        State::<1>::new(y[0] * t.cos())
    }
}

/// Steps of `h` from 0 to `t_end` (every step ends at a `t_limit`; an adaptive method's first
/// interval may take a few smaller steps while it grows to `h`); the error at the end and the
/// largest error of the continuous extension at each step's midpoint.
fn fixed_steps<P: Propagator<N>, S: OdeSystem<N>, const N: usize>(
    p: &mut P,
    sys: &S,
    y0: State<N>,
    h: f64,
    t_end: f64,
    exact: impl Fn(f64) -> State<N>,
) -> (f64, f64) {
    let n = (t_end / h).round() as usize;
    let (mut t, mut y) = (0.0, y0);
    let mut dense = 0.0f64;
    for i in 0..n {
        let limit = (i + 1) as f64 * h;
        let mut steps = 0;
        while t < limit - 1e-12 {
            let s = p.step(sys, t, &y, limit).unwrap();
            let mid = s.t0 + 0.5 * s.h;
            dense = dense.max((s.eval(mid) - exact(mid)).norm());
            t = s.t1();
            y = s.y1;
            steps += 1;
        }
        assert!(i < 3 || steps == 1, "step {i} of {h} s took {steps} steps");
    }
    ((y - exact(t)).norm(), dense)
}

/// The order log2(e(h) / e(h/2)) of each halving of the step, and the errors.
fn slopes(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

fn loose_dopri<const N: usize>(h: f64) -> DormandPrince54<N> {
    // Tolerances so loose that every step is accepted at the largest step allowed.
    DormandPrince54::new(
        AdaptiveSettings {
            rtol: 0.5,
            h_max_s: h,
            h_min_s: 1e-12,
            max_steps: 1_000_000,
        },
        State::<N>::repeat(1e6),
    )
}

#[test]
fn rk4_converges_with_order_4_and_its_extension_with_order_4() {
    let hs = [0.2, 0.1, 0.05, 0.025];
    let (mut end, mut mid) = (Vec::new(), Vec::new());
    for h in hs {
        let mut p = Rk4::<2>::new(h, 1_000_000);
        let (e, d) = fixed_steps(&mut p, &Oscillator, exact(0.0), h, 10.0, exact);
        end.push(e);
        mid.push(d);
    }
    for s in slopes(&end) {
        assert!(
            (s - 4.0).abs() < 0.1,
            "RK4 global order {s}, errors {end:?}"
        );
    }
    // The cubic Hermite extension is locally O(h⁴): the midpoint error falls as h⁴.
    for s in slopes(&mid) {
        assert!(
            (s - 4.0).abs() < 0.25,
            "RK4 dense order {s}, errors {mid:?}"
        );
    }
}

#[test]
fn dormand_prince_converges_with_order_5_and_its_extension_with_order_4_or_better() {
    let hs = [0.4, 0.2, 0.1, 0.05];
    for (name, end, mid) in [
        {
            let (mut end, mut mid) = (Vec::new(), Vec::new());
            for h in hs {
                let (e, d) = fixed_steps(
                    &mut loose_dopri::<2>(h),
                    &Oscillator,
                    exact(0.0),
                    h,
                    10.0,
                    exact,
                );
                end.push(e);
                mid.push(d);
            }
            ("oscillator", end, mid)
        },
        {
            let (mut end, mut mid) = (Vec::new(), Vec::new());
            let ex = |t: f64| State::<1>::new(t.sin().exp());
            // Asymptotic from h ≈ 0.2 (sin t varies on the scale of 1).
            for h in hs.map(|h| h / 2.0) {
                let (e, d) = fixed_steps(&mut loose_dopri::<1>(h), &Scalar, ex(0.0), h, 10.0, ex);
                end.push(e);
                mid.push(d);
            }
            ("exp(sin t)", end, mid)
        },
    ] {
        for s in slopes(&end) {
            assert!(
                (s - 5.0).abs() < 0.35,
                "{name}: DOPRI5 global order {s}, errors {end:?}"
            );
        }
        // Hairer's dense output is of order 4 (local error O(h⁵)).
        for s in slopes(&mid) {
            assert!(s > 3.8, "{name}: DOPRI5 dense order {s}, errors {mid:?}");
        }
    }
}

#[test]
fn adaptive_error_follows_the_tolerance() {
    // Tolerance proportionality: over 10 periods the global error scales about as rtol (the
    // controller aims the local error at it); three decades of rtol give 2.5 to 3.5 decades of
    // error, and the error stays within a factor 100 of rtol.
    let run = |rtol: f64| {
        let mut p = DormandPrince54::<2>::new(
            AdaptiveSettings {
                rtol,
                h_max_s: 10.0,
                h_min_s: 1e-12,
                max_steps: 1_000_000,
            },
            State::<2>::repeat(rtol * 1e-3),
        );
        let (mut t, mut y) = (0.0, exact(0.0));
        let t_end = 20.0 * std::f64::consts::PI;
        while t < t_end {
            let s = p.step(&Oscillator, t, &y, t_end).unwrap();
            t = s.t1();
            y = s.y1;
        }
        (y - exact(t)).norm()
    };
    let (e6, e9) = (run(1e-6), run(1e-9));
    let decades = (e6 / e9).log10();
    assert!(
        (2.5..=3.5).contains(&decades),
        "{e6:e} → {e9:e}: {decades} decades"
    );
    assert!(e6 < 1e-4 && e9 < 1e-7, "{e6:e}, {e9:e}");
}

#[test]
fn an_event_is_located_on_the_continuous_extension() {
    // x = cos t falls through 0 at t = π/2 (and 3π/2); found on the dense output of steps of up
    // to 1 s, to the extension's accuracy.
    let mut p = DormandPrince54::<2>::new(
        AdaptiveSettings {
            rtol: 1e-10,
            h_max_s: 1.0,
            h_min_s: 1e-12,
            max_steps: 100_000,
        },
        State::<2>::repeat(1e-12),
    );
    let (mut t, mut y) = (0.0, exact(0.0));
    let mut roots = Vec::new();
    while t < 5.0 {
        let s = p.step(&Oscillator, t, &y, 5.0).unwrap();
        if s.y0[0] > 0.0 && s.y1[0] <= 0.0 || s.y0[0] < 0.0 && s.y1[0] >= 0.0 {
            let r = locate_zero(
                |tt| s.eval_component(tt, 0),
                s.t0,
                s.t1(),
                s.y0[0],
                s.y1[0],
                1e-12,
            );
            roots.push(r);
        }
        t = s.t1();
        y = s.y1;
    }
    let pi = std::f64::consts::PI;
    assert_eq!(roots.len(), 2, "{roots:?}");
    assert!(
        (roots[0] - pi / 2.0).abs() < 1e-9,
        "{}",
        roots[0] - pi / 2.0
    );
    assert!(
        (roots[1] - 1.5 * pi).abs() < 1e-9,
        "{}",
        roots[1] - 1.5 * pi
    );
}

#[test]
fn locate_zero_brackets_a_known_root_fast() {
    // t³ = 2 on [0, 3]: the root is 2^(1/3); the Illinois method needs few evaluations.
    let mut n = 0;
    let r = locate_zero(
        |t| {
            n += 1;
            t * t * t - 2.0
        },
        0.0,
        3.0,
        -2.0,
        25.0,
        1e-13,
    );
    assert!((r - 2f64.cbrt()).abs() < 1e-12, "{r}");
    assert!(n < 30, "{n} evaluations");
    // The returned time is on the "after" side: the event has happened there.
    assert!(r * r * r - 2.0 >= 0.0);
    // A root at the end of the bracket is returned as is.
    assert_eq!(locate_zero(|t| t - 1.0, 0.0, 1.0, -1.0, 0.0, 1e-12), 1.0);
}
