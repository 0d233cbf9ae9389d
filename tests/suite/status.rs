//! `reentry status` on campaign directories built by running shards through the binary:
//! complete, one shard missing, a damaged part, a part of another spec, lost journals, failed
//! cases, no campaign.json. Expected values come from the spec's arithmetic and from the
//! tables of a single-process run, read here with the Parquet reader, not from `status`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use arrow_array::cast::AsArray;
use arrow_array::types::{Int32Type, UInt64Type};
use reentry::campaign::expand::Expansion;
use reentry::campaign::runner::fly_case;
use reentry::campaign::shard::Shard;
use reentry::campaign::spec::load_spec;
use reentry::kernel::Status;
use reentry::store::journal::batch_file_name;
use reentry::store::lock::OutputLock;
use reentry::store::parquet::read_parquet;
use reentry::store::run::CampaignWriter;
use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_reentry");

/// 2 vehicles × 50 samples = 100 cases in batches of 15: 7 batches, the last of 10.
const TOTAL: u64 = 100;
const BATCH: u64 = 15;
const BATCHES: u64 = 7;

fn spec_text(seed: u64) -> String {
    format!(
        r#"
name = "status-test"
seed = {seed}
vehicles = ["sphere-cone-60", "truncated-sphere"]
[design]
kind = "monte-carlo"
samples = 50
[factors]
alpha_deg = {{ distribution = "uniform", min = -8.0, max = 0.0 }}
gamma_deg = {{ distribution = "uniform", min = -7.0, max = -5.8 }}
[dispersions]
density_scale_pct = {{ distribution = "normal", sd = 4.0 }}
mass_pct = {{ distribution = "normal", sd = 1.0 }}
[output]
batch_size = {BATCH}
"#
    )
}

fn scratch(name: &str) -> PathBuf {
    crate::common::scratch("status-tests", name)
}

fn write_spec(dir: &Path, seed: u64) -> PathBuf {
    let p = dir.join(format!("spec-{seed}.toml"));
    std::fs::write(&p, spec_text(seed)).unwrap();
    p
}

fn reentry(args: &[&str]) -> Output {
    Command::new(BIN)
        .args(args)
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Runs shards `which` of an `n`-way split of `spec` into `out`.
fn run_shards(spec: &Path, out: &Path, n: u64, which: &[u64]) {
    for i in which {
        let o = reentry(&[
            "run",
            s(spec),
            "--output",
            s(out),
            "--shard",
            &format!("{i}/{n}"),
            "--threads",
            "2",
            "--quiet",
        ]);
        assert!(
            o.status.success(),
            "shard {i}/{n}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

/// `reentry status DIR [extra] --json`: exit code and the parsed report.
fn status_json(dir: &Path, extra: &[&str]) -> (i32, Value) {
    let mut args = vec!["status", s(dir)];
    args.extend_from_slice(extra);
    args.push("--json");
    let o = reentry(&args);
    let v: Value = serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "status --json printed no JSON ({e}): {}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        )
    });
    let code = o.status.code().unwrap();
    assert_eq!(v["exit_code"], code);
    (code, v)
}

fn status_text(dir: &Path) -> (i32, String, String) {
    let o = reentry(&["status", s(dir)]);
    (
        o.status.code().unwrap(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Status counts and failed ids over the `cases` tables of `dir`, read row by row.
fn table_counts(dir: &Path) -> (BTreeMap<String, u64>, Vec<u64>) {
    let mut counts = BTreeMap::new();
    let mut failed = Vec::new();
    for e in std::fs::read_dir(dir.join("cases")).unwrap() {
        let p = e.unwrap().path();
        if p.extension().and_then(|x| x.to_str()) != Some("parquet") {
            continue;
        }
        for b in read_parquet(&p).unwrap() {
            let ids = b.column_by_name("case_id").unwrap();
            let ids = ids.as_primitive::<UInt64Type>();
            let st = b.column_by_name("status").unwrap();
            let st = st.as_dictionary::<Int32Type>();
            let names = st.values().as_string::<i32>();
            for i in 0..b.num_rows() {
                let name = names.value(st.keys().value(i) as usize).to_string();
                if name == "failed" {
                    failed.push(ids.value(i));
                }
                *counts.entry(name).or_insert(0) += 1;
            }
        }
    }
    failed.sort_unstable();
    (counts, failed)
}

fn counts_of(v: &Value) -> BTreeMap<String, u64> {
    ["landed", "skip_out", "time_limit", "failed"]
        .iter()
        .filter_map(|k| {
            let n = v[*k].as_u64().unwrap();
            (n > 0).then(|| (k.to_string(), n))
        })
        .collect()
}

fn batch_cases(b: u64) -> std::ops::Range<u64> {
    b * BATCH..((b + 1) * BATCH).min(TOTAL)
}

/// A single-process run (the reference) and a 3-shard run of the same spec.
fn reference_and_sharded(name: &str) -> (PathBuf, PathBuf, PathBuf) {
    let d = scratch(name);
    let spec = write_spec(&d, 5);
    let single = d.join("single");
    run_shards(&spec, &single, 1, &[0]);
    let sharded = d.join("sharded");
    run_shards(&spec, &sharded, 3, &[0, 1, 2]);
    (spec, single, sharded)
}

#[test]
fn complete_campaign_matches_the_single_process_run() {
    let (_, single, sharded) = reference_and_sharded("complete");
    let (code, v) = status_json(&sharded, &[]);
    assert_eq!(code, 0, "{v:#}");
    assert_eq!(v["verdict"], "complete");
    assert_eq!(v["campaign"]["total_cases"], TOTAL);
    assert_eq!(v["campaign"]["batch_count"], BATCHES);
    assert_eq!(v["batches_done"], BATCHES);
    assert_eq!(v["cases_done"], TOTAL);
    assert_eq!(v["missing_cases"], serde_json::json!([]));
    assert_eq!(v["problems"], serde_json::json!([]));
    let (counts, failed) = table_counts(&single);
    assert!(failed.is_empty());
    assert_eq!(counts_of(&v["status_counts"]), counts);

    // One split, the array's: shard i owns batches b ≡ i (mod 3).
    let splits = v["splits"].as_array().unwrap();
    assert_eq!(splits.len(), 1);
    assert_eq!(splits[0]["shards"], 3);
    assert_eq!(splits[0]["source"], "journals");
    let mut sum = 0;
    for (i, sh) in splits[0]["shard"].as_array().unwrap().iter().enumerate() {
        let owned: Vec<u64> = (0..BATCHES).filter(|b| b % 3 == i as u64).collect();
        let cases: u64 = owned.iter().map(|&b| batch_cases(b).count() as u64).sum();
        assert_eq!(sh["index"], i as u64);
        assert_eq!(sh["journal"], true);
        assert_eq!(sh["batches_total"], owned.len() as u64);
        assert_eq!(sh["batches_done"], owned.len() as u64);
        assert_eq!(sh["cases_total"], cases);
        assert_eq!(sh["cases_done"], cases);
        sum += sh["cases_done"].as_u64().unwrap();
    }
    assert_eq!(sum, TOTAL);

    // The single-process directory is complete too, as one shard.
    let (code, v) = status_json(&single, &[]);
    assert_eq!(code, 0);
    assert_eq!(v["splits"][0]["shards"], 1);

    // Another split, on request: 2 shards of 4 and 3 batches.
    let (code, v) = status_json(&sharded, &["--shards", "2"]);
    assert_eq!(code, 0);
    assert_eq!(v["splits"][0]["source"], "requested");
    assert_eq!(v["splits"][0]["shard"][0]["batches_total"], 4);
    assert_eq!(v["splits"][0]["shard"][1]["batches_total"], 3);

    let (code, text, _) = status_text(&sharded);
    assert_eq!(code, 0);
    let last = text.lines().last().unwrap();
    assert!(last.starts_with("verdict     complete"), "{text}");
}

#[test]
fn missing_shard_is_reported_with_its_case_ranges() {
    let d = scratch("missing-shard");
    let spec = write_spec(&d, 5);
    let out = d.join("out");
    run_shards(&spec, &out, 3, &[0, 2]);
    let (code, v) = status_json(&out, &[]);
    assert_eq!(code, 4, "{v:#}");
    assert_eq!(v["verdict"], "incomplete");
    let missing: Vec<u64> = (0..BATCHES).filter(|b| b % 3 == 1).collect();
    assert_eq!(v["missing_batches"], serde_json::json!(missing));
    let ranges: Vec<Value> = missing
        .iter()
        .map(|&b| {
            let r = batch_cases(b);
            serde_json::json!({"first": r.start, "last": r.end - 1})
        })
        .collect();
    assert_eq!(v["missing_cases"], Value::Array(ranges.clone()));
    let missing_cases: u64 = missing.iter().map(|&b| batch_cases(b).count() as u64).sum();
    assert_eq!(v["cases_done"], TOTAL - missing_cases);
    let sh = &v["splits"][0]["shard"];
    assert_eq!(sh[1]["journal"], false);
    assert_eq!(sh[1]["batches_done"], 0);
    assert_eq!(sh[1]["missing_cases"], Value::Array(ranges));
    assert_eq!(sh[0]["missing_batches"], serde_json::json!([]));
    assert_eq!(sh[2]["missing_batches"], serde_json::json!([]));

    let (code, text, _) = status_text(&out);
    assert_eq!(code, 4);
    assert!(text.contains("--shard 1/3"), "{text}");
    assert!(text.contains("--only 1"), "{text}");

    // Running the missing shard completes the campaign.
    run_shards(&spec, &out, 3, &[1]);
    assert_eq!(status_json(&out, &[]).0, 0);
}

#[test]
fn damaged_and_foreign_parts_count_as_missing() {
    let (spec, single, sharded) = reference_and_sharded("damaged");

    // A part cut short (as by a writer killed without the atomic rename, or a bad copy).
    let part = sharded.join("cases").join(batch_file_name(4));
    let bytes = std::fs::read(&part).unwrap();
    std::fs::write(&part, &bytes[..bytes.len() / 2]).unwrap();
    // A part of another spec (another seed) in place of batch 2.
    let other_dir = scratch("damaged-other");
    let other_spec = write_spec(&other_dir, 6);
    let other = other_dir.join("out");
    run_shards(&other_spec, &other, 1, &[0]);
    std::fs::copy(
        other.join("cases").join(batch_file_name(2)),
        sharded.join("cases").join(batch_file_name(2)),
    )
    .unwrap();

    let (code, v) = status_json(&sharded, &[]);
    assert_eq!(code, 4, "{v:#}");
    assert_eq!(v["missing_batches"], serde_json::json!([2, 4]));
    let problems = v["problems"].as_array().unwrap();
    let kind_of = |b: u64| {
        problems
            .iter()
            .find(|p| p["batch"] == b)
            .map(|p| p["kind"].as_str().unwrap().to_string())
    };
    assert_eq!(kind_of(4).as_deref(), Some("unreadable"));
    assert_eq!(kind_of(2).as_deref(), Some("foreign_spec"));
    // Shard 1/3 owns batch 4, shard 2/3 batch 2.
    let sh = &v["splits"][0]["shard"];
    assert_eq!(sh[0]["missing_batches"], serde_json::json!([]));
    assert_eq!(sh[1]["missing_batches"], serde_json::json!([4]));
    assert_eq!(sh[2]["missing_batches"], serde_json::json!([2]));
    let (_, text, _) = status_text(&sharded);
    assert!(text.contains("belongs to another spec"), "{text}");
    assert!(text.contains("shards 1, 2 of 3"), "{text}");

    // Rerunning those shards repairs both, and the directory equals the reference again.
    run_shards(&spec, &sharded, 3, &[1, 2]);
    let (code, v) = status_json(&sharded, &[]);
    assert_eq!(code, 0, "{v:#}");
    assert_eq!(counts_of(&v["status_counts"]), table_counts(&single).0);
}

#[test]
fn parts_no_journal_recorded_are_not_trusted_and_are_redone() {
    let (spec, single, sharded) = reference_and_sharded("no-journal");
    std::fs::remove_dir_all(sharded.join("manifests")).unwrap();
    let (code, v) = status_json(&sharded, &[]);
    assert_eq!(code, 4, "{v:#}");
    assert_eq!(v["splits"][0]["source"], "whole");
    assert_eq!(v["batches_done"], 0);
    let unrecorded = v["problems"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["kind"] == "unrecorded")
        .count() as u64;
    assert_eq!(unrecorded, BATCHES);
    // A run redoes them all and the table is the reference's again.
    let o = reentry(&["run", s(&spec), "--output", s(&sharded), "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains(&format!("{TOTAL} computed now")));
    let (code, v) = status_json(&sharded, &[]);
    assert_eq!(code, 0, "{v:#}");
    assert_eq!(counts_of(&v["status_counts"]), table_counts(&single).0);
}

#[test]
fn failed_cases_are_listed_from_the_tables() {
    let (spec_path, _, sharded) = reference_and_sharded("failed");
    // Rewrite batch 3 as if two of its cases had failed, through the store's writer (part and
    // journal), as a run whose integrations broke down would have written it.
    let spec = load_spec(&spec_path).unwrap();
    let exp = Expansion::new(&spec);
    let want_failed = [47u64, 52];
    let rows: Vec<_> = batch_cases(3)
        .map(|id| {
            let mut row = fly_case(&exp, &spec, id, false, 1.0).0;
            if want_failed.contains(&id) {
                row.result.status = Status::Failed;
                row.result.survivable = false;
                row.result.message = Some("integration failed (test)".into());
            }
            row
        })
        .collect();
    let shard = Shard { index: 0, count: 3 };
    let lock = OutputLock::acquire(&sharded, shard).unwrap();
    let writer = CampaignWriter::open(&sharded, &spec, shard, &mut Vec::new()).unwrap();
    writer.write_batch(3, &rows, &[]).unwrap();
    drop((writer, lock));

    let (code, v) = status_json(&sharded, &[]);
    assert_eq!(code, 3, "{v:#}");
    assert_eq!(v["verdict"], "complete_with_failures");
    let (counts, failed) = table_counts(&sharded);
    assert_eq!(failed, want_failed);
    assert_eq!(v["failed_case_ids"], serde_json::json!(want_failed));
    assert_eq!(
        v["splits"][0]["shard"][0]["failed_case_ids"],
        serde_json::json!(want_failed)
    );
    assert_eq!(counts_of(&v["status_counts"]), counts);
    let (_, text, _) = status_text(&sharded);
    assert!(text.contains("failed      2 cases: 47, 52"), "{text}");
}

#[test]
fn not_a_campaign_directory() {
    let d = scratch("not-a-campaign");
    let (code, _, err) = status_text(&d);
    assert_eq!(code, 2);
    assert!(err.contains("has no campaign.json"), "{err}");
    let (code, _, err) = status_text(&d.join("nope"));
    assert_eq!(code, 2);
    assert!(err.contains("does not exist"), "{err}");

    // Parts without their campaign.json.
    let spec = write_spec(&d, 5);
    let out = d.join("out");
    run_shards(&spec, &out, 2, &[0]);
    std::fs::remove_file(out.join("campaign.json")).unwrap();
    let (code, _, err) = status_text(&out);
    assert_eq!(code, 2);
    assert!(err.contains("part files in cases/"), "{err}");

    // A journal of another spec is reported and ignored.
    let other = d.join("other");
    run_shards(&write_spec(&d, 6), &other, 2, &[1]);
    let out2 = d.join("out2");
    run_shards(&spec, &out2, 2, &[0, 1]);
    std::fs::copy(
        other.join("manifests").join("shard-0001-of-0002.jsonl"),
        out2.join("manifests").join("shard-0000-of-0005.jsonl"),
    )
    .unwrap();
    let (code, v) = status_json(&out2, &[]);
    assert_eq!(code, 0, "{v:#}");
    assert_eq!(v["splits"].as_array().unwrap().len(), 1);
    assert_eq!(v["problems"][0]["kind"], "foreign_journal");

    assert_eq!(
        reentry(&["status", s(&out2), "--shards", "0"])
            .status
            .code(),
        Some(2)
    );
}
