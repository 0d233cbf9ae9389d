//! One row of the `cases` table: a case's inputs (as flown, with every drawn dispersion) and
//! the kernel's results. Plain numbers only, so that filling a batch allocates nothing per
//! case; the vehicle is an index into the campaign's vehicle list.

use crate::guidance::{GuidanceLaw, Outcome};
use crate::kernel::CaseResult;

/// Grid of the density perturbation profile: nodes every `DENSITY_PROFILE_STEP_KM` from 0 km.
pub const DENSITY_PROFILE_NODES: usize = 76;
pub(crate) const DENSITY_PROFILE_STEP_KM: f64 = 2.0;

/// A case's inputs, edge units as in the column names.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CaseInputs {
    pub case_id: u64,
    pub vehicle_index: u16,
    /// Index of the design point within its vehicle (shared by all vehicles).
    pub design_index: u64,
    /// Design values of the factors.
    pub alpha_deg: f64,
    pub gamma_deg: f64,
    pub bank_deg: f64,
    /// The entry interface as flown (design value plus dispersion).
    pub entry_altitude_m: f64,
    pub entry_velocity_m_s: f64,
    pub entry_gamma_deg: f64,
    pub entry_heading_deg: f64,
    pub entry_latitude_deg: f64,
    pub entry_longitude_deg: f64,
    /// The vehicle as flown.
    pub mass_kg: f64,
    pub c_d: f64,
    pub c_l: f64,
    pub ballistic_coefficient_kg_m2: f64,
    /// The drawn scalar dispersions, in the order (and as the columns) of
    /// [`DISPERSIONS`](super::dispersion::DISPERSIONS); not dispersed: 0, or 1 for a factor.
    pub dispersions: [f64; super::dispersion::COUNT],
    /// ln-density perturbation at the profile nodes (all 0 when the profile is off).
    pub density_perturbation: [f32; DENSITY_PROFILE_NODES],
    /// The guidance flown, and the design values of an along-track target (None for a point
    /// target and unguided cases).
    pub guidance_law: GuidanceLaw,
    pub target_downrange_km: Option<f64>,
    pub target_crossrange_km: Option<f64>,
}

impl CaseInputs {
    /// The drawn value of the dispersion with `key` (its `[dispersions]` key or its column).
    pub fn dispersion(&self, key: &str) -> Option<f64> {
        super::dispersion::position(key).map(|i| self.dispersions[i])
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct CaseRow {
    pub input: CaseInputs,
    pub result: CaseResult,
    /// How a guided case met its target (None when unguided).
    pub guidance: Option<Outcome>,
}
