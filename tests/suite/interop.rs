//! Interop with the tools users query results in: the real `duckdb` and `pandas` Python
//! packages read a campaign written by the `reentry` binary, and must see exactly what the
//! kernel computed in this process.
//!
//! Needs a Python with duckdb, pandas and pyarrow in `REENTRY_PYTHON`; `scripts/test.sh`
//! builds that venv and runs this test (`cargo test --release --test interop -- --ignored`).

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;

use reentry::campaign::expand::Expansion;
use reentry::campaign::runner::fly_case;
use reentry::campaign::spec::load_spec;
use reentry::kernel::Status;
use reentry::store::part_metadata;
use serde_json::{json, Value};

#[test]
#[ignore = "needs REENTRY_PYTHON with duckdb, pandas and pyarrow (scripts/test.sh provides it)"]
fn duckdb_and_pandas_read_what_the_kernel_computed() {
    let python = std::env::var("REENTRY_PYTHON")
        .expect("REENTRY_PYTHON must name a Python with duckdb, pandas, pyarrow");
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("interop");
    let _ = std::fs::remove_dir_all(&root);
    let spec_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("campaigns/smoke.toml");
    let out = root.join("smoke");
    let run = Command::new(env!("CARGO_BIN_EXE_reentry"))
        .args([
            "run",
            spec_path.to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );

    // The Rust side: every case flown again here, straight from the kernel.
    let spec = load_spec(&spec_path).unwrap();
    let exp = Expansion::new(&spec);
    let names = exp.vehicle_names().to_vec();
    let mut per_vehicle: BTreeMap<String, (u64, u64, Option<f64>, f64)> = BTreeMap::new();
    let mut status_counts: BTreeMap<&str, u64> = BTreeMap::new();
    let mut samples = Vec::new();
    for id in 0..exp.total_cases() {
        let (row, _) = fly_case(&exp, &spec, id, false, 1.0);
        let (i, r) = (&row.input, &row.result);
        let v = per_vehicle
            .entry(names[i.vehicle_index as usize].clone())
            .or_insert((0, 0, None, 0.0));
        v.0 += 1;
        v.3 += r.heat_load_j_cm2;
        if r.survivable {
            v.1 += 1;
            v.2 = Some(v.2.map_or(r.tps_fraction_pct, |m: f64| m.min(r.tps_fraction_pct)));
        }
        *status_counts.entry(r.status.as_str()).or_default() += 1;
        if id % 97 == 0 || (r.status != Status::Landed && samples.len() < 40) {
            samples.push(json!({
                "case_id": i.case_id,
                "vehicle": names[i.vehicle_index as usize],
                "alpha_deg": i.alpha_deg,
                "gamma_deg": i.gamma_deg,
                "heat_load_j_cm2": r.heat_load_j_cm2,
                "g_max_entry": r.g_max_entry,
                "status": r.status.as_str(),
                "survivable": r.survivable,
                "splash_latitude_deg": r.splash_latitude_deg,
            }));
        }
    }
    let columns: Vec<String> = reentry::store::schema::cases_schema(true)
        .fields()
        .iter()
        .map(|f| f.name().clone())
        .collect();
    // Every key-value the runner puts in a part, plus the two the writer adds itself.
    let mut metadata: serde_json::Map<String, Value> = part_metadata(&spec, &spec.spec_hash())
        .into_iter()
        .map(|(k, v)| (k, Value::String(v)))
        .collect();
    metadata.insert("reentry.table".into(), "cases".into());
    metadata.insert("reentry.schema_version".into(), "4".into());
    let expected = json!({
        "rows": exp.total_cases(),
        "per_vehicle": per_vehicle.iter().map(|(k, (n, s, m, h))| (k.clone(), json!({
            "cases": n, "survivable": s, "min_tps_fraction_pct": m, "sum_heat_load_j_cm2": h,
        }))).collect::<serde_json::Map<String, Value>>(),
        "status_counts": status_counts,
        "columns": columns,
        "sample_rows": samples,
        "metadata": metadata,
    });
    let expected_path = root.join("expected.json");
    std::fs::write(
        &expected_path,
        serde_json::to_string_pretty(&expected).unwrap(),
    )
    .unwrap();

    let check = Command::new(&python)
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/check_cases.py"))
        .arg(&out)
        .arg(&expected_path)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&check.stdout);
    println!("{text}");
    assert!(
        check.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&check.stderr)
    );
    assert!(text.contains(" passed, 0 failed"));
}

/// A part rewritten by pandas (Snappy, plain strings) and other damage: `status` names it,
/// `run` repairs it, and DuckDB finds the repaired tables equal to a clean run's (`EXCEPT
/// ALL` empty both ways).
#[test]
#[ignore = "needs REENTRY_PYTHON with duckdb, pandas and pyarrow (scripts/test.sh provides it)"]
fn a_pandas_rewrite_is_named_repaired_and_duckdb_sees_the_clean_table() {
    let python = std::env::var("REENTRY_PYTHON")
        .expect("REENTRY_PYTHON must name a Python with duckdb, pandas, pyarrow");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/check_repair.py");
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("interop-repair");
    let _ = std::fs::remove_dir_all(&root);
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("campaigns/smoke.toml");
    let bin = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_reentry"))
            .args(args)
            .output()
            .unwrap()
    };
    let (clean, damaged) = (root.join("clean"), root.join("damaged"));
    for d in [&clean, &damaged] {
        let o = bin(&[
            "run",
            spec.to_str().unwrap(),
            "--output",
            d.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let part = damaged.join("cases/batch-00000007.parquet");
    let o = Command::new(&python)
        .arg(&script)
        .arg("rewrite")
        .arg(&part)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    println!("{}", String::from_utf8_lossy(&o.stdout));
    // The store's reader reads what pandas wrote (Snappy, plain strings), though the part is
    // no longer trusted as the campaign's.
    let names: Vec<String> = ["sphere-cone-45", "sphere-cone-60", "truncated-sphere"]
        .map(String::from)
        .to_vec();
    let mut seen = 0;
    let rows = reentry::store::cases::scan_part(&part, &names, true, |r| {
        seen += r.len();
        Ok(())
    })
    .unwrap();
    assert_eq!((rows, seen), (100, 100));
    // And a bit flip in another part, a deleted time-history part.
    let other = damaged.join("cases/batch-00000012.parquet");
    let mut bytes = std::fs::read(&other).unwrap();
    let mid = bytes.len() / 2;
    for b in &mut bytes[mid..mid + 64] {
        *b ^= 0xff;
    }
    std::fs::write(&other, bytes).unwrap();
    std::fs::remove_file(damaged.join("trajectories/batch-00000004.parquet")).unwrap();

    let st = bin(&["status", damaged.to_str().unwrap(), "--json"]);
    assert_eq!(st.status.code(), Some(4));
    let v: Value = serde_json::from_slice(&st.stdout).unwrap();
    let problem = |file: &str| {
        v["problems"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["file"] == file)
            .cloned()
            .unwrap_or(Value::Null)
    };
    let p = problem("cases/batch-00000007.parquet");
    assert_eq!(p["kind"], "content_changed", "{v:#}");
    assert!(
        p["detail"].as_str().unwrap().contains("rewritten by"),
        "{p}"
    );
    assert_eq!(
        problem("cases/batch-00000012.parquet")["kind"],
        "content_changed"
    );
    assert_eq!(
        problem("trajectories/batch-00000004.parquet")["kind"],
        "trajectories"
    );

    let o = bin(&[
        "run",
        spec.to_str().unwrap(),
        "--output",
        damaged.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        bin(&["status", damaged.to_str().unwrap()]).status.code(),
        Some(0)
    );
    let o = Command::new(&python)
        .arg(&script)
        .arg("compare")
        .arg(&clean)
        .arg(&damaged)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    println!("{text}");
    assert!(
        o.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(text.contains(" passed, 0 failed"));
}
