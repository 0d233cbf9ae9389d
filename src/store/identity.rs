//! `DIR/campaign.json`: what an output directory holds, written once by the first run and
//! checked by every later one. It carries a checksum of its own fields, so an edited or
//! damaged identity is recognised (and rewritten from the spec by `run`) instead of trusted.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::fsio;

pub const TOOL_VERSION: &str = env!("CARGO_PKG_VERSION");
/// Format of `campaign.json` and the journals; 2 added checksums and content digests.
pub const FORMAT: u32 = 2;
/// campaign.json is a few hundred bytes; anything much larger is not ours.
const MAX_IDENTITY_BYTES: u64 = 1 << 20;

/// What an output directory holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CampaignIdentity {
    pub format: u32,
    pub name: String,
    pub spec_hash: String,
    pub tool_version: String,
    pub total_cases: u64,
    pub batch_size: u64,
    pub batch_count: u64,
    pub vehicles: Vec<String>,
    /// Every k-th case keeps its time history in `trajectories/` (0: none).
    pub trajectories_every: u64,
    /// The best survivable case of each vehicle is re-flown into `trajectories/best.parquet`.
    pub trajectories_best: bool,
    /// A law is the terminal-point law: the campaign keeps its references in `guidance-reference.parquet`.
    /// Left out of the file when false, so that the identity (and its checksum) of every other
    /// campaign is what it was before the field existed.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub guidance_reference: bool,
}

/// Why `campaign.json` cannot be trusted.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum IdentityProblem {
    Missing,
    /// Written by another version of reentry (its version).
    OtherVersion(String),
    /// Unreadable, not ours, inconsistent, or edited (checksum mismatch): the reason.
    Damaged(String),
}

impl CampaignIdentity {
    pub fn new(
        name: &str,
        spec_hash: &str,
        total_cases: u64,
        batch_size: u64,
        vehicles: Vec<String>,
        trajectories_every: u64,
        trajectories_best: bool,
    ) -> Self {
        Self {
            format: FORMAT,
            name: name.to_string(),
            spec_hash: spec_hash.to_string(),
            tool_version: TOOL_VERSION.to_string(),
            total_cases,
            batch_size,
            batch_count: total_cases.div_ceil(batch_size.max(1)),
            vehicles,
            trajectories_every,
            trajectories_best,
            guidance_reference: false,
        }
    }

    /// Case ids of batch `b`; empty for a batch the campaign does not have.
    pub(crate) fn batch_range(&self, b: u64) -> std::ops::Range<u64> {
        if b >= self.batch_count {
            return 0..0;
        }
        let start = b * self.batch_size;
        start..start.saturating_add(self.batch_size).min(self.total_cases)
    }

    /// Rows batch `b` holds.
    pub(crate) fn batch_rows(&self, b: u64) -> u64 {
        let r = self.batch_range(b);
        r.end - r.start
    }

    pub fn cases_per_vehicle(&self) -> u64 {
        self.total_cases / (self.vehicles.len() as u64).max(1)
    }

    /// Whether batch `b` has a trajectories part (some case id of it is a multiple of `every`).
    pub(crate) fn batch_has_trajectories(&self, b: u64) -> bool {
        let k = self.trajectories_every;
        let r = self.batch_range(b);
        k > 0 && !r.is_empty() && r.start.div_ceil(k).saturating_mul(k) < r.end
    }

    /// The internal consistency of the counts and names (a hand edit may break it; a forged
    /// file with a valid checksum must still describe a campaign this reentry can hold).
    fn consistent(&self) -> Result<(), String> {
        use crate::campaign::spec::{check_name, MAX_BATCHES, MAX_TOTAL_CASES, MAX_VEHICLES};
        check_name("campaign", &self.name)?;
        if self.vehicles.len() > MAX_VEHICLES {
            return Err(format!(
                "{} vehicles, at most {MAX_VEHICLES}",
                self.vehicles.len()
            ));
        }
        for v in &self.vehicles {
            check_name("vehicle", v)?;
        }
        if self.total_cases > MAX_TOTAL_CASES || self.batch_count > MAX_BATCHES {
            return Err(format!(
                "{} cases in {} batches: at most {MAX_TOTAL_CASES} cases in {MAX_BATCHES} batches",
                self.total_cases, self.batch_count
            ));
        }
        if self.format != FORMAT {
            return Err(format!(
                "format {} (this reentry writes {FORMAT})",
                self.format
            ));
        }
        if self.batch_size == 0 || self.batch_count != self.total_cases.div_ceil(self.batch_size) {
            return Err(format!(
                "{} cases in batches of {} do not make {} batches",
                self.total_cases, self.batch_size, self.batch_count
            ));
        }
        if self.vehicles.is_empty() || !self.total_cases.is_multiple_of(self.vehicles.len() as u64)
        {
            return Err(format!(
                "{} cases do not divide among {} vehicles",
                self.total_cases,
                self.vehicles.len()
            ));
        }
        Ok(())
    }

    /// The file's text.
    pub fn to_json(&self) -> String {
        fsio::checksummed_json(self)
    }
}

pub(crate) fn identity_path(dir: &Path) -> PathBuf {
    dir.join("campaign.json")
}

/// Reads and checks `DIR/campaign.json`.
pub(crate) fn read_identity(
    dir: &Path,
) -> std::io::Result<Result<CampaignIdentity, IdentityProblem>> {
    let p = identity_path(dir);
    let bytes = match fsio::read_small(&p, MAX_IDENTITY_BYTES) {
        Ok(Some(b)) => b,
        Ok(None) => return Ok(Err(IdentityProblem::Missing)),
        Err(e) if e.kind() == std::io::ErrorKind::InvalidData => {
            return Ok(Err(IdentityProblem::Damaged(e.to_string())))
        }
        Err(e) => return Err(e),
    };
    // Another version's identity is named as such before its fields are judged.
    if let Ok(v) = serde_json::from_slice::<serde_json::Value>(&bytes) {
        if let Some(found) = v.get("tool_version").and_then(|t| t.as_str()) {
            if found != TOOL_VERSION {
                return Ok(Err(IdentityProblem::OtherVersion(found.to_string())));
            }
        }
    }
    let id: CampaignIdentity = match fsio::from_checksummed_json(&bytes) {
        Ok(id) => id,
        Err(why) => {
            return Ok(Err(IdentityProblem::Damaged(format!(
                "not a valid campaign identity: {why}"
            ))))
        }
    };
    if let Err(why) = id.consistent() {
        return Ok(Err(IdentityProblem::Damaged(why)));
    }
    Ok(Ok(id))
}

pub(crate) fn write_identity(dir: &Path, id: &CampaignIdentity) -> super::error::Result<()> {
    fsio::write_file_atomically(&identity_path(dir), id.to_json().as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn id() -> CampaignIdentity {
        CampaignIdentity::new("t", "abc", 1000, 300, vec!["a".into(), "b".into()], 7, true)
    }

    #[test]
    fn batches() {
        let id = id();
        assert_eq!(id.batch_count, 4);
        assert_eq!(id.batch_range(3), 900..1000);
        assert_eq!(id.batch_range(4), 0..0);
        assert_eq!(id.batch_range(u64::MAX), 0..0);
        assert_eq!(id.cases_per_vehicle(), 500);
    }

    #[test]
    fn trajectory_batches() {
        let mut id = id();
        id.trajectories_every = 1000;
        assert!(id.batch_has_trajectories(0));
        assert!(!id.batch_has_trajectories(1));
        id.trajectories_every = 301;
        // 301 in batch 1 (300..600), 602 in batch 2, 903 in batch 3.
        assert!(id.batch_has_trajectories(1) && id.batch_has_trajectories(3));
        id.trajectories_every = 0;
        assert!(!id.batch_has_trajectories(0));
    }

    #[test]
    fn an_edit_breaks_the_checksum() {
        let text = id().to_json();
        let back: CampaignIdentity = fsio::from_checksummed_json(text.as_bytes()).unwrap();
        assert_eq!(back, id());
        let edited = text.replace("\"batch_count\": 4", "\"batch_count\": 5");
        assert_ne!(edited, text);
        let err = fsio::from_checksummed_json::<CampaignIdentity>(edited.as_bytes());
        assert!(err.unwrap_err().contains("checksum"));
        // Layout does not matter, content does.
        let compact = text.replace("\n  ", "");
        assert!(fsio::from_checksummed_json::<CampaignIdentity>(compact.as_bytes()).is_ok());
    }
}
