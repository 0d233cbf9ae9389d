//! What can stop a mission before its outcome: the mission layer's one error type.

use std::path::PathBuf;

use crate::exit::{FAILURE as EXIT_FAILURE, USAGE as EXIT_USAGE};
use crate::physics::ephemeris::HorizonsError;

#[derive(Debug, thiserror::Error)]
pub enum MissionError {
    /// The Horizons table the spec names cannot be read (missing, not a regular file, too
    /// large, not UTF-8).
    #[error("reading the Horizons table {path}: {why}")]
    EphemerisFile { path: PathBuf, why: String },
    /// The Horizons table is not one this reader understands.
    #[error("reading the Horizons table {path}: {source}")]
    EphemerisFormat {
        path: PathBuf,
        #[source]
        source: HorizonsError,
    },
    /// The table does not span the mission.
    #[error(
        "{path}: the table covers TDB JD {from:.4}–{to:.4}, but the mission needs \
         {need_from:.4}–{need_to:.4} (epoch + integrator.max_days)"
    )]
    EphemerisCoverage {
        path: PathBuf,
        from: f64,
        to: f64,
        need_from: f64,
        need_to: f64,
    },
    /// No correction ΔV reaches the target γ within the sweep.
    #[error(
        "no pair of neighbouring sweep cases brackets the target γ = {target_deg:.3}° (cases \
         that reach the entry interface: {reached}); widen [sweep] dv_min_m_s/dv_max_m_s or \
         change the correction direction"
    )]
    NoBracket { target_deg: f64, reached: String },
    /// The root search met a ΔV whose flight neither reached nor missed the Earth.
    #[error(
        "a correction ΔV between {a:.3} and {b:.3} m/s neither reached nor missed the Earth \
         (Moon impact or time limit): γ(ΔV) is not continuous there"
    )]
    Discontinuous { a: f64, b: f64 },
}

impl MissionError {
    /// The documented exit code: 2 for input the spec points to, 1 for a search that fails.
    pub fn exit_code(&self) -> i32 {
        match self {
            Self::EphemerisFile { .. }
            | Self::EphemerisFormat { .. }
            | Self::EphemerisCoverage { .. } => EXIT_USAGE,
            Self::NoBracket { .. } | Self::Discontinuous { .. } => EXIT_FAILURE,
        }
    }
}
