//! The paper's fixed-step fourth-order Runge–Kutta (Eq. 1).
//!
//! The derivative at the end of a step is the first stage of the next, so keeping it costs
//! nothing and gives every step a cubic Hermite extension for event location. Whatever the
//! caller changes between steps (the paper's dependent variables, Section III.A) is held
//! constant within a step.

use super::{all_finite, IntegrationError, OdeSystem, Propagator, State, Stats, Step};

/// The step when none is given, s (the paper gives none): 5× inside the largest step that
/// keeps every case's status (`campaign::spec::MAX_RK4_DT_S`).
pub const DEFAULT_DT_S: f64 = 0.1;

/// One classic RK4 step of `h` from `(t, y)`, without dense output: four right-hand sides
/// (for a predictor that needs only the end point).
#[inline]
pub fn advance<S: OdeSystem<N>, const N: usize>(sys: &S, t: f64, y: &State<N>, h: f64) -> State<N> {
    advance_from(sys, t, y, h, sys.rhs(t, y))
}

/// [`advance`] with the derivative at the start already known.
#[inline(always)]
fn advance_from<S: OdeSystem<N>, const N: usize>(
    sys: &S,
    t: f64,
    y: &State<N>,
    h: f64,
    f0: State<N>,
) -> State<N> {
    // Eq. 1, with k_i written as derivatives rather than increments.
    let k1 = f0;
    let k2 = sys.rhs(t + 0.5 * h, &(y + k1 * (0.5 * h)));
    let k3 = sys.rhs(t + 0.5 * h, &(y + k2 * (0.5 * h)));
    let k4 = sys.rhs(t + h, &(y + k3 * h));
    y + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0)
}

#[derive(Clone, Debug)]
pub struct Rk4<const N: usize> {
    dt: f64,
    max_steps: u64,
    carry: Option<(f64, State<N>)>,
    stats: Stats,
}

impl<const N: usize> Rk4<N> {
    pub fn new(dt_s: f64, max_steps: u64) -> Self {
        Self {
            dt: dt_s,
            max_steps,
            carry: None,
            stats: Stats::default(),
        }
    }
}

impl<const N: usize> Propagator<N> for Rk4<N> {
    fn step_into<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t: f64,
        y: &State<N>,
        t_limit: f64,
        out: &mut Step<N>,
    ) -> Result<(), IntegrationError> {
        if self.stats.accepted >= self.max_steps {
            return Err(IntegrationError::TooManySteps {
                limit: self.max_steps,
            });
        }
        let f0 = match self.carry {
            Some((tc, f)) if tc == t => f,
            _ => {
                self.stats.rhs_evals += 1;
                sys.rhs(t, y)
            }
        };
        let h = self.dt.min(t_limit - t);
        let y1 = advance_from(sys, t, y, h, f0);
        let f1 = sys.rhs(t + h, &y1);
        self.stats.rhs_evals += 4;
        if !all_finite(&y1) || !all_finite(&f1) {
            return Err(IntegrationError::NonFinite { t: t + h });
        }
        self.stats.accepted += 1;
        self.carry = Some((t + h, f1));
        *out = Step::hermite(t, h, *y, y1, f0, f1);
        Ok(())
    }

    fn restart(&mut self) {
        self.carry = None;
    }

    fn stats(&self) -> Stats {
        self.stats
    }
}
