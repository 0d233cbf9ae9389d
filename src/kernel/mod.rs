//! The per-case kernel: one entry from the entry interface to splashdown.
//!
//! Flight phases are separate dynamics configurations joined by located events:
//! hypersonic entry (lift on) → drogues at Mach 1 (lift off) → mains at Mach 0.5 → splashdown
//! at h = 0 (Section V.E). Between phases the integrator is restarted from the state at the
//! event, which is how the paper's "dependent variables" (β, L/D) change (Section III.A)
//! without smearing a discontinuity over a step.
//!
//! The kernel allocates nothing per step; per case it allocates only a failure message.

mod case;
pub mod control;
pub mod descent;
mod peak;
mod result;
mod simulate;
mod trajectory;

pub use case::{Chute, Descent, EntryCase, EntryInterface, EntryVehicle, KernelSettings};
pub use result::{CaseResult, Status};
pub use simulate::{
    simulate, simulate_controlled, simulate_recorded, wrap_deg, EXTRAPOLATED_SHARE, SKIP_LOAD_G,
};
pub use trajectory::{
    check_interval, Phase, TrajectoryRecorder, TrajectorySample, MIN_INTERVAL_S, SAMPLE_BYTES,
};
