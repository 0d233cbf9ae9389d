//! Time histories, on request. The kernel offers a sample at every accepted step end and at
//! every event, and at the times a sink asks for in between (from the steps' dense output); a
//! sink decides what to keep. The unit sink `()` keeps nothing and costs nothing.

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
    /// Dynamic pressure ½ρV², Pa (Earth-relative speed).
    pub dynamic_pressure_pa: f64,
}

/// The finest sample spacing a user may ask for, s: 100 Hz resolves the fastest thing a
/// history shows (the 1–2 s bank reversals, the canopy snatch), and one 7,200 s flight at it
/// is 720,000 samples (≈ 90 MB), a bound a typo like `1e-9` cannot blow through.
pub const MIN_INTERVAL_S: f64 = 0.01;

/// The bytes one kept sample costs in memory (its struct, and a vector's growth slack).
pub const SAMPLE_BYTES: u64 = 2 * std::mem::size_of::<TrajectorySample>() as u64;

/// Checks a requested sample spacing: finite, at least [`MIN_INTERVAL_S`], at most 10⁶ s.
pub fn check_interval(interval_s: f64) -> Result<f64, String> {
    if interval_s.is_finite() && (MIN_INTERVAL_S..=1e6).contains(&interval_s) {
        Ok(interval_s)
    } else {
        Err(format!(
            "must be in [{MIN_INTERVAL_S}, 1e6] s (100 Hz is the finest a history is kept at), \
             got {interval_s}"
        ))
    }
}

/// A time history sampled every `interval_s` of flight time (0, Δ, 2Δ, …, taken from the
/// integrator's dense output, whatever its steps), plus the first sample of each phase (the
/// canopy deploys, at their event times) and the last one (splashdown, or where the flight
/// ended). An infinite interval keeps those alone; 0 keeps every sample the kernel offers.
#[derive(Clone, Debug, Default)]
pub struct TrajectoryRecorder {
    interval_s: f64,
    next_s: f64,
    samples: Vec<TrajectorySample>,
    /// The latest sample offered and not kept: the flight's last one when it ends.
    pending: Option<TrajectorySample>,
}

impl TrajectoryRecorder {
    pub fn new(interval_s: f64) -> Self {
        Self {
            interval_s,
            next_s: 0.0,
            samples: Vec::new(),
            pending: None,
        }
    }

    /// The samples kept so far, and the flight's last one.
    pub fn into_samples(mut self) -> Vec<TrajectorySample> {
        if let Some(p) = self.pending.take() {
            if self.samples.last().is_none_or(|l| p.time_s > l.time_s) {
                self.samples.push(p);
            }
        }
        self.samples
    }

    /// The first grid time after `t`.
    fn grid_after(&self, t: f64) -> f64 {
        let k = (t / self.interval_s + 1e-9).floor() + 1.0;
        k * self.interval_s
    }
}

impl Sink<TrajectorySample> for TrajectoryRecorder {
    type Error = std::convert::Infallible;

    fn record(&mut self, sample: TrajectorySample) -> Result<bool, Self::Error> {
        let keep = match self.samples.last() {
            None => true,
            Some(last) if last.phase != sample.phase => true,
            Some(last) if sample.time_s <= last.time_s => false,
            Some(_) => {
                self.interval_s <= 0.0
                    || sample.time_s >= self.next_s - 1e-9 * self.next_s.abs().max(1.0)
            }
        };
        if keep {
            if self.interval_s > 0.0 && self.interval_s.is_finite() {
                self.next_s = self.next_s.max(self.grid_after(sample.time_s));
            } else if self.interval_s.is_infinite() {
                self.next_s = f64::INFINITY;
            }
            self.samples.push(sample);
            self.pending = None;
        } else {
            self.pending = Some(sample);
        }
        Ok(true)
    }

    fn next_time(&self) -> f64 {
        if self.interval_s > 0.0 && !self.samples.is_empty() {
            self.next_s
        } else {
            f64::INFINITY
        }
    }
}
