//! The on-disk store: the one module every command goes through to write or read an output
//! directory (the runner and its resume, `status`, `report`, `plot`, the mission's outputs).
//!
//! ```text
//! DIR/campaign.json                      identity: spec hash, tool version, counts; checksummed
//! DIR/cases/batch-00000042.parquet       one finished batch of rows
//! DIR/trajectories/batch-00000042.parquet  time histories of the batch's kept cases
//! DIR/trajectories/best.parquet          the best survivable case of each vehicle, re-flown
//! DIR/manifests/shard-0000-of-0004.jsonl journal of one shard: the digest of every file it wrote
//! DIR/manifests/best-trajectories.json   what best.parquet holds, and its digest
//! DIR/guidance-reference.parquet         the references, when a law is `terminal-point` (a pure
//!                                        function of the spec), recorded, verified and reused
//! DIR/manifests/guidance-reference.json  what guidance-reference.parquet holds, and its digest
//! DIR/locks/                             advisory locks (flock), released on any exit
//! DIR/quarantine/                        files moved out of the tables: damaged, foreign, stray
//! ```
//!
//! - [`fsio`]: atomic, digesting writes; regular-file opens (no symlink followed, no FIFO
//!   blocking); quarantine.
//! - [`identity`], [`journal`], [`lock`]: `campaign.json`, the journals, the locks.
//! - [`parquet`], [`schema`]: the tables' encodings; [`columns`]: the one typed column
//!   reader, used by [`cases`] (the campaign table) and by the mission figures.
//! - [`refly`]: one case of a campaign flown again as the campaign flew it, with its history.
//! - [`references`]: the terminal-point references of a campaign, written once, verified and read back.
//! - [`verify`]: what makes a batch done, the same for every command; [`status`]: a whole
//!   directory against it; [`run`]: a campaign run or resumed on it.
//! - [`mission`]: the outputs of `reentry mission`, with the same identity and verification.
//!
//! Nothing damaged, foreign or out of place is ever read as part of a campaign: it is named
//! by `status`, refused by `report`/`plot`, moved to `quarantine/` and redone by `run`.

pub mod cases;
pub mod columns;
pub mod error;
pub mod fsio;
pub mod identity;
pub mod journal;
pub mod lock;
pub mod mission;
pub mod parquet;
pub mod references;
pub mod refly;
pub mod run;
pub mod schema;
pub mod status;
pub mod verify;

pub use error::StoreError;
pub use identity::{CampaignIdentity, TOOL_VERSION};

use crate::campaign::expand::Expansion;
use crate::campaign::row::{DENSITY_PROFILE_NODES, DENSITY_PROFILE_STEP_KM};
use crate::campaign::spec::CampaignSpec;

/// The identity a spec gives its output directory.
pub(crate) fn identity_for(spec: &CampaignSpec) -> CampaignIdentity {
    let exp = Expansion::new(spec);
    let t = spec.output.trajectories.as_ref();
    let mut id = CampaignIdentity::new(
        &spec.name,
        &spec.spec_hash(),
        exp.total_cases(),
        spec.output.batch_size,
        exp.vehicle_names().to_vec(),
        t.map_or(0, |t| t.every),
        t.is_some_and(|t| t.best),
    );
    id.guidance_reference = spec
        .guidance
        .law
        .as_slice()
        .contains(&crate::guidance::GuidanceLaw::TerminalPoint);
    id
}

/// Key-value metadata of every part file: enough to know what produced it.
pub fn part_metadata(spec: &CampaignSpec, hash: &str) -> Vec<(String, String)> {
    vec![
        (cases::CAMPAIGN_KEY.into(), spec.name.clone()),
        (cases::SPEC_HASH_KEY.into(), hash.to_string()),
        ("reentry.tool_version".into(), TOOL_VERSION.to_string()),
        (
            cases::SPEC_PATH_KEY.into(),
            spec.source_path.display().to_string(),
        ),
        (cases::SPEC_KEY.into(), spec.source_text.clone()),
        (
            "reentry.density_perturbation_grid_km".into(),
            format!(
                "0:{DENSITY_PROFILE_STEP_KM}:{}",
                DENSITY_PROFILE_STEP_KM * (DENSITY_PROFILE_NODES - 1) as f64
            ),
        ),
    ]
}
