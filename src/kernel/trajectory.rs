//! Time histories, on request. The kernel offers a sample at every accepted step end and at
//! every event; a sink decides what to keep. The unit sink `()` keeps nothing and costs nothing.

use serde::Serialize;

use crate::integrate::driver::Sink;

named_enum! {
    /// Flight phase of the entry kernel.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum Phase {
        Entry = "entry",
        Drogue = "drogue",
        Main = "main",
    }
}

/// One point of a time history (edge units, like the result columns).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TrajectorySample {
    pub time_s: f64,
    pub phase: Phase,
    pub altitude_m: f64,
    pub velocity_m_s: f64,
    pub gamma_deg: f64,
    pub heading_deg: f64,
    pub latitude_deg: f64,
    pub longitude_deg: f64,
    pub mach: f64,
    pub load_factor_g: f64,
    pub heat_rate_w_cm2: f64,
    pub heat_load_j_cm2: f64,
    /// The bank flown and the one commanded (equal without guidance, or when settled).
    pub bank_deg: f64,
    pub bank_command_deg: f64,
}

/// Keeps every sample offered, thinned to at most one per `min_interval_s` (events always kept).
#[derive(Clone, Debug, Default)]
pub struct TrajectoryRecorder {
    pub min_interval_s: f64,
    pub samples: Vec<TrajectorySample>,
}

impl TrajectoryRecorder {
    pub fn new(min_interval_s: f64) -> Self {
        Self {
            min_interval_s,
            samples: Vec::new(),
        }
    }
}

impl Sink<TrajectorySample> for TrajectoryRecorder {
    type Error = std::convert::Infallible;

    fn record(&mut self, sample: TrajectorySample) -> Result<bool, Self::Error> {
        if let Some(last) = self.samples.last() {
            let phase_change = last.phase != sample.phase;
            if !phase_change && sample.time_s - last.time_s < self.min_interval_s {
                return Ok(true);
            }
        }
        self.samples.push(sample);
        Ok(true)
    }
}
