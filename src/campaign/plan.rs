//! What a spec will fly, before anything flies: the counts and ranges `reentry validate`
//! prints and Python's `validate()` returns, computed here once for both front-ends.

use std::collections::BTreeMap;

use super::expand::Expansion;
use super::spec::{CampaignSpec, Design, Dispersions, Factor, GuidanceSpec, NominalEntry};
use crate::kernel::KernelSettings;

/// A campaign's plan. Serialises as the JSON object Python's `validate()` returns.
#[derive(Debug, serde::Serialize)]
pub struct Plan<'a> {
    pub spec: String,
    pub name: &'a str,
    /// Trimmed; empty when the spec has none.
    pub description: &'a str,
    pub spec_hash: String,
    pub design: &'a Design,
    pub vehicles: Vec<String>,
    pub laws: Vec<&'static str>,
    pub cases_per_vehicle: u64,
    pub cases_per_law: u64,
    pub total_cases: u64,
    pub batch_size: u64,
    pub batches: u64,
    /// Each factor by its key: the range of its design values (a distribution's is what it
    /// can draw: mean ± Z_MAX·sd for a normal) and the factor as given.
    pub factors: BTreeMap<&'static str, FactorPlan<'a>>,
    pub dispersions: &'a Dispersions,
    pub entry: &'a NominalEntry,
    pub kernel: &'a KernelSettings,
    pub guidance: &'a GuidanceSpec,
}

/// One factor of a [`Plan`].
#[derive(Debug, serde::Serialize)]
pub struct FactorPlan<'a> {
    pub min: f64,
    pub max: f64,
    pub factor: &'a Factor,
}

impl<'a> Plan<'a> {
    pub fn of(spec: &'a CampaignSpec) -> Self {
        let exp = Expansion::new(spec);
        let factors = spec
            .factors
            .iter()
            .enumerate()
            .map(|(pos, (name, factor))| {
                let (min, max) = exp.factor_range(pos);
                (name.key(), FactorPlan { min, max, factor })
            })
            .collect();
        Plan {
            spec: spec.source_path.display().to_string(),
            name: &spec.name,
            description: spec.description.trim(),
            spec_hash: spec.spec_hash(),
            design: &spec.design,
            vehicles: exp.vehicle_names().to_vec(),
            laws: spec
                .guidance
                .law
                .as_slice()
                .iter()
                .map(|l| l.as_str())
                .collect(),
            cases_per_vehicle: exp.cases_per_vehicle(),
            cases_per_law: exp.cases_per_law(),
            total_cases: exp.total_cases(),
            batch_size: spec.output.batch_size,
            batches: exp.total_cases().div_ceil(spec.output.batch_size),
            factors,
            dispersions: &spec.dispersions,
            entry: &spec.entry,
            kernel: &spec.kernel,
            guidance: &spec.guidance,
        }
    }
}
