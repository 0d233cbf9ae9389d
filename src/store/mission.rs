//! Parquet tables of a mission run:
//!
//! ```text
//! DIR/mission/summary.parquet      one row: the mission's numbers (columns in SUMMARY_COLUMNS)
//! DIR/mission/cislunar.parquet     time history from the lunar orbit to the entry interface
//! DIR/trajectories/entry.parquet   the entry kernel's samples (the campaign trajectories schema)
//! DIR/sweep/cases.parquet          the correction-burn sweep (Fig. 7), one row per ΔV
//! DIR/mission/escape_scan.parquet  the escape-phase search: vacuum perigee per phase
//! ```
//!
//! Each file is written whole to a hidden temporary name, fsynced and renamed (as the campaign
//! parts are, [`super::fsio`]); zstd, page statistics; the spec text and tool version in the
//! key-value metadata. The entry samples go through [`write_trajectories_part`], so they read
//! like a campaign's `trajectories` table.
//!
//! `DIR/mission.json` is the directory's identity, as `campaign.json` is a campaign's: the
//! mission spec's hash, the tool version and the digest of every file written, under a
//! checksum. A rerun with a changed spec is refused (exit 2) unless `--fresh`; `reentry plot`
//! draws only from files that verify.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::error::{Context, Result, StoreError};
use arrow_array::builder::{Float64Builder, StringBuilder, UInt64Builder};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use serde::{Deserialize, Serialize};

use super::fsio::{self, hash_bytes, Digest, Kind};
use super::identity::TOOL_VERSION;
use super::parquet::{table_metadata, write_parquet, write_trajectories_part};
use crate::dynamics::cislunar::{position, velocity, MASS};
use crate::mission::flight::{BurnKind, CisSample};
use crate::mission::spec::MissionSpec;
use crate::mission::MissionOutcome;
use crate::physics::constants::EARTH_RADIUS_M;
use crate::physics::gravity::MOON_RADIUS_M;

/// A column under construction.
pub enum Column {
    F64(&'static str, Vec<Option<f64>>),
    Str(&'static str, Vec<Option<String>>),
    U64(&'static str, Vec<Option<u64>>),
}

impl Column {
    fn name(&self) -> &'static str {
        match self {
            Column::F64(n, _) | Column::Str(n, _) | Column::U64(n, _) => n,
        }
    }

    fn field_and_array(&self) -> (Field, ArrayRef) {
        match self {
            Column::F64(n, v) => {
                let mut b = Float64Builder::with_capacity(v.len());
                for x in v {
                    b.append_option(x.filter(|x| x.is_finite()));
                }
                let nullable = v.iter().any(|x| x.is_none_or(|x| !x.is_finite()));
                (
                    Field::new(*n, DataType::Float64, nullable),
                    Arc::new(b.finish()),
                )
            }
            Column::Str(n, v) => {
                let mut b = StringBuilder::new();
                for x in v {
                    b.append_option(x.as_deref());
                }
                let nullable = v.iter().any(Option::is_none);
                (
                    Field::new(*n, DataType::Utf8, nullable),
                    Arc::new(b.finish()),
                )
            }
            Column::U64(n, v) => {
                let mut b = UInt64Builder::with_capacity(v.len());
                for x in v {
                    b.append_option(*x);
                }
                let nullable = v.iter().any(Option::is_none);
                (
                    Field::new(*n, DataType::UInt64, nullable),
                    Arc::new(b.finish()),
                )
            }
        }
    }
}

/// Writes `columns` as one Parquet file `dir/file_name`, atomically.
pub fn write_table(
    dir: &Path,
    file_name: &str,
    table: &str,
    columns: &[Column],
    metadata: &[(String, String)],
) -> Result<(PathBuf, Digest)> {
    let meta = table_metadata(table, metadata)?;
    let (fields, arrays): (Vec<Field>, Vec<ArrayRef>) =
        columns.iter().map(Column::field_and_array).unzip();
    let schema = Arc::new(Schema::new(fields).with_metadata(meta));
    let batch = RecordBatch::try_new(schema.clone(), arrays)
        .with_context(|| format!("building {table}"))?;
    let rows = batch.num_rows();
    write_parquet(dir, file_name, &schema, [Ok(batch)], rows)
        .with_context(|| format!("writing {table}"))
}

/// Columns of the one-row summary, in order (see `docs/lunar-return.md` for units).
pub(crate) const SUMMARY_COLUMNS: &[&str] = &[
    "name",
    "status",
    "message",
    "epoch_utc",
    "ephemeris",
    "third_body",
    "patched_conic_dv_m_s",
    "patched_conic_dv_epoch_distance_m_s",
    "eq3_burn_time_s",
    "escape_dv_m_s",
    "escape_phase_deg",
    "escape_burn_s",
    "escape_perigee_altitude_km",
    "correction_dv_m_s",
    "correction_start_time_s",
    "correction_burn_s",
    "propellant_kg",
    "fig6_time_s",
    "entry_time_s",
    "entry_utc",
    "entry_velocity_m_s",
    "entry_inertial_velocity_m_s",
    "entry_gamma_deg",
    "entry_heading_deg",
    "entry_latitude_deg",
    "entry_longitude_deg",
    "entry_mass_kg",
    "g_max_entry",
    "peak_heat_rate_w_cm2",
    "heat_load_j_cm2",
    "tps_fraction_pct",
    "splash_time_s",
    "splash_latitude_deg",
    "splash_longitude_deg",
    "downrange_km",
    "skip_apogee_km",
    "guidance_law",
    "target_latitude_deg",
    "target_longitude_deg",
    "miss_km",
    "miss_downrange_km",
    "miss_crossrange_km",
    "bank_reversals",
    "guidance_status",
    "wall_s",
];

fn metadata(spec: &MissionSpec, outcome: &MissionOutcome) -> Vec<(String, String)> {
    vec![
        ("reentry.mission_spec".into(), spec.text.clone()),
        ("reentry.mission_name".into(), spec.name.clone()),
        ("reentry.ephemeris".into(), outcome.moon_source.clone()),
        ("reentry.tool_version".into(), TOOL_VERSION.into()),
    ]
}

/// The summary row's columns.
pub(crate) fn summary_columns(spec: &MissionSpec, o: &MissionOutcome) -> Vec<Column> {
    let burn = |k: BurnKind| o.flight.burns.iter().find(|b| b.kind == k);
    let esc = burn(BurnKind::Escape);
    let cor = burn(BurnKind::Correction);
    let propellant: f64 = o.flight.burns.iter().map(|b| b.propellant_kg).sum();
    let r = o.entry_result.as_ref();
    let g = o.entry_guidance.as_ref();
    let e = o.entry.as_ref();
    let f = |n: &'static str, v: Option<f64>| Column::F64(n, vec![v]);
    let s = |n: &'static str, v: Option<String>| Column::Str(n, vec![v]);
    let cols = vec![
        s("name", Some(spec.name.clone())),
        s("status", Some(o.status.clone())),
        s("message", o.message.clone()),
        s("epoch_utc", Some(spec.epoch.to_calendar_string())),
        s("ephemeris", Some(o.moon_source.clone())),
        s("third_body", Some(spec.third_body.as_str().into())),
        f("patched_conic_dv_m_s", Some(o.conic.dv_m_s)),
        f(
            "patched_conic_dv_epoch_distance_m_s",
            Some(o.conic_at_epoch.dv_m_s),
        ),
        f("eq3_burn_time_s", Some(o.eq3_burn_time_s)),
        f("escape_dv_m_s", Some(o.escape_dv_m_s)),
        f("escape_phase_deg", Some(o.escape_phase_rad.to_degrees())),
        f("escape_burn_s", esc.map(|b| b.t_end - b.t_start)),
        f(
            "escape_perigee_altitude_km",
            o.escape_perigee_altitude_m.map(|h| h / 1e3),
        ),
        f("correction_dv_m_s", o.correction_dv_m_s),
        f(
            "correction_start_time_s",
            o.correction_ignition.map(|(t, _)| t),
        ),
        f("correction_burn_s", cor.map(|b| b.t_end - b.t_start)),
        f("propellant_kg", Some(propellant)),
        f("fig6_time_s", o.flight.fig6_mark.map(|(t, _)| t)),
        f("entry_time_s", e.map(|_| o.flight.t)),
        s("entry_utc", o.entry_epoch.map(|x| x.to_calendar_string())),
        f("entry_velocity_m_s", e.map(|e| e.velocity_m_s)),
        f("entry_inertial_velocity_m_s", o.entry_inertial_speed_m_s),
        f("entry_gamma_deg", e.map(|e| e.gamma_rad.to_degrees())),
        f("entry_heading_deg", e.map(|e| e.heading_rad.to_degrees())),
        f("entry_latitude_deg", e.map(|e| e.latitude_rad.to_degrees())),
        f(
            "entry_longitude_deg",
            e.map(|e| e.longitude_rad.to_degrees()),
        ),
        f("entry_mass_kg", e.map(|_| spec.entry_mass_kg)),
        f("g_max_entry", r.map(|r| r.g_max_entry)),
        f("peak_heat_rate_w_cm2", r.map(|r| r.peak_heat_rate_w_cm2)),
        f("heat_load_j_cm2", r.map(|r| r.heat_load_j_cm2)),
        f("tps_fraction_pct", r.map(|r| r.tps_fraction_pct)),
        f("splash_time_s", r.and_then(|r| r.splash_time_s)),
        f("splash_latitude_deg", r.and_then(|r| r.splash_latitude_deg)),
        f(
            "splash_longitude_deg",
            r.and_then(|r| r.splash_longitude_deg),
        ),
        f("downrange_km", r.and_then(|r| r.downrange_km)),
        f("skip_apogee_km", r.and_then(|r| r.skip_apogee_km)),
        s(
            "guidance_law",
            r.map(|_| spec.guidance.law.first().as_str().to_string()),
        ),
        f("target_latitude_deg", g.map(|g| g.target_latitude_deg)),
        f("target_longitude_deg", g.map(|g| g.target_longitude_deg)),
        f("miss_km", g.and_then(|g| g.miss_km)),
        f("miss_downrange_km", g.and_then(|g| g.miss_downrange_km)),
        f("miss_crossrange_km", g.and_then(|g| g.miss_crossrange_km)),
        Column::U64(
            "bank_reversals",
            vec![g.map(|g| u64::from(g.bank_reversals))],
        ),
        s(
            "guidance_status",
            g.map(|g| g.guidance_status.as_str().to_string()),
        ),
        f("wall_s", Some(o.wall_s)),
    ];
    debug_assert!(cols
        .iter()
        .map(Column::name)
        .eq(SUMMARY_COLUMNS.iter().copied()));
    cols
}

/// The cislunar time history's columns.
pub(crate) fn cislunar_columns(samples: &[CisSample]) -> Vec<Column> {
    let f = |n: &'static str, g: &dyn Fn(&CisSample) -> f64| {
        Column::F64(n, samples.iter().map(|s| Some(g(s))).collect())
    };
    vec![
        f("t_s", &|s| s.t),
        Column::Str(
            "phase",
            samples
                .iter()
                .map(|s| Some(s.phase.as_str().to_string()))
                .collect(),
        ),
        f("x_m", &|s| s.y[0]),
        f("y_m", &|s| s.y[1]),
        f("z_m", &|s| s.y[2]),
        f("vx_m_s", &|s| s.y[3]),
        f("vy_m_s", &|s| s.y[4]),
        f("vz_m_s", &|s| s.y[5]),
        f("mass_kg", &|s| s.y[MASS]),
        f("earth_distance_m", &|s| position(&s.y).norm()),
        f("earth_altitude_m", &|s| {
            position(&s.y).norm() - EARTH_RADIUS_M
        }),
        f("moon_distance_m", &|s| (position(&s.y) - s.moon).norm()),
        f("moon_altitude_m", &|s| {
            (position(&s.y) - s.moon).norm() - MOON_RADIUS_M
        }),
        f("speed_m_s", &|s| velocity(&s.y).norm()),
        f("moon_x_m", &|s| s.moon.x),
        f("moon_y_m", &|s| s.moon.y),
        f("moon_z_m", &|s| s.moon.z),
    ]
}

/// The sweep table's columns.
pub(crate) fn sweep_columns(spec: &MissionSpec, o: &MissionOutcome) -> Vec<Column> {
    let cases = o.sweep.as_ref().map_or(&[][..], |s| &s.cases[..]);
    let f = |n: &'static str, g: &dyn Fn(&crate::mission::sweep::SweepCase) -> Option<f64>| {
        Column::F64(n, cases.iter().map(g).collect())
    };
    vec![
        Column::U64("case_id", (0..cases.len() as u64).map(Some).collect()),
        f("correction_dv_m_s", &|c| Some(c.dv_m_s)),
        Column::Str(
            "status",
            cases
                .iter()
                .map(|c| {
                    Some(match &c.result {
                        Some(r) => r.status.as_str().to_string(),
                        None => c.status.as_str().to_string(),
                    })
                })
                .collect(),
        ),
        f("entry_time_s", &|c| c.entry_time_s),
        f("entry_velocity_m_s", &|c| c.entry.map(|e| e.velocity_m_s)),
        f("entry_gamma_deg", &|c| {
            c.entry.map(|e| e.gamma_rad.to_degrees())
        }),
        f("entry_heading_deg", &|c| {
            c.entry.map(|e| e.heading_rad.to_degrees())
        }),
        f("entry_latitude_deg", &|c| {
            c.entry.map(|e| e.latitude_rad.to_degrees())
        }),
        f("entry_longitude_deg", &|c| {
            c.entry.map(|e| e.longitude_rad.to_degrees())
        }),
        f("miss_perigee_altitude_km", &|c| {
            c.miss_perigee_altitude_m.map(|h| h / 1e3)
        }),
        f("g_max_entry", &|c| c.result.as_ref().map(|r| r.g_max_entry)),
        f("heat_load_j_cm2", &|c| {
            c.result.as_ref().map(|r| r.heat_load_j_cm2)
        }),
        f("tps_fraction_pct", &|c| {
            c.result.as_ref().map(|r| r.tps_fraction_pct)
        }),
        f("splash_latitude_deg", &|c| {
            c.result.as_ref().and_then(|r| r.splash_latitude_deg)
        }),
        f("splash_longitude_deg", &|c| {
            c.result.as_ref().and_then(|r| r.splash_longitude_deg)
        }),
        f("target_gamma_deg", &|_| {
            Some(spec.target_gamma_rad.to_degrees())
        }),
        f("target_dv_m_s", &|_| {
            o.sweep.as_ref().and_then(|s| s.target).map(|t| t.dv_m_s)
        }),
    ]
}

/// Writes every table of a mission run under `dir`, then `mission.json` naming them; returns
/// the files written. Call [`prepare`] first.
pub fn write_mission(dir: &Path, spec: &MissionSpec, o: &MissionOutcome) -> Result<Vec<PathBuf>> {
    let meta = metadata(spec, o);
    let mission = dir.join("mission");
    fs::create_dir_all(&mission).map_err(|e| StoreError::io("creating", &mission, e))?;
    let mut files = vec![
        write_table(
            &mission,
            "summary.parquet",
            "mission_summary",
            &summary_columns(spec, o),
            &meta,
        )?,
        write_table(
            &mission,
            "cislunar.parquet",
            "mission_cislunar",
            &cislunar_columns(&o.samples),
            &meta,
        )?,
    ];
    if !o.escape_scan.is_empty() {
        let scan = &o.escape_scan;
        let cols = vec![
            Column::F64(
                "escape_phase_deg",
                scan.iter()
                    .map(|p| Some(p.phase_rad.to_degrees()))
                    .collect(),
            ),
            Column::F64(
                "perigee_altitude_km",
                scan.iter()
                    .map(|p| p.perigee_altitude_m.map(|h| h / 1e3))
                    .collect(),
            ),
            Column::Str(
                "status",
                scan.iter()
                    .map(|p| Some(p.status.as_str().to_string()))
                    .collect(),
            ),
        ];
        files.push(write_table(
            &mission,
            "escape_scan.parquet",
            "mission_escape_scan",
            &cols,
            &meta,
        )?);
    }
    let traj = dir.join("trajectories");
    fs::create_dir_all(&traj).map_err(|e| StoreError::io("creating", &traj, e))?;
    let rows: Vec<_> = o
        .entry_samples
        .iter()
        .map(|s| (0u64, spec.entry_vehicle.as_str(), *s))
        .collect();
    files.push(write_trajectories_part(
        &traj,
        "entry.parquet",
        &rows,
        &meta,
    )?);
    if o.sweep.is_some() {
        let sw = dir.join("sweep");
        fs::create_dir_all(&sw).map_err(|e| StoreError::io("creating", &sw, e))?;
        files.push(write_table(
            &sw,
            "cases.parquet",
            "mission_sweep",
            &sweep_columns(spec, o),
            &meta,
        )?);
    }
    let files: Vec<(PathBuf, Digest)> = files;
    let id = MissionIdentity {
        format: MISSION_FORMAT,
        name: spec.name.clone(),
        spec_hash: mission_spec_hash(spec),
        tool_version: TOOL_VERSION.into(),
        files: files.iter().map(|(p, d)| (relative(dir, p), *d)).collect(),
    };
    fsio::write_file_atomically(&mission_identity_path(dir), id.to_json().as_bytes())?;
    Ok(files.into_iter().map(|(p, _)| p).collect())
}

const MISSION_FORMAT: u32 = 1;

/// `DIR/mission.json`: what a mission directory holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MissionIdentity {
    pub format: u32,
    pub name: String,
    pub spec_hash: String,
    pub tool_version: String,
    /// Every file written, relative to the directory, with its digest.
    pub files: BTreeMap<String, Digest>,
}

impl MissionIdentity {
    fn to_json(&self) -> String {
        fsio::checksummed_json(self)
    }
}

pub(crate) fn mission_identity_path(dir: &Path) -> PathBuf {
    dir.join("mission.json")
}

fn relative(dir: &Path, p: &Path) -> String {
    p.strip_prefix(dir)
        .unwrap_or(p)
        .to_string_lossy()
        .into_owned()
}

/// What the mission spec means, independent of comments, layout, key order, its name and
/// description: the hash of its TOML tree re-serialised in canonical (sorted) order.
pub(crate) fn mission_spec_hash(spec: &MissionSpec) -> String {
    let canonical = match spec.text.parse::<toml::Table>() {
        Ok(mut t) => {
            t.remove("name");
            t.remove("description");
            serde_json::to_string(&t).unwrap_or_else(|_| spec.text.clone())
        }
        Err(_) => spec.text.clone(),
    };
    format!("{:016x}", hash_bytes(canonical.as_bytes()))
}

/// The identity of a mission directory, if it holds one that verifies its checksum.
fn read_mission_identity(dir: &Path) -> Result<Option<MissionIdentity>, StoreError> {
    let p = mission_identity_path(dir);
    let bytes = match fsio::read_small(&p, 1 << 20) {
        Ok(Some(b)) => b,
        Ok(None) => return Ok(None),
        Err(e) => return Err(StoreError::format(&p, e.to_string())),
    };
    fsio::from_checksummed_json(&bytes)
        .map(Some)
        .map_err(|e| StoreError::format(&p, format!("not a valid mission identity: {e}")))
}

/// Whether `dir` is the output directory of `reentry mission`.
pub fn is_mission_dir(dir: &Path) -> bool {
    Kind::at(&mission_identity_path(dir)).is_ok_and(|k| k != Kind::Missing)
}

/// Makes `dir` ready for a mission run of `spec`: refuses (exit 2) a directory holding another
/// mission spec's outputs or a campaign's, unless `fresh`, which removes what a mission writes
/// (and its figures).
pub fn prepare(dir: &Path, spec: &MissionSpec, fresh: bool) -> Result<()> {
    match Kind::at(dir)? {
        Kind::Missing | Kind::Dir => {}
        Kind::Symlink if dir.is_dir() => {}
        _ => return Err(StoreError::NotADirectory(dir.to_path_buf())),
    }
    fs::create_dir_all(dir).map_err(|e| StoreError::io("creating", dir, e))?;
    if fresh {
        for sub in ["mission", "sweep", "figures"] {
            let p = dir.join(sub);
            if Kind::at(&p)? == Kind::Dir {
                fs::remove_dir_all(&p).map_err(|e| StoreError::io("removing", &p, e))?;
            }
        }
        for f in ["trajectories/entry.parquet", "mission.json"] {
            let p = dir.join(f);
            if Kind::at(&p)? != Kind::Missing {
                fs::remove_file(&p).map_err(|e| StoreError::io("removing", &p, e))?;
            }
        }
        return Ok(());
    }
    if Kind::at(&super::identity::identity_path(dir))? != Kind::Missing {
        return Err(StoreError::SpecChanged {
            dir: dir.to_path_buf(),
            found: "a campaign's (campaign.json)".into(),
            expected: mission_spec_hash(spec),
        });
    }
    let want = mission_spec_hash(spec);
    match read_mission_identity(dir) {
        Ok(None) => {
            if Kind::at(&dir.join("mission").join("summary.parquet"))? != Kind::Missing {
                return Err(StoreError::SpecChanged {
                    dir: dir.to_path_buf(),
                    found: "unknown (no mission.json)".into(),
                    expected: want,
                });
            }
            Ok(())
        }
        Ok(Some(id)) if id.tool_version != TOOL_VERSION => Err(StoreError::VersionChanged {
            dir: dir.to_path_buf(),
            found: id.tool_version,
            expected: TOOL_VERSION.into(),
        }),
        Ok(Some(id)) if id.spec_hash != want => Err(StoreError::SpecChanged {
            dir: dir.to_path_buf(),
            found: id.spec_hash,
            expected: want,
        }),
        Ok(Some(_)) => Ok(()),
        // A damaged identity is rewritten by the run.
        Err(_) => Ok(()),
    }
}

/// Verifies a mission directory: its identity and every file it names, byte for byte.
pub fn verify(dir: &Path) -> Result<MissionIdentity, StoreError> {
    let id = read_mission_identity(dir)?.ok_or_else(|| StoreError::NotACampaign {
        dir: dir.to_path_buf(),
        file: "mission.json",
        what: "mission",
        hint: String::new(),
    })?;
    let mut bad = Vec::new();
    for (rel, want) in &id.files {
        let p = dir.join(rel);
        let got = fsio::open_regular(&p)
            .map_err(|e| e.to_string())
            .and_then(|f| f.ok_or_else(|| "missing".to_string()))
            .and_then(|f| fsio::digest_file(&f).map_err(|e| e.to_string()));
        match got {
            Ok(d) if d == *want => {}
            Ok(_) => bad.push(format!("{rel}: its bytes are not those recorded")),
            Err(e) => bad.push(format!("{rel}: {e}")),
        }
    }
    if bad.is_empty() {
        Ok(id)
    } else {
        Err(StoreError::MissionDamaged {
            dir: dir.to_path_buf(),
            what: bad.join("; "),
        })
    }
}
