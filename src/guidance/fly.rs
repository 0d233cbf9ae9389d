//! Flying a case under guidance: the one place where a law is built from its settings and
//! flown by the kernel (campaigns, `reentry case` and the mission's entry all come here).

use crate::dynamics::entry::Planet;
use crate::integrate::driver::Sink;
use crate::kernel::control::ActuatorLimits;
use crate::kernel::TrajectorySample;
use crate::kernel::{simulate_controlled, CaseResult, EntryCase, EntryVehicle, KernelSettings};
use crate::physics::atmosphere::standard_table;
use crate::physics::density::DensityModel;

use super::apollo::Apollo;
use super::predictor_corrector::{GuidanceSettings, GuidanceStatus, PredictorCorrector, Target};
use super::target::{GuidanceLaw, Outcome};
use super::terminal_point::{ReferenceError, TerminalPoint, TerminalPointReference};

/// The law a guided case flies.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Law<'r> {
    PredictorCorrector,
    /// Apollo's as flown (its reference is the Command Module's own table).
    Apollo,
    /// The terminal-point controller, on its reference (None: no reference could be computed
    /// for this case's nominal entry and target; the case then holds its initial bank and
    /// says so).
    TerminalPoint(Option<&'r TerminalPointReference>),
}

impl<'r> Law<'r> {
    /// The guiding `law`, with the terminal-point `reference` (computed, or failed) when it is
    /// that law.
    pub fn of(
        law: GuidanceLaw,
        reference: Option<&'r Result<TerminalPointReference, ReferenceError>>,
    ) -> Self {
        match law {
            GuidanceLaw::Apollo => Law::Apollo,
            GuidanceLaw::TerminalPoint => {
                Law::TerminalPoint(reference.and_then(|r| r.as_ref().ok()))
            }
            _ => Law::PredictorCorrector,
        }
    }
}

/// What a guided flight needs beyond its case: the law and its settings, the truth model's
/// bank actuator, the target, and the flight computer's vehicle model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Guided<'r> {
    pub law: Law<'r>,
    pub settings: GuidanceSettings,
    pub limits: ActuatorLimits,
    pub target: Target,
    /// The nominal vehicle the flight computer is loaded with (never the dispersed one).
    pub onboard: EntryVehicle,
}

/// Flies `case` in the (truth) atmosphere `air` under the law of `g`, whose onboard models
/// are `g.onboard` and the standard atmosphere; `kernel.g_limit` is the load its limiter
/// holds to. Returns the kernel's result and the miss against the target.
pub fn fly_guided<D: DensityModel, S: Sink<TrajectorySample>>(
    case: &EntryCase,
    kernel: &KernelSettings,
    air: &D,
    sink: &mut S,
    g: &Guided<'_>,
) -> (CaseResult, Outcome) {
    let planet = Planet::earth(kernel.rotating_earth);
    let outcome = |r: &CaseResult, reversals, status, predictions| {
        Outcome::new(g.target, &case.entry, r, reversals, status, predictions)
    };
    match g.law {
        Law::PredictorCorrector => {
            let mut law = PredictorCorrector::new(
                g.settings,
                g.target,
                g.onboard,
                planet,
                standard_table(),
                g.limits,
                case.bank_rad,
            )
            .with_load_limit(kernel.g_limit);
            let r = simulate_controlled(case, kernel, air, sink, &mut law, g.limits);
            let mut o = outcome(&r, law.bank_reversals(), law.status(), law.predictions);
            [
                o.limited_load_s,
                o.limited_heat_rate_s,
                o.limited_dynamic_pressure_s,
            ] = law.limited_s;
            (r, o)
        }
        Law::Apollo => {
            let mut law = Apollo::new(g.target, g.onboard, planet, standard_table(), case.bank_rad)
                .with_load_limit(&g.settings, kernel.g_limit);
            let r = simulate_controlled(case, kernel, air, sink, &mut law, g.limits);
            let o = outcome(&r, law.bank_reversals(), law.status(), 0);
            (r, o)
        }
        Law::TerminalPoint(Some(reference)) => {
            let mut law = TerminalPoint::new(
                g.settings,
                g.target,
                reference,
                g.onboard,
                planet,
                standard_table(),
                case.bank_rad,
            )
            .with_load_limit(kernel.g_limit);
            let r = simulate_controlled(case, kernel, air, sink, &mut law, g.limits);
            let o = outcome(&r, law.bank_reversals(), law.status(), 0);
            (r, o)
        }
        Law::TerminalPoint(None) => {
            let no = crate::kernel::control::NoControl;
            let r = simulate_controlled(case, kernel, air, sink, no, g.limits);
            let o = outcome(&r, 0, GuidanceStatus::NoSolution, 0);
            (r, o)
        }
    }
}
