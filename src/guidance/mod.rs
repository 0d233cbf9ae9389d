//! Closed-loop entry guidance: laws that steer the bank angle to bring the capsule to a
//! splashdown target, flown by the kernel through [`crate::kernel::control::BankControl`].
//!
//! - [`predictor_corrector`]: a numerical predictor-corrector in the manner of FNPEG (Lu,
//!   "Entry Guidance: A Unified Method", JGCD 37(3), 2014): each cycle it predicts the
//!   splashdown under a bank-magnitude profile linear in energy and corrects the profile's
//!   one parameter until the prediction lands on the target's range; the bank's sign comes
//!   from a crossrange deadband (bank reversals).
//! - [`apollo`]: Apollo's entry guidance as flown, the Command Module computer's entry program
//!   (Colossus 2A / Comanche 055): initial roll and capture, constant drag, the analytic range
//!   prediction and upcontrol of a skip, the Kepler phase, and the final phase on the CM's own
//!   13-point reference table, at its 2 s cycle.
//! - [`terminal_point`]: a terminal-point controller (as MSL's entry guidance): a reference
//!   trajectory tabulated against velocity with its range sensitivities (computed by the tool,
//!   once per nominal entry and target), and a closed-form range prediction from the
//!   deviations in drag and altitude rate.
//! - [`fly_guided`]: a case flown under a law built from its settings ([`Guided`]).
//! - [`Target`] and [`Outcome`]: where a case is to land, and its miss.
//! - [`geo`]: great-circle geometry for targets and misses (the physics layer's).
//!
//! A law sees what a flight computer sees: the state, the sensed aerodynamic acceleration, and
//! the nominal vehicle and atmosphere it is built with, never a case's dispersions.

pub use crate::physics::geo;
pub mod apollo;
pub mod canopy;
mod fly;
mod lateral;
pub mod onboard;
pub mod options;
pub mod predictor_corrector;
mod target;
pub mod terminal_point;

pub use fly::{fly_guided, Guided, Law};
pub use predictor_corrector::{GuidanceSettings, GuidanceStatus, PredictorCorrector, Target};
pub use target::{GuidanceLaw, Outcome};
pub use terminal_point::{ReferenceInputs, TerminalPointReference};
