//! The campaign runner end to end, through the `reentry` binary: determinism whatever the
//! thread count, batch size, shard split or resume history; kill-and-resume; refusal of a
//! changed spec; repair of a corrupt part; locking.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use arrow_array::RecordBatch;
use reentry::store::parquet::read_parquet;

const BIN: &str = env!("CARGO_BIN_EXE_reentry");

fn scratch(name: &str) -> PathBuf {
    crate::common::scratch("campaign-tests", name)
}

/// A small dispersed campaign: 2 vehicles × `samples` Latin-hypercube points.
fn spec_text(samples: u64, batch_size: u64) -> String {
    format!(
        r#"
name = "determinism"
seed = 99
vehicles = ["sphere-cone-60", "truncated-sphere"]
[design]
kind = "latin-hypercube"
samples = {samples}
[factors]
alpha_deg = {{ distribution = "uniform", min = -8.0, max = 0.0 }}
gamma_deg = {{ distribution = "uniform", min = -7.0, max = -5.8 }}
[dispersions]
density_scale_pct = {{ distribution = "normal", sd = 4.0 }}
density_profile = true
mass_pct = {{ distribution = "normal", sd = 1.0 }}
cd_pct = {{ distribution = "normal", sd = 2.0 }}
velocity_m_s = {{ distribution = "normal", sd = 5.0 }}
[output]
batch_size = {batch_size}
trajectories = {{ every = 37, best = false, interval_s = 5.0 }}
"#
    )
}

fn write_spec(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("spec.toml");
    std::fs::write(&p, text).unwrap();
    p
}

use crate::common::{reentry, run_ok};

/// All rows of a table directory, keyed by (case_id, ordinal of the row within its case), as
/// one-row batches (schema metadata dropped: it carries the spec path).
fn rows(dir: &Path) -> BTreeMap<(u64, usize), RecordBatch> {
    use arrow_array::cast::AsArray;
    use arrow_array::types::UInt64Type;
    let mut out = BTreeMap::new();
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    for f in files {
        if f.extension().and_then(|e| e.to_str()) != Some("parquet") {
            continue;
        }
        for b in read_parquet(&f).unwrap() {
            let b = RecordBatch::try_new(
                std::sync::Arc::new(arrow_schema::Schema::new(b.schema().fields().clone())),
                b.columns().to_vec(),
            )
            .unwrap();
            let ids = b
                .column_by_name("case_id")
                .unwrap()
                .as_primitive::<UInt64Type>()
                .clone();
            for i in 0..b.num_rows() {
                let id = ids.value(i);
                let n = out.range((id, 0)..(id + 1, 0)).count();
                out.insert((id, n), b.slice(i, 1));
            }
        }
    }
    out
}

fn assert_same_rows(a: &Path, b: &Path) {
    let (ra, rb) = (rows(a), rows(b));
    assert_eq!(ra.len(), rb.len(), "{} vs {}", a.display(), b.display());
    for (id, x) in &ra {
        assert_eq!(
            Some(x),
            rb.get(id),
            "row {id:?} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

fn part_files(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().and_then(|e| e.to_str()) == Some("parquet"))
        .collect();
    v.sort();
    v
}

#[test]
fn bit_identical_whatever_threads_batch_size_and_shards() {
    let root = scratch("determinism");
    let spec = write_spec(&root, &spec_text(150, 16));
    let spec = spec.to_str().unwrap();
    let out = |n: &str| root.join(n);
    let o1 = out("t1");
    let o2 = out("t2");
    run_ok([
        "run",
        spec,
        "--output",
        o1.to_str().unwrap(),
        "--threads",
        "1",
        "--quiet",
    ]);
    run_ok([
        "run",
        spec,
        "--output",
        o2.to_str().unwrap(),
        "--threads",
        "2",
        "--quiet",
    ]);
    // Same threads or not, the part files are the same bytes.
    let (f1, f2) = (part_files(&o1.join("cases")), part_files(&o2.join("cases")));
    assert_eq!(f1.len(), 300usize.div_ceil(16));
    for (a, b) in f1.iter().zip(&f2) {
        assert_eq!(
            std::fs::read(a).unwrap(),
            std::fs::read(b).unwrap(),
            "{}",
            a.display()
        );
    }
    assert_same_rows(&o1.join("trajectories"), &o2.join("trajectories"));

    // Another batch size: another spec, same rows.
    let other = root.join("batch7");
    std::fs::create_dir_all(&other).unwrap();
    let spec7 = write_spec(&other, &spec_text(150, 7));
    let o7 = out("b7");
    run_ok([
        "run",
        spec7.to_str().unwrap(),
        "--output",
        o7.to_str().unwrap(),
        "--quiet",
    ]);
    assert_same_rows(&o1.join("cases"), &o7.join("cases"));

    // Three shards into one directory: the union is the whole.
    let os = out("shards");
    for i in 0..3 {
        let o = run_ok([
            "run",
            spec,
            "--output",
            os.to_str().unwrap(),
            "--shard",
            &format!("{i}/3"),
            "--quiet",
        ]);
        let text = String::from_utf8_lossy(&o.stdout);
        assert_eq!(text.contains("complete    every batch"), i == 2, "{text}");
    }
    assert_same_rows(&o1.join("cases"), &os.join("cases"));
    // The same through the Slurm environment of a 1-based array.
    let oe = out("slurm");
    for id in 1..=3 {
        let o = Command::new(BIN)
            .args([
                "run",
                spec,
                "--output",
                oe.to_str().unwrap(),
                "--shard",
                "auto",
                "--quiet",
            ])
            .env("SLURM_ARRAY_TASK_ID", id.to_string())
            .env("SLURM_ARRAY_TASK_MIN", "1")
            .env("SLURM_ARRAY_TASK_COUNT", "3")
            .env("SLURM_ARRAY_TASK_STEP", "1")
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    assert_same_rows(&o1.join("cases"), &oe.join("cases"));
}

#[test]
fn survives_sigkill_at_random_moments() {
    let root = scratch("kill");
    let spec = write_spec(&root, &spec_text(3000, 50));
    let spec = spec.to_str().unwrap();
    let reference = root.join("reference");
    let t0 = Instant::now();
    run_ok([
        "run",
        spec,
        "--output",
        reference.to_str().unwrap(),
        "--quiet",
    ]);
    let full = t0.elapsed();

    let killed = root.join("killed");
    // Deterministic "random" kill times (xorshift on a fixed seed), each within the first
    // quarter of a full run's time, so every killed run leaves work for the next.
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut kills = 0;
    let mut partial_after_kill = false;
    for _ in 0..12 {
        if kills == 5 {
            break;
        }
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let frac = 0.05 + 0.2 * (x % 1000) as f64 / 1000.0;
        let mut child = Command::new(BIN)
            .args([
                "run",
                spec,
                "--output",
                killed.to_str().unwrap(),
                "--quiet",
                "--threads",
                "1",
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(full.mul_f64(frac));
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap(); // SIGKILL
            kills += 1;
            // Each kill must have left the campaign unfinished for the resume to mean anything.
            let done = std::fs::read_dir(killed.join("cases")).map_or(0, |d| {
                d.filter(|e| {
                    e.as_ref()
                        .is_ok_and(|e| e.path().extension().is_some_and(|x| x == "parquet"))
                })
                .count()
            });
            partial_after_kill |= done < 6000 / 50;
        }
        child.wait().unwrap();
    }
    // Machine load changes how much a killed run gets done, so the count of kills is only
    // bounded below; what matters is that runs died mid-campaign and the resume repaired them.
    assert!(kills >= 2, "only {kills} runs were killed mid-way");
    assert!(partial_after_kill, "no kill left the campaign unfinished");
    let o = run_ok(["run", spec, "--output", killed.to_str().unwrap(), "--quiet"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("complete    every batch"));
    assert_same_rows(&reference.join("cases"), &killed.join("cases"));
    assert_same_rows(
        &reference.join("trajectories"),
        &killed.join("trajectories"),
    );
    // No temp file survives the final run.
    for e in std::fs::read_dir(killed.join("cases")).unwrap() {
        let n = e.unwrap().file_name();
        assert!(!n.to_string_lossy().contains(".tmp-"), "{n:?}");
    }
}

#[test]
fn resume_runs_only_what_is_missing_and_repairs_corrupt_parts() {
    let root = scratch("resume");
    let spec = write_spec(&root, &spec_text(100, 20));
    let spec = spec.to_str().unwrap();
    let out = root.join("out");
    let o = out.to_str().unwrap();
    run_ok(["run", spec, "--output", o, "--quiet"]);
    let parts = part_files(&out.join("cases"));
    let before = rows(&out.join("cases"));
    assert!(before.keys().all(|&(_, n)| n == 0), "one row per case");
    // Truncate one part (a torn write) and delete another.
    let bytes = std::fs::read(&parts[2]).unwrap();
    std::fs::write(&parts[2], &bytes[..bytes.len() / 2]).unwrap();
    std::fs::remove_file(&parts[5]).unwrap();
    let r = run_ok(["run", spec, "--output", o, "--quiet"]);
    let text = String::from_utf8_lossy(&r.stdout);
    assert!(text.contains("40 computed now, 160 already done"), "{text}");
    assert_eq!(rows(&out.join("cases")), before);
    // Nothing left to do: a third run computes nothing.
    let r = run_ok(["run", spec, "--output", o, "--quiet"]);
    assert!(String::from_utf8_lossy(&r.stdout).contains("0 computed now, 200 already done"));
}

#[test]
fn a_changed_spec_is_refused_and_fresh_starts_over() {
    let root = scratch("changed");
    let spec = write_spec(&root, &spec_text(20, 10));
    let s = spec.to_str().unwrap();
    let out = root.join("out");
    let o = out.to_str().unwrap();
    run_ok(["run", s, "--output", o, "--quiet"]);
    let before = std::fs::read(part_files(&out.join("cases"))[0].clone()).unwrap();
    std::fs::write(&spec, spec_text(20, 10).replace("seed = 99", "seed = 100")).unwrap();
    let r = reentry(["run", s, "--output", o, "--quiet"]);
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("different spec") && err.contains("--fresh"),
        "{err}"
    );
    // Nothing was touched.
    assert_eq!(
        std::fs::read(part_files(&out.join("cases"))[0].clone()).unwrap(),
        before
    );
    // A comment is not a change.
    std::fs::write(&spec, format!("# a comment\n{}", spec_text(20, 10))).unwrap();
    run_ok(["run", s, "--output", o, "--quiet"]);
    std::fs::write(&spec, spec_text(20, 10).replace("seed = 99", "seed = 100")).unwrap();
    run_ok(["run", s, "--output", o, "--quiet", "--fresh"]);
    assert_ne!(
        std::fs::read(part_files(&out.join("cases"))[0].clone()).unwrap(),
        before
    );
}

#[test]
fn two_runs_cannot_write_one_directory() {
    use reentry::campaign::shard::Shard;
    use reentry::store::lock::OutputLock;
    let root = scratch("lock");
    let whole = OutputLock::acquire(&root, Shard::WHOLE).unwrap();
    assert!(OutputLock::acquire(&root, Shard { index: 0, count: 2 }).is_err());
    drop(whole);
    let s0 = OutputLock::acquire(&root, Shard { index: 0, count: 2 }).unwrap();
    let _s1 = OutputLock::acquire(&root, Shard { index: 1, count: 2 }).unwrap();
    assert!(OutputLock::acquire(&root, Shard { index: 0, count: 2 }).is_err());
    assert!(OutputLock::acquire(&root, Shard::WHOLE).is_err());
    drop(s0);
    // And through the binary: a second run on a locked directory exits non-zero, touching nothing.
    let spec = write_spec(&root, &spec_text(10, 5));
    let _hold = OutputLock::acquire(&root.join("out"), Shard::WHOLE);
    let r = reentry([
        "run",
        spec.to_str().unwrap(),
        "--output",
        root.join("out").to_str().unwrap(),
        "--quiet",
    ]);
    // A held lock is bad input (exit 2, as the README and the cluster docs' retry rules say).
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("in use by another reentry run"));
    assert!(!root.join("out/cases").exists() || part_files(&root.join("out/cases")).is_empty());
}

#[test]
fn bad_flags_exit_2_with_a_message() {
    let root = scratch("flags");
    let spec = write_spec(&root, &spec_text(10, 5));
    let s = spec.to_str().unwrap();
    for (args, needle) in [
        (vec!["run", s, "--shard", "3/3"], "below the count"),
        (vec!["run", s, "--shard", "auto"], "no array-job index"),
        (vec!["run", s, "--threads", "0"], "--threads"),
        (
            vec!["run", "/nonexistent/spec.toml"],
            "/nonexistent/spec.toml",
        ),
        (vec!["run", s, "--shards", "4"], "--shard auto"),
    ] {
        let r = Command::new(BIN)
            .args(&args)
            .env_remove("SLURM_ARRAY_TASK_ID")
            .env_remove("JOB_COMPLETION_INDEX")
            .env_remove("AWS_BATCH_JOB_ARRAY_INDEX")
            .output()
            .unwrap();
        assert_eq!(r.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&r.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    // Nothing written for any of them.
    assert!(!Path::new("outputs/determinism").exists());
}

#[test]
fn validate_prints_the_plan() {
    let o = run_ok([
        "validate",
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/campaigns/paper-figs-8-10.toml"
        ),
    ]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("4800 cases"), "{text}");
    for v in ["sphere-cone-45", "sphere-cone-60", "truncated-sphere"] {
        assert!(text.contains(&format!("{v:<20} 1600 cases")), "{text}");
    }
    assert!(
        text.contains("alpha_deg") && text.contains("[-10, 0]"),
        "{text}"
    );
    assert!(
        text.contains("gamma_deg") && text.contains("[-7.5, -5.5]"),
        "{text}"
    );
    // The run time, measured on the campaign's own cases (spread over its ids).
    assert!(
        text.contains("estimate    about") && text.contains("measured on 24 of its cases"),
        "{text}"
    );
    // A terminal-point campaign's estimate counts its distinct references (two targets: two).
    let o = run_ok([
        "validate",
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/campaigns/guidance-comparison.toml"
        ),
    ]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("terminal-point references: 2 ×"), "{text}");
}

#[test]
fn campaigns_shipped_are_valid_and_smoke_is_small() {
    for name in ["smoke", "paper-figs-8-10"] {
        let p = format!("{}/campaigns/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let spec = reentry::campaign::spec::load_spec(Path::new(&p)).unwrap();
        let n = reentry::campaign::expand::Expansion::new(&spec).total_cases();
        if name == "smoke" {
            assert!(n <= 3000, "{n}");
            assert!(spec.dispersions.any());
        } else {
            assert_eq!(n, 3 * 1600);
        }
    }
    let _ = Duration::from_secs(0);
    // Every file of campaigns/ is a valid campaign spec, or a valid mission spec.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("campaigns");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            let campaign = reentry::campaign::spec::load_spec(&p);
            let mission = reentry::mission::spec::load_mission_spec(&p);
            assert!(
                campaign.is_ok() || mission.is_ok(),
                "{}: {:?} / {:?}",
                p.display(),
                campaign.err(),
                mission.err()
            );
            n += 1;
        }
    }
    assert!(n >= 20, "{n} specs in campaigns/");
    // The guided speed benchmark is what it says: 100,000 cases, both laws.
    let spec =
        reentry::campaign::spec::load_spec(&dir.join("guided-100k.toml")).expect("guided-100k");
    assert_eq!(
        reentry::campaign::expand::Expansion::new(&spec).total_cases(),
        100_000
    );
    assert_eq!(spec.guidance.law.len(), 2);
}

#[test]
fn best_trajectories_are_the_best_survivable_cases() {
    use arrow_array::cast::AsArray;
    use arrow_array::types::{Float64Type, Int32Type, UInt64Type};
    let root = scratch("best");
    let text = spec_text(60, 16).replace("every = 37, best = false", "every = 0, best = true");
    let spec = write_spec(&root, &text);
    let out = root.join("out");
    // Two shards: only the one that completes the campaign writes best.parquet.
    run_ok([
        "run",
        spec.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
        "--shard",
        "0/2",
        "--quiet",
    ]);
    assert!(!out.join("trajectories/best.parquet").exists());
    run_ok([
        "run",
        spec.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
        "--shard",
        "1/2",
        "--quiet",
    ]);
    // The minimum over the cases table, found here independently of the runner's bookkeeping.
    let mut best: BTreeMap<String, (f64, u64)> = BTreeMap::new();
    for f in part_files(&out.join("cases")) {
        for b in read_parquet(&f).unwrap() {
            let ids = b
                .column_by_name("case_id")
                .unwrap()
                .as_primitive::<UInt64Type>()
                .clone();
            let veh = b
                .column_by_name("vehicle")
                .unwrap()
                .as_dictionary::<Int32Type>()
                .clone();
            let names = veh.values().as_string::<i32>().clone();
            let surv = b.column_by_name("survivable").unwrap().as_boolean().clone();
            let tps = b
                .column_by_name("tps_fraction_pct")
                .unwrap()
                .as_primitive::<Float64Type>()
                .clone();
            for i in 0..b.num_rows() {
                if surv.value(i) {
                    let v = names.value(veh.keys().value(i) as usize).to_string();
                    let e = best.entry(v).or_insert((f64::INFINITY, 0));
                    if (tps.value(i), ids.value(i)) < *e {
                        *e = (tps.value(i), ids.value(i));
                    }
                }
            }
        }
    }
    assert!(!best.is_empty());
    let traj = read_parquet(&out.join("trajectories/best.parquet")).unwrap();
    let mut seen = std::collections::BTreeSet::new();
    for b in &traj {
        let ids = b
            .column_by_name("case_id")
            .unwrap()
            .as_primitive::<UInt64Type>();
        seen.extend(ids.values().iter().copied());
    }
    let want: std::collections::BTreeSet<u64> = best.values().map(|&(_, id)| id).collect();
    assert_eq!(seen, want);
}

/// A guided campaign under each law with every kind of draw (a density profile included),
/// time histories of every 5th case at 2 s.
const REFLY_SPEC: &str = r#"
name = "refly"
seed = 41
vehicles = ["truncated-sphere"]
[design]
kind = "latin-hypercube"
samples = 6
[factors]
alpha_deg = -20.0
gamma_deg = { distribution = "uniform", min = -6.4, max = -5.9 }
heading_deg = { distribution = "uniform", min = 20.0, max = 160.0 }
latitude_deg = 30.0
target_downrange_km = [2500.0, 3500.0]
[guidance]
law = ["predictor-corrector", "apollo", "terminal-point"]
[dispersions]
density_scale_pct = { distribution = "normal", sd = 4.0 }
density_profile = true
cl_pct = { distribution = "normal", sd = 5.0 }
gamma_deg = { distribution = "normal", sd = 0.05 }
[output]
batch_size = 4
trajectories = { every = 5, best = false, interval_s = 2.0 }
"#;

/// `reentry case --from DIR --case-id N` flies case N exactly as the campaign flew it: its row
/// is the stored one (the runner's path and the re-fly's are different code), and its time
/// history the stored one where the campaign kept it.
#[test]
fn a_campaign_case_flown_again_is_the_stored_case() {
    let dir = scratch("refly");
    let spec = write_spec(&dir, REFLY_SPEC);
    let out = dir.join("out");
    run_ok([
        "run",
        spec.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let stored = rows(&out.join("trajectories"));
    for id in [0u64, 3, 5, 8, 10, 14, 15] {
        let own = dir.join(format!("case-{id}"));
        std::fs::create_dir_all(&own).unwrap();
        let traj = own.join("history.parquet");
        let o = run_ok([
            "case",
            "--from",
            out.to_str().unwrap(),
            "--case-id",
            &id.to_string(),
            "--json",
            "--trajectory",
            traj.to_str().unwrap(),
            "--trajectory-interval-s",
            "2",
        ]);
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(v["matches_stored_row"], true, "case {id}: {v:#}");
        assert_eq!(v["case_id"], id);
        let expected_law = match id {
            0..6 => "predictor-corrector",
            6..12 => "apollo",
            _ => "terminal-point",
        };
        assert_eq!(v["guidance_law"], expected_law, "case {id}");
        if id % 5 == 0 {
            // The campaign kept this history: the same samples, column for column.
            let mine = rows(&own);
            let theirs: BTreeMap<_, _> = stored
                .iter()
                .filter(|((c, _), _)| *c == id)
                .map(|(k, b)| (*k, b.clone()))
                .collect();
            assert!(mine.len() > 100, "case {id}: {} samples", mine.len());
            assert_eq!(mine.len(), theirs.len(), "case {id}: samples");
            for (k, b) in &mine {
                assert_eq!(b.columns(), theirs[k].columns(), "case {id}, sample {k:?}");
            }
        }
    }
}
