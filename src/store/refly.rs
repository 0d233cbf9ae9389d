//! One case of a campaign flown again exactly as the campaign flew it: the spec stored in its
//! parts, the same expansion (design point and dispersion draws of its case id), the terminal-point
//! reference as the campaign had it (read back when the stored file verifies, else computed
//! for this case's design point alone), this time with its time history. How an analyst
//! looks into an outlier: `reentry case --from DIR --case-id N`.

use std::path::Path;

use super::cases::{scan_part, CaseRecord, CasesTable};
use super::error::{Result, StoreError};
use super::journal::{batch_file_name, cases_dir};
use crate::campaign::expand::Expansion;
use crate::campaign::references::reference_of_case;
use crate::campaign::row::CaseRow;
use crate::campaign::runner::fly_expanded;
use crate::campaign::spec::CampaignSpec;
use crate::guidance::{GuidanceLaw, Law};
use crate::kernel::{TrajectoryRecorder, TrajectorySample};

/// A case flown again, and what the campaign stored for it.
pub struct Reflown {
    pub spec: CampaignSpec,
    pub row: CaseRow,
    pub vehicle: String,
    pub samples: Vec<TrajectorySample>,
    /// The campaign's row of the case, when its batch is on disk and verified.
    pub stored: Option<CaseRecord>,
}

impl Reflown {
    /// Whether the flight gave the row the campaign stored (None: no verified row to compare).
    pub fn matches_stored(&self) -> Option<bool> {
        self.stored.map(|s| s == CaseRecord::from(&self.row))
    }
}

/// Flies case `case_id` of the campaign in `dir` again, keeping its time history every
/// `interval_s`.
pub fn refly(dir: &Path, case_id: u64, interval_s: f64) -> Result<Reflown> {
    let table = CasesTable::open(dir, true)?;
    let Some(spec) = table.spec.clone() else {
        return Err(StoreError::Damaged {
            dir: dir.to_path_buf(),
            what: table
                .spec_problem
                .clone()
                .unwrap_or_else(|| "no spec in its parts".into()),
        });
    };
    let id = &table.identity;
    if case_id >= id.total_cases {
        return Err(StoreError::BadRequest(format!(
            "case id {case_id}: the campaign {} has case ids 0 to {}",
            id.name,
            id.total_cases.saturating_sub(1)
        )));
    }
    let exp = Expansion::new(&spec);
    let x = exp.case(case_id);
    let law_name = x.inputs.guidance_law;
    let own;
    let law = if law_name == GuidanceLaw::TerminalPoint && x.target.is_some() {
        if super::references::load(dir, &spec, id, &exp) {
            Law::TerminalPoint(exp.references().of(&x))
        } else {
            own = reference_of_case(&spec, &x);
            Law::TerminalPoint(own.as_ref().ok())
        }
    } else {
        Law::of(law_name, None)
    };
    let vehicle = id.vehicles[usize::from(x.inputs.vehicle_index)].clone();
    let mut rec = TrajectoryRecorder::new(interval_s);
    let row = fly_expanded(
        x,
        &spec.kernel,
        &spec.guidance.settings,
        &spec.guidance.limits,
        law,
        Some(&mut rec),
    );
    let b = case_id / id.batch_size;
    let part = cases_dir(dir).join(batch_file_name(b));
    let mut stored = None;
    if table.parts.contains(&part) {
        scan_part(&part, &table.vehicles, true, |rows| {
            if let Some(r) = rows.iter().find(|r| r.case_id == case_id) {
                stored = Some(*r);
            }
            Ok(())
        })?;
    }
    Ok(Reflown {
        spec,
        row,
        vehicle,
        samples: rec.into_samples(),
        stored,
    })
}
