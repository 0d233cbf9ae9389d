//! The corruption corpus: a small finished campaign is damaged in every way a careless or
//! hostile hand (or a crash, or another tool) can damage it. For each damage, `reentry status`
//! must name it with the documented exit code (4: incomplete), `report` must refuse the
//! directory (exit 2), `reentry run` must repair it (exit 0), and the repaired tables must
//! equal those of a clean run row for row, column for column. Nothing the runner moves aside
//! is deleted: it lands in `quarantine/`.
//!
//! The pandas rewrite and the DuckDB `EXCEPT ALL` comparison of the same corpus run in the
//! interop stage (`tests/interop.rs`, ignored here, run by `scripts/test.sh`).

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Arc;

use arrow_array::cast::AsArray;
use arrow_array::{ArrayRef, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;
use reentry::store::parquet::read_parquet;
use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_reentry");

/// 3 vehicles × 40 samples = 120 cases in batches of 10 (12 batches); every 7th case keeps its
/// time history (batches 0, 1, 2, … all hold one), and the best case of each vehicle.
const SPEC: &str = r#"
name = "corruption"
seed = 7
vehicles = ["sphere-cone-45", "sphere-cone-60", "truncated-sphere"]
[design]
kind = "latin-hypercube"
samples = 40
[factors]
alpha_deg = { distribution = "uniform", min = -6.0, max = 0.0 }
gamma_deg = { distribution = "uniform", min = -7.0, max = -5.8 }
[dispersions]
density_scale_pct = { distribution = "normal", sd = 4.0 }
density_profile = true
mass_pct = { distribution = "normal", sd = 1.0 }
[output]
batch_size = 10
trajectories = { every = 7, best = true, interval_s = 5.0 }
"#;
const OTHER_SEED: &str = "seed = 8";

fn reentry(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("runs reentry")
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_TARGET_TMPDIR")).join("corruption")
}

fn copy_dir(from: &Path, to: &Path) {
    let _ = fs::remove_dir_all(to);
    fs::create_dir_all(to).unwrap();
    for e in fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let t = to.join(e.file_name());
        let ft = e.file_type().unwrap();
        if ft.is_dir() {
            if e.file_name() != "locks" {
                copy_dir(&e.path(), &t);
            }
        } else {
            fs::copy(e.path(), t).unwrap();
        }
    }
}

/// The spec, a clean run of it and a clean run of another spec (for foreign parts), made once
/// per test process.
fn fixture() -> (PathBuf, PathBuf, PathBuf) {
    static FIXTURE: std::sync::OnceLock<(PathBuf, PathBuf, PathBuf)> = std::sync::OnceLock::new();
    FIXTURE.get_or_init(make_fixture).clone()
}

fn make_fixture() -> (PathBuf, PathBuf, PathBuf) {
    let r = root().join("fixture");
    let _ = fs::remove_dir_all(&r);
    fs::create_dir_all(&r).unwrap();
    let spec = r.join("corruption.toml");
    fs::write(&spec, SPEC).unwrap();
    let other_spec = r.join("other.toml");
    fs::write(&other_spec, SPEC.replace("seed = 7", OTHER_SEED)).unwrap();
    let clean = r.join("clean");
    let other = r.join("other");
    for (sp, out) in [(&spec, &clean), (&other_spec, &other)] {
        let o = reentry(&["run", s(sp), "--output", s(out), "--quiet"]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    (spec, clean, other)
}

fn status_json(dir: &Path) -> (Option<i32>, Value) {
    let o = reentry(&["status", s(dir), "--json"]);
    let v = serde_json::from_slice(&o.stdout).unwrap_or(Value::Null);
    (o.status.code(), v)
}

fn parquet_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = fs::read_dir(dir)
        .map(|d| {
            d.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| !p.file_name().unwrap().to_string_lossy().starts_with('.'))
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// The two directories' tables are the same, part for part, column for column (metadata aside:
/// the spec path may differ).
fn assert_same_tables(a: &Path, b: &Path) {
    for sub in ["cases", "trajectories"] {
        let (fa, fb) = (parquet_files(&a.join(sub)), parquet_files(&b.join(sub)));
        let names = |v: &[PathBuf]| -> Vec<String> {
            v.iter()
                .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
                .collect()
        };
        assert_eq!(names(&fa), names(&fb), "{sub}: the same part files");
        for (x, y) in fa.iter().zip(&fb) {
            let (bx, by) = (read_parquet(x).unwrap(), read_parquet(y).unwrap());
            let cols = |v: &[RecordBatch]| -> Vec<Vec<ArrayRef>> {
                v.iter().map(|b| b.columns().to_vec()).collect()
            };
            assert_eq!(cols(&bx), cols(&by), "{} differs", y.display());
        }
    }
}

fn flip_bytes(p: &Path, at: usize, n: usize) {
    let mut b = fs::read(p).unwrap();
    for x in &mut b[at..at + n] {
        *x ^= 0xA5;
    }
    fs::write(p, b).unwrap();
}

/// Rewrites a cases part the way pandas/pyarrow do by default: Snappy, and the dictionary
/// columns as plain strings.
fn rewrite_as_other_tool(p: &Path) {
    let batches = read_parquet(p).unwrap();
    let schema = batches[0].schema();
    let fields: Vec<Field> = schema
        .fields()
        .iter()
        .map(|f| match f.data_type() {
            DataType::Dictionary(_, _) => Field::new(f.name(), DataType::Utf8, f.is_nullable()),
            _ => f.as_ref().clone(),
        })
        .collect();
    let plain = Arc::new(Schema::new(fields).with_metadata(schema.metadata().clone()));
    // pyarrow writes the Arrow schema's metadata as Parquet key-value pairs too.
    let kv = schema
        .metadata()
        .iter()
        .map(|(k, v)| parquet::file::metadata::KeyValue::new(k.clone(), v.clone()))
        .collect();
    let props = WriterProperties::builder()
        .set_key_value_metadata(Some(kv))
        .set_compression(Compression::SNAPPY)
        .set_created_by("parquet-cpp-arrow version 17.0.0".into())
        .build();
    let mut out = Vec::new();
    {
        let mut w = ArrowWriter::try_new(&mut out, plain.clone(), Some(props)).unwrap();
        for b in &batches {
            let cols: Vec<ArrayRef> = b
                .columns()
                .iter()
                .map(|c| match c.data_type() {
                    DataType::Dictionary(_, _) => {
                        let d = c.as_any_dictionary();
                        let keys = d.normalized_keys();
                        let vals = d.values().as_any().downcast_ref::<StringArray>().unwrap();
                        Arc::new(StringArray::from_iter_values(
                            keys.iter().map(|&k| vals.value(k)),
                        )) as ArrayRef
                    }
                    _ => c.clone(),
                })
                .collect();
            w.write(&RecordBatch::try_new(plain.clone(), cols).unwrap())
                .unwrap();
        }
        w.close().unwrap();
    }
    fs::write(p, out).unwrap();
}

/// Rewrites a cases part as an earlier build wrote it, schema version 3 in its metadata, and
/// records its new bytes in the journal, as that build's run would have.
fn rewrite_as_older_schema(dir: &Path, batch: u64) {
    let p = dir.join(format!("cases/batch-{batch:08}.parquet"));
    let batches = read_parquet(&p).unwrap();
    let schema = batches[0].schema();
    let mut metadata = schema.metadata().clone();
    assert_eq!(
        metadata.insert("reentry.schema_version", "3").as_deref(),
        Some(reentry::store::schema::SCHEMA_VERSION)
    );
    let older = Arc::new(Schema::new(schema.fields().clone()).with_metadata(metadata.clone()));
    let kv = metadata
        .iter()
        .map(|(k, v)| parquet::file::metadata::KeyValue::new(k.clone(), v.clone()))
        .collect();
    let props = WriterProperties::builder()
        .set_key_value_metadata(Some(kv))
        .build();
    let mut out = Vec::new();
    {
        let mut w = ArrowWriter::try_new(&mut out, older.clone(), Some(props)).unwrap();
        for b in &batches {
            w.write(&RecordBatch::try_new(older.clone(), b.columns().to_vec()).unwrap())
                .unwrap();
        }
        w.close().unwrap();
    }
    fs::write(&p, &out).unwrap();
    let j = dir.join("manifests/shard-0000-of-0001.jsonl");
    let lines: Vec<String> = fs::read_to_string(&j)
        .unwrap()
        .lines()
        .map(|l| {
            let mut v: Value = serde_json::from_str(l).unwrap();
            if v["batch"] == batch {
                v["cases"]["bytes"] = out.len().into();
                v["cases"]["xxh3"] =
                    format!("{:016x}", twox_hash::XxHash3_64::oneshot(&out)).into();
            }
            v.to_string()
        })
        .collect();
    fs::write(&j, lines.join("\n") + "\n").unwrap();
}

type Damage = fn(&Path, &Path);

/// Each damage: its name, the problem kinds `status` must report (any one of them), and what
/// it does to a copy of the clean directory (given the other campaign's directory too).
fn corpus() -> Vec<(&'static str, &'static [&'static str], Damage)> {
    vec![
        (
            "bit flips inside a part",
            &["content_changed", "unreadable"],
            |d, _| {
                let p = d.join("cases/batch-00000005.parquet");
                let n = fs::metadata(&p).unwrap().len() as usize;
                flip_bytes(&p, n / 2, 64);
            },
        ),
        (
            "a part copied over another",
            &["content_changed"],
            |d, _| {
                fs::copy(
                    d.join("cases/batch-00000003.parquet"),
                    d.join("cases/batch-00000004.parquet"),
                )
                .unwrap();
            },
        ),
        ("a truncated trajectory part", &["trajectories"], |d, _| {
            let p = d.join("trajectories/batch-00000002.parquet");
            let b = fs::read(&p).unwrap();
            fs::write(&p, &b[..b.len() / 3]).unwrap();
        }),
        ("a deleted trajectory part", &["trajectories"], |d, _| {
            fs::remove_file(d.join("trajectories/batch-00000006.parquet")).unwrap();
        }),
        (
            "a deleted best-case trajectory part",
            &["best_trajectories"],
            |d, _| {
                fs::remove_file(d.join("trajectories/best.parquet")).unwrap();
            },
        ),
        ("a forged journal line", &["content_changed"], |d, _| {
            // It claims batch 7 with other bytes and the part is then replaced to match
            // nothing: neither the forged record nor the part is believed.
            let j = d.join("manifests/shard-0000-of-0001.jsonl");
            let mut t = fs::read_to_string(&j).unwrap();
            t.push_str(
                "{\"batch\":7,\"rows\":10,\"cases\":{\"bytes\":99,\"xxh3\":\"0123456789abcdef\"},\"trajectories\":null}\n",
            );
            fs::write(&j, t).unwrap();
            flip_bytes(&d.join("cases/batch-00000007.parquet"), 200, 8);
        }),
        ("an edited campaign.json", &["damaged_identity"], |d, _| {
            let p = d.join("campaign.json");
            let t = fs::read_to_string(&p).unwrap();
            let edited = t.replace("\"batch_count\": 12", "\"batch_count\": 13");
            assert_ne!(t, edited);
            fs::write(&p, edited).unwrap();
        }),
        (
            "a stray part past the last batch",
            &["no_such_batch"],
            |d, _| {
                fs::copy(
                    d.join("cases/batch-00000001.parquet"),
                    d.join("cases/batch-00000012.parquet"),
                )
                .unwrap();
            },
        ),
        ("a stray file among the parts", &["stray_file"], |d, _| {
            fs::write(d.join("cases/notes.parquet"), b"not ours").unwrap();
        }),
        ("foreign parts", &["foreign_spec"], |d, other| {
            for b in [2, 9] {
                let n = format!("cases/batch-{b:08}.parquet");
                fs::copy(other.join(&n), d.join(&n)).unwrap();
            }
        }),
        (
            "a symlinked journal",
            &["unrecorded", "foreign_journal"],
            |d, _| {
                let j = d.join("manifests/shard-0000-of-0001.jsonl");
                let target = d.join("elsewhere.jsonl");
                fs::rename(&j, &target).unwrap();
                std::os::unix::fs::symlink(&target, &j).unwrap();
            },
        ),
        (
            "a part rewritten by another tool (Snappy, plain strings)",
            &["content_changed"],
            |d, _| {
                // The rewrite itself must be readable by our reader (no panic, no codec error).
                rewrite_as_other_tool(&d.join("cases/batch-00000008.parquet"));
            },
        ),
        (
            "a part of an older schema, its journal agreeing",
            &["wrong_shape"],
            |d, _| rewrite_as_older_schema(d, 6),
        ),
        ("a symlink in place of a part", &["not_a_file"], |d, _| {
            let p = d.join("cases/batch-00000010.parquet");
            let target = d.join("kept.parquet");
            fs::rename(&p, &target).unwrap();
            std::os::unix::fs::symlink(&target, &p).unwrap();
        }),
        ("a FIFO in place of a part", &["not_a_file"], |d, _| {
            let p = d.join("cases/batch-00000011.parquet");
            fs::remove_file(&p).unwrap();
            let c = std::ffi::CString::new(p.to_str().unwrap()).unwrap();
            // SAFETY: a valid NUL-terminated path.
            assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0);
        }),
        ("a directory in place of a part", &["not_a_file"], |d, _| {
            let p = d.join("cases/batch-00000000.parquet");
            fs::remove_file(&p).unwrap();
            fs::create_dir(&p).unwrap();
        }),
    ]
}

#[test]
fn every_damage_is_named_refused_and_repaired() {
    let (spec, clean, other) = fixture();
    let (code, v) = status_json(&clean);
    assert_eq!(code, Some(0), "{v:#}");
    for (i, (what, kinds, damage)) in corpus().into_iter().enumerate() {
        let d = root().join(format!("case-{i:02}"));
        copy_dir(&clean, &d);
        damage(&d, &other);

        let (code, v) = status_json(&d);
        assert_eq!(code, Some(4), "{what}: status exit code\n{v:#}");
        assert_eq!(v["verdict"], "incomplete", "{what}");
        let found: Vec<&str> = v["problems"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["kind"].as_str().unwrap())
            .collect();
        assert!(
            kinds.iter().any(|k| found.contains(k)),
            "{what}: status names {found:?}, expected one of {kinds:?}"
        );
        let r = reentry(&["report", s(&d)]);
        assert_eq!(r.status.code(), Some(2), "{what}: report refuses");

        let o = reentry(&["run", s(&spec), "--output", s(&d), "--quiet"]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{what}: run repairs\n{}",
            String::from_utf8_lossy(&o.stderr)
        );
        let (code, v) = status_json(&d);
        assert_eq!(code, Some(0), "{what}: repaired\n{v:#}");
        assert_same_tables(&clean, &d);
        let r = reentry(&["report", s(&d), "--json"]);
        assert_eq!(r.status.code(), Some(0), "{what}: report after repair");
    }
}

#[test]
fn a_repair_loses_nothing_and_leaves_no_temp_files() {
    let (spec, clean, _) = fixture();
    let d = root().join("quarantine");
    copy_dir(&clean, &d);
    // A damaged part, a stray file and stale temporary files of a killed writer.
    flip_bytes(&d.join("cases/batch-00000004.parquet"), 100, 16);
    fs::write(d.join("cases/notes.txt"), b"keep me").unwrap();
    fs::write(d.join("cases/.batch-00000004.parquet.tmp-1-2"), b"half").unwrap();
    fs::write(
        d.join("trajectories/.batch-00000001.parquet.tmp-1-3"),
        b"half",
    )
    .unwrap();
    fs::write(d.join("trajectories/.best.parquet.tmp-1-4"), b"half").unwrap();
    let o = reentry(&["run", s(&spec), "--output", s(&d), "--quiet"]);
    assert_eq!(o.status.code(), Some(0));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("redoing batch 4"), "{err}");
    assert!(
        err.contains("notes.txt is not part of the campaign"),
        "{err}"
    );
    // What was moved aside is kept, byte for byte.
    let q: Vec<PathBuf> = parquet_files(&d.join("quarantine"));
    assert_eq!(q.len(), 2, "{q:?}");
    assert!(q
        .iter()
        .any(|p| fs::read(p).unwrap() == b"keep me".as_slice()));
    for sub in ["cases", "trajectories", "manifests"] {
        for e in fs::read_dir(d.join(sub)).unwrap() {
            let n = e.unwrap().file_name().to_string_lossy().into_owned();
            assert!(!n.contains(".tmp-"), "{sub}/{n} survived the run");
        }
    }
    assert_same_tables(&clean, &d);
}

#[test]
fn a_part_past_the_last_batch_never_wraps_the_count() {
    let (spec, clean, _) = fixture();
    let d = root().join("far-batch");
    copy_dir(&clean, &d);
    fs::copy(
        d.join("cases/batch-00000001.parquet"),
        d.join("cases/batch-4294967296.parquet"),
    )
    .unwrap();
    let o = reentry(&["run", s(&spec), "--output", s(&d)]);
    assert_eq!(o.status.code(), Some(0));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("0 computed now, 120 already done"), "{out}");
    assert!(!out.contains("18446744"), "{out}");
    assert_eq!(status_json(&d).0, Some(0));
}

/// A terminal-point campaign: two targets (two references), a few dispersed cases each,
/// batches of 4.
const REFERENCE_SPEC: &str = r#"
name = "corruption-terminal-point"
seed = 3
vehicles = ["truncated-sphere"]
[design]
kind = "latin-hypercube"
samples = 8
[factors]
alpha_deg = -20.0
gamma_deg = -6.13
target_downrange_km = [2000.0, 3000.0]
[guidance]
law = "terminal-point"
[dispersions]
density_scale_pct = { distribution = "normal", sd = 3.0 }
[output]
batch_size = 4
"#;

fn reference_fixture() -> (PathBuf, PathBuf, PathBuf) {
    static FIXTURE: std::sync::OnceLock<(PathBuf, PathBuf, PathBuf)> = std::sync::OnceLock::new();
    FIXTURE
        .get_or_init(|| {
            let r = root().join("reference-fixture");
            let _ = fs::remove_dir_all(&r);
            fs::create_dir_all(&r).unwrap();
            let spec = r.join("terminal-point.toml");
            fs::write(&spec, REFERENCE_SPEC).unwrap();
            // Another campaign's references: other targets.
            let other_spec = r.join("other.toml");
            fs::write(
                &other_spec,
                REFERENCE_SPEC.replace("[2000.0, 3000.0]", "[2500.0, 3500.0]"),
            )
            .unwrap();
            let (clean, other) = (r.join("clean"), r.join("other"));
            for (sp, out) in [(&spec, &clean), (&other_spec, &other)] {
                let o = reentry(&["run", s(sp), "--output", s(out), "--quiet"]);
                assert_eq!(
                    o.status.code(),
                    Some(0),
                    "{}",
                    String::from_utf8_lossy(&o.stderr)
                );
            }
            (spec, clean, other)
        })
        .clone()
}

const REFERENCE: &str = "guidance-reference.parquet";

/// The terminal-point references are verified like every part: each damage is named by `status`
/// (exit 4), refused by `report` and `plot` (exit 2), and repaired by `run`, whose tables and
/// references then equal a clean run's.
#[test]
fn a_damaged_guidance_reference_is_named_refused_and_recomputed() {
    let (spec, clean, other) = reference_fixture();
    assert_eq!(status_json(&clean).0, Some(0));
    let clean_refs = read_parquet(&clean.join(REFERENCE)).unwrap();
    let damages: Vec<(&str, Damage)> = vec![
        ("bit flips", |d, _| {
            let p = d.join(REFERENCE);
            let n = fs::metadata(&p).unwrap().len() as usize;
            flip_bytes(&p, n / 2, 16);
        }),
        ("deleted", |d, _| {
            fs::remove_file(d.join(REFERENCE)).unwrap()
        }),
        ("garbage", |d, _| {
            fs::write(d.join(REFERENCE), b"not parquet").unwrap()
        }),
        ("truncated", |d, _| {
            let p = d.join(REFERENCE);
            let b = fs::read(&p).unwrap();
            fs::write(&p, &b[..b.len() / 2]).unwrap();
        }),
        ("another campaign's file", |d, other| {
            fs::copy(other.join(REFERENCE), d.join(REFERENCE)).unwrap();
        }),
        ("a directory in its place", |d, _| {
            fs::remove_file(d.join(REFERENCE)).unwrap();
            fs::create_dir(d.join(REFERENCE)).unwrap();
        }),
        ("its record deleted", |d, _| {
            fs::remove_file(d.join("manifests/guidance-reference.json")).unwrap();
        }),
        ("its record edited", |d, _| {
            let p = d.join("manifests/guidance-reference.json");
            let t = fs::read_to_string(&p).unwrap();
            fs::write(&p, t.replace("\"references\": 2", "\"references\": 3")).unwrap();
        }),
    ];
    for (i, (what, damage)) in damages.into_iter().enumerate() {
        let d = root().join(format!("reference-{i:02}"));
        copy_dir(&clean, &d);
        damage(&d, &other);
        let (code, v) = status_json(&d);
        assert_eq!(code, Some(4), "{what}: status\n{v:#}");
        let named = v["problems"]
            .as_array()
            .unwrap()
            .iter()
            .any(|p| p["kind"] == "guidance_reference" && p["file"] == REFERENCE);
        assert!(named, "{what}: {v:#}");
        assert_eq!(
            reentry(&["report", s(&d)]).status.code(),
            Some(2),
            "{what}: report"
        );
        let figs = d.join("figs");
        let p = reentry(&["plot", s(&d), "--out", s(&figs)]);
        assert_eq!(p.status.code(), Some(2), "{what}: plot");

        let o = reentry(&["run", s(&spec), "--output", s(&d), "--quiet"]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{what}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert_eq!(status_json(&d).0, Some(0), "{what}: repaired");
        assert_same_tables(&clean, &d);
        let refs = read_parquet(&d.join(REFERENCE)).unwrap();
        assert_eq!(refs, clean_refs, "{what}: the references recomputed");
        // Nothing deleted: what stood in the file's place is in quarantine/.
        if what != "deleted" {
            let q = fs::read_dir(d.join("quarantine")).unwrap().count();
            assert!(q >= 1, "{what}: nothing in quarantine/");
        }
    }
}

/// `run --fresh` over a directory in the reference's place starts over instead of failing
/// (it used to wipe the campaign, then fail on the rename for ever), and a killed writer's
/// temporary reference file is cleaned.
#[test]
fn fresh_runs_and_stale_temporary_references_are_handled() {
    let (spec, clean, _) = reference_fixture();
    let d = root().join("reference-fresh");
    copy_dir(&clean, &d);
    fs::remove_file(d.join(REFERENCE)).unwrap();
    fs::create_dir(d.join(REFERENCE)).unwrap();
    fs::write(d.join(format!(".{REFERENCE}.tmp-1-2")), b"half").unwrap();
    let o = reentry(&["run", s(&spec), "--output", s(&d), "--fresh", "--quiet"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(status_json(&d).0, Some(0));
    assert_same_tables(&clean, &d);
    for e in fs::read_dir(&d).unwrap() {
        let n = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!n.contains(".tmp-"), "{n} survived the run");
    }
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        out.contains("2 terminal-point references computed in"),
        "{out}"
    );
    // The next run reads them back.
    let o = reentry(&["run", s(&spec), "--output", s(&d), "--quiet"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("2 terminal-point references read back"),
        "{out}"
    );
}

/// A verified reference file is read back, not computed again, and a run resumed on it flies
/// exactly the cases of a clean run (the stored flight columns are exact).
#[test]
fn stored_references_are_reused_bit_for_bit() {
    use reentry::campaign::shard::Shard;
    use reentry::campaign::spec::load_spec;
    use reentry::store::run::{run, RunOptions};
    let (spec_path, clean, _) = reference_fixture();
    let d = root().join("reference-resume");
    copy_dir(&clean, &d);
    // One batch of two gone: the resumed run flies it on the stored references.
    fs::remove_file(d.join("cases/batch-00000001.parquet")).unwrap();
    let spec = load_spec(&spec_path).unwrap();
    let opts = RunOptions {
        output_dir: d.clone(),
        threads: Some(2),
        shard: Shard::WHOLE,
        fresh: false,
        watch: reentry::campaign::runner::Watch::default(),
    };
    let summary = run(&spec, &opts).unwrap();
    let used = summary.references.expect("a terminal-point campaign");
    assert!(used.reused, "{used:?}");
    assert_eq!(used.count, 2);
    assert_eq!(summary.computed_now, 4);
    assert_same_tables(&clean, &d);
    assert_eq!(status_json(&d).0, Some(0));
}
