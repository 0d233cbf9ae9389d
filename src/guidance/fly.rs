//! Flying a case under guidance: the one place where a law is built from its settings and
//! flown by the kernel (campaigns, `reentry case` and the mission's entry all come here).

use crate::dynamics::entry::Planet;
use crate::integrate::driver::Sink;
use crate::kernel::control::ActuatorLimits;
use crate::kernel::TrajectorySample;
use crate::kernel::{simulate_controlled, CaseResult, EntryCase, EntryVehicle, KernelSettings};
use crate::physics::atmosphere::standard_table;
use crate::physics::density::DensityModel;

use super::predictor_corrector::{GuidanceSettings, PredictorCorrector, Target};
use super::target::Outcome;

/// What a guided flight needs beyond its case: the law's settings, the truth model's bank
/// actuator, the target, and the flight computer's vehicle model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Guided {
    pub settings: GuidanceSettings,
    pub limits: ActuatorLimits,
    pub target: Target,
    /// The nominal vehicle the flight computer is loaded with (never the dispersed one).
    pub onboard: EntryVehicle,
}

/// Flies `case` in the (truth) atmosphere `air` under the predictor-corrector of `g`, whose
/// onboard models are `g.onboard` and the standard atmosphere; `kernel.g_limit` is the load
/// its limiter holds to. Returns the kernel's result and the miss against the target.
pub fn fly_guided<D: DensityModel, S: Sink<TrajectorySample>>(
    case: &EntryCase,
    kernel: &KernelSettings,
    air: &D,
    sink: &mut S,
    g: &Guided,
) -> (CaseResult, Outcome) {
    let mut law = PredictorCorrector::new(
        g.settings,
        g.target,
        g.onboard,
        Planet::earth(kernel.rotating_earth),
        standard_table(),
        g.limits,
        case.bank_rad,
    )
    .with_load_limit(kernel.g_limit);
    let r = simulate_controlled(case, kernel, air, sink, &mut law, g.limits);
    let outcome = Outcome::new(
        g.target,
        &case.entry,
        &r,
        law.bank_reversals,
        law.status,
        law.predictions,
    );
    (r, outcome)
}
