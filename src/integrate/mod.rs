//! Integration layer: one-step propagators with dense output, shared by every dynamics model.
//!
//! A propagator advances an [`OdeSystem`] by one accepted step and returns a [`Step`] that carries
//! a continuous extension over the step, so that events ([`events`]) and extrema are located on
//! the interpolant rather than rounded to step boundaries. One driver ([`driver::propagate`])
//! owns the loop for every flight; the flight decides what happens between steps (phase
//! changes, the paper's "dependent variables", Section III.A, control updates), which keeps
//! one integrator usable for atmospheric entry and cislunar flight alike.
//!
//! States are fixed-size `nalgebra` vectors, so a step allocates nothing.

pub mod dopri5;
pub mod driver;
pub mod events;
pub mod rk4;

use nalgebra::SVector;

pub use dopri5::{AdaptiveSettings, DormandPrince54};
pub use rk4::{advance, Rk4, DEFAULT_DT_S as DEFAULT_RK4_DT_S};

/// A state vector of `N` components.
pub type State<const N: usize> = SVector<f64, N>;

/// A first-order system dy/dt = f(t, y).
pub trait OdeSystem<const N: usize> {
    fn rhs(&self, t: f64, y: &State<N>) -> State<N>;

    /// The step an adaptive method should try from `(t, y)` (derivative `dydt`) instead of `h`,
    /// so that it does not straddle a point where the right-hand side has a kink (a layer
    /// boundary of the atmosphere, the end of a canopy fill). A step across a kink is only
    /// first-order accurate there: the error control answers with rejections and a run of
    /// small steps, where one step ending at the kink costs nothing extra. Default: no kinks.
    #[inline]
    fn limit_step(&self, _t: f64, _y: &State<N>, _dydt: &State<N>, h: f64) -> f64 {
        h
    }
}

/// One accepted step from `t0` to `t0 + h`, with the derivative at both ends and a continuous
/// extension. The extension is stored in the nested form of Hairer's DOPRI5 dense output,
/// `y(θ) = r1 + θ (r2 + (1−θ) (r3 + θ (r4 + (1−θ) r5)))`, θ = (t − t0)/h; with `r5 = 0` this is
/// the cubic Hermite interpolant, which is what the fixed-step RK4 provides.
#[derive(Clone, Copy, Debug)]
pub struct Step<const N: usize> {
    pub t0: f64,
    pub h: f64,
    pub y0: State<N>,
    pub y1: State<N>,
    pub f0: State<N>,
    pub f1: State<N>,
    r3: State<N>,
    r4: State<N>,
    r5: State<N>,
}

impl<const N: usize> Default for Step<N> {
    /// A zero step at t = 0 (a slot to be filled).
    fn default() -> Self {
        let z = State::<N>::zeros();
        Self::hermite(0.0, 0.0, z, z, z, z)
    }
}

impl<const N: usize> Step<N> {
    /// Builds the cubic Hermite extension from end values and end derivatives.
    pub fn hermite(
        t0: f64,
        h: f64,
        y0: State<N>,
        y1: State<N>,
        f0: State<N>,
        f1: State<N>,
    ) -> Self {
        let dy = y1 - y0;
        let r3 = f0 * h - dy;
        let r4 = dy - f1 * h - r3;
        Self {
            t0,
            h,
            y0,
            y1,
            f0,
            f1,
            r3,
            r4,
            r5: State::zeros(),
        }
    }

    /// The step's end time.
    #[inline]
    pub fn t1(&self) -> f64 {
        self.t0 + self.h
    }

    /// The continuous extension at time `t` (meant for t in [t0, t1]).
    #[inline]
    pub(crate) fn eval(&self, t: f64) -> State<N> {
        let th = (t - self.t0) / self.h;
        let th1 = 1.0 - th;
        let dy = self.y1 - self.y0;
        self.y0 + (dy + (self.r3 + (self.r4 + self.r5 * th1) * th) * th1) * th
    }

    /// One component of the continuous extension at `t` (cheaper than [`Step::eval`]).
    #[inline]
    pub(crate) fn eval_component(&self, t: f64, i: usize) -> f64 {
        let th = (t - self.t0) / self.h;
        let th1 = 1.0 - th;
        let dy = self.y1[i] - self.y0[i];
        self.y0[i] + (dy + (self.r3[i] + (self.r4[i] + self.r5[i] * th1) * th) * th1) * th
    }
}

/// Work counters of a propagator.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    pub accepted: u64,
    pub rejected: u64,
    pub rhs_evals: u64,
}

/// Why a step could not be taken.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IntegrationError {
    #[error("non-finite derivative or state at t = {t:.6} s")]
    NonFinite { t: f64 },
    #[error("step size {h:.3e} s fell below the minimum at t = {t:.6} s")]
    StepSizeUnderflow { t: f64, h: f64 },
    #[error("more than {limit} steps")]
    TooManySteps { limit: u64 },
}

/// A one-step method with dense output. The driver ([`driver::propagate`]) loops; between
/// calls a flight may change the system (a new phase, a control update), and the driver then
/// calls [`Propagator::restart`], which drops anything remembered from the previous step's
/// derivative (FSAL) because it is no longer valid.
pub trait Propagator<const N: usize> {
    /// Takes one accepted step from `(t, y)`, never beyond `t_limit`, into `out`.
    fn step_into<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t: f64,
        y: &State<N>,
        t_limit: f64,
        out: &mut Step<N>,
    ) -> Result<(), IntegrationError>;

    /// [`step_into`](Self::step_into) returning the step. The driver uses `step_into` with
    /// two slots in turn, so that no step (some 60 numbers) is copied per step.
    fn step<S: OdeSystem<N>>(
        &mut self,
        sys: &S,
        t: f64,
        y: &State<N>,
        t_limit: f64,
    ) -> Result<Step<N>, IntegrationError> {
        let mut step = Step::default();
        self.step_into(sys, t, y, t_limit, &mut step)?;
        Ok(step)
    }

    /// Forgets the derivative carried over from the last step (after a discontinuity).
    fn restart(&mut self);

    /// Replaces the per-component absolute tolerance (a new phase may care about other
    /// components). Fixed-step methods ignore it.
    fn set_abs_tolerance(&mut self, _atol: State<N>) {}

    fn stats(&self) -> Stats;
}

/// The integrator a case uses; chosen at run time, monomorphised in the hot loop.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub enum IntegratorChoice {
    /// Dormand–Prince 5(4) with error control and dense output (the kernel's default).
    Adaptive(AdaptiveSettings),
    /// The paper's fixed-step RK4 (Eq. 1) with the given step in seconds.
    Rk4 { dt_s: f64 },
}

impl Default for IntegratorChoice {
    fn default() -> Self {
        Self::Adaptive(AdaptiveSettings::default())
    }
}

#[inline]
pub(crate) fn all_finite<const N: usize>(v: &State<N>) -> bool {
    v.iter().all(|x| x.is_finite())
}

#[cfg(test)]
mod tests;
