//! Exit codes as the README documents them, the same for the same condition in every command:
//! 0 success, 1 a run-time failure, 2 bad input (a flag, a spec, a directory that is not what
//! the command needs, a lock held), 3 cases failed (mission: did not land), 4 incomplete.
//! Each condition is pinned to its exact code, and its message checked.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use reentry::campaign::shard::Shard;
use reentry::store::lock::OutputLock;
use serde_json::Value;

const BIN: &str = env!("CARGO_BIN_EXE_reentry");

fn reentry(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().expect("runs reentry")
}

fn code_and_err(args: &[&str]) -> (Option<i32>, String) {
    let o = reentry(args);
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn scratch(name: &str) -> PathBuf {
    crate::common::scratch("exit-codes", name)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

const SPEC: &str = r#"
name = "exit-codes"
seed = 3
vehicles = ["truncated-sphere"]
[design]
kind = "grid"
[factors]
alpha_deg = [-4.0, -2.0]
gamma_deg = [-6.5, -6.0]
[output]
batch_size = 2
"#;

fn small_campaign(root: &Path) -> (PathBuf, PathBuf) {
    let spec = root.join("spec.toml");
    fs::write(&spec, SPEC).unwrap();
    let out = root.join("out");
    let o = reentry(&["run", s(&spec), "--output", s(&out), "--quiet"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    (spec, out)
}

#[test]
fn a_directory_that_is_not_a_campaign_is_bad_input_for_every_command() {
    let root = scratch("not-a-campaign");
    let empty = root.join("empty");
    fs::create_dir_all(&empty).unwrap();
    let file = root.join("a-file");
    fs::write(&file, b"x").unwrap();
    for cmd in ["status", "report", "plot"] {
        let (code, err) = code_and_err(&[cmd, s(&empty)]);
        assert_eq!(code, Some(2), "{cmd} on an empty directory: {err}");
        assert!(err.contains("has no campaign.json"), "{cmd}: {err}");
        let (code, err) = code_and_err(&[cmd, s(&root.join("missing"))]);
        assert_eq!(code, Some(2), "{cmd} on a missing directory: {err}");
        assert!(err.contains("does not exist"), "{cmd}: {err}");
        let (code, err) = code_and_err(&[cmd, s(&file)]);
        assert_eq!(code, Some(2), "{cmd} on a file: {err}");
        assert!(err.contains("is not a directory"), "{cmd}: {err}");
    }
    let spec = root.join("spec.toml");
    fs::write(&spec, SPEC).unwrap();
    let (code, err) = code_and_err(&["run", s(&spec), "--output", s(&file), "--quiet"]);
    assert_eq!(code, Some(2), "run --output a file: {err}");
    assert!(err.contains("is not a directory"), "{err}");
}

#[test]
fn a_held_lock_is_exit_2_for_run_and_mission() {
    let root = scratch("lock");
    let (spec, out) = small_campaign(&root);
    let _held = OutputLock::acquire(&out, Shard::WHOLE).unwrap();
    let (code, err) = code_and_err(&["run", s(&spec), "--output", s(&out), "--quiet"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("in use by another reentry run"), "{err}");
    let (code, err) = code_and_err(&[
        "run",
        s(&spec),
        "--output",
        s(&out),
        "--shard",
        "0/2",
        "--quiet",
    ]);
    assert_eq!(code, Some(2), "{err}");

    let mission_dir = root.join("mission");
    let _m = OutputLock::acquire(&mission_dir, Shard::WHOLE).unwrap();
    let mission = Path::new(env!("CARGO_MANIFEST_DIR")).join("campaigns/lunar-return.toml");
    let (code, err) = code_and_err(&[
        "mission",
        s(&mission),
        "--output",
        s(&mission_dir),
        "--no-plots",
        "--quiet",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("in use by another reentry run"), "{err}");
}

#[test]
fn status_codes_and_sizes() {
    let root = scratch("status");
    let (spec, out) = small_campaign(&root);
    assert_eq!(reentry(&["status", s(&out)]).status.code(), Some(0));
    // A split into more shards than batches, up to u64::MAX, is a bad flag, not a panic.
    for n in ["3", "18446744073709551615"] {
        let (code, err) = code_and_err(&["status", s(&out), "--shards", n]);
        assert_eq!(code, Some(2), "--shards {n}: {err}");
        assert!(err.contains("1 to 2 shards"), "{err}");
    }
    let (code, err) = code_and_err(&["status", s(&out), "--shards", "18446744073709551616"]);
    assert_eq!(code, Some(2), "{err}");
    // Incomplete: 4 for status, 2 for report and plot (with the same reason), 0 with
    // --allow-incomplete.
    fs::remove_file(out.join("cases/batch-00000001.parquet")).unwrap();
    assert_eq!(reentry(&["status", s(&out)]).status.code(), Some(4));
    for cmd in ["report", "plot"] {
        let (code, err) = code_and_err(&[cmd, s(&out)]);
        assert_eq!(code, Some(2), "{cmd}: {err}");
        assert!(err.contains("2 of 4 cases missing"), "{cmd}: {err}");
        let (code, err) = code_and_err(&[cmd, s(&out), "--allow-incomplete"]);
        assert_eq!(code, Some(0), "{cmd} --allow-incomplete: {err}");
        assert!(err.contains("only its verified parts"), "{cmd}: {err}");
    }
    let o = reentry(&["run", s(&spec), "--output", s(&out), "--quiet"]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(reentry(&["status", s(&out)]).status.code(), Some(0));
}

#[test]
fn threads_are_bounded() {
    let root = scratch("threads");
    let spec = root.join("spec.toml");
    fs::write(&spec, SPEC).unwrap();
    let out = root.join("out");
    let (code, err) = code_and_err(&["run", s(&spec), "--output", s(&out), "--threads", "5000"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("at most 1024"), "{err}");
    let (code, err) = code_and_err(&["run", s(&spec), "--output", s(&out), "--threads", "0"]);
    assert_eq!(code, Some(2), "{err}");
    let cores = std::thread::available_parallelism().unwrap().get();
    let (code, err) = code_and_err(&[
        "run",
        s(&spec),
        "--output",
        s(&out),
        "--quiet",
        "--threads",
        &(cores + 1).to_string(),
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("more than the"),
        "a warning beyond the core count: {err}"
    );
}

#[test]
fn fresh_clears_the_figures_too() {
    let root = scratch("fresh");
    let (spec, out) = small_campaign(&root);
    assert_eq!(reentry(&["plot", s(&out)]).status.code(), Some(0));
    assert!(out.join("figures").is_dir());
    let o = reentry(&["run", s(&spec), "--output", s(&out), "--quiet", "--fresh"]);
    assert_eq!(o.status.code(), Some(0));
    assert!(
        !out.join("figures").exists(),
        "--fresh leaves no stale figures"
    );
}

fn case_json(extra: &[&str]) -> Value {
    let mut args = vec![
        "case",
        "--vehicle",
        "truncated-sphere",
        "--alpha-deg",
        "-3.52",
        "--gamma-deg",
        "-6.13",
        "--json",
    ];
    args.extend_from_slice(extra);
    let o = reentry(&args);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn case_flags() {
    // A negative number is a value, refused by its own check, like every other flag's.
    let base = [
        "case",
        "--vehicle",
        "truncated-sphere",
        "--alpha-deg",
        "-3.5",
        "--gamma-deg",
        "-6.1",
    ];
    let with = |extra: &[&str]| {
        let mut v = base.to_vec();
        v.extend_from_slice(extra);
        code_and_err(&v)
    };
    let (code, err) = with(&["--velocity-m-s", "-11000"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("--velocity-m-s -11000: must be a positive number"),
        "{err}"
    );
    let (code, err) = with(&["--dt-s", "0.1"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("applies to --integrator rk4 only"), "{err}");
    let (code, err) = with(&["--integrator", "rk4", "--rtol", "1e-6"]);
    assert_eq!(code, Some(2), "{err}");
    let (code, _) = with(&["--bogus"]);
    assert_eq!(code, Some(2));
    // Guidance flags: only with guidance, and within their ranges.
    let (code, err) = with(&["--bank-rate-deg-s", "10"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("applies with --guidance predictor-corrector, apollo or terminal-point only"),
        "{err}"
    );
    let guided = ["--guidance", "predictor-corrector", "--target-downrange-km"];
    let (code, err) = with(&[&guided[..], &["3000", "--bank-accel-deg-s2", "0"]].concat());
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("--bank-accel-deg-s2 0: must be in [0.1, 3600]"),
        "{err}"
    );
    let (code, err) = with(&[&guided[..], &["3000", "--g-limiter-fraction", "1.5"]].concat());
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("--g-limiter-fraction 1.5: must be in [0, 1]"),
        "{err}"
    );
    let (code, err) = with(&[&guided[..], &["25000"]].concat());
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("must be in (0, 20000] km"), "{err}");
    let (code, err) = with(&["--guidance", "predictor-corrector"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("needs a target"), "{err}");
    // Both target forms at once: two targets, not none.
    let two = [
        &guided[..],
        &[
            "3000",
            "--target-latitude-deg",
            "10",
            "--target-longitude-deg",
            "20",
        ],
    ]
    .concat();
    let (code, err) = with(&two);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("are two targets") && err.contains("not both"),
        "{err}"
    );
    let (code, err) = with(&["--guidance", "apollo", "--target-latitude-deg", "10"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("--target-latitude-deg needs --target-longitude-deg too"),
        "{err}"
    );

    // Angles are reduced modulo 360° before conversion: 1e17 = 277777777777777 · 360 + 280
    // exactly, so 1e17° flies as 280° does (and 1e17 has no fraction to lose).
    let far = case_json(&["--longitude-deg", "1e17", "--heading-deg", "1e17"]);
    let near = case_json(&["--longitude-deg", "280", "--heading-deg", "280"]);
    for k in ["downrange_km", "splash_latitude_deg", "heat_load_j_cm2"] {
        assert_eq!(far[k], near[k], "{k}");
    }
    assert_eq!(
        far["splash_longitude_deg"]
            .as_f64()
            .unwrap()
            .rem_euclid(360.0),
        near["splash_longitude_deg"]
            .as_f64()
            .unwrap()
            .rem_euclid(360.0)
    );

    // --json holds every field the table shows.
    let v = case_json(&[]);
    for k in [
        "vehicle",
        "alpha_deg",
        "gamma_deg",
        "bank_deg",
        "entry_altitude_m",
        "entry_velocity_m_s",
        "entry_gamma_deg",
        "entry_heading_deg",
        "entry_latitude_deg",
        "entry_longitude_deg",
        "mass_kg",
        "c_d",
        "c_l",
        "lift_to_drag",
        "ballistic_coefficient_kg_m2",
        "status",
        "g_max_entry",
        "g_max_entry_time_s",
        "g_max",
        "survivable",
        "peak_heat_rate_w_cm2",
        "peak_heat_rate_time_s",
        "heat_load_j_cm2",
        "tps_fraction_pct",
        "drogue_time_s",
        "drogue_altitude_m",
        "main_time_s",
        "main_altitude_m",
        "splash_time_s",
        "splash_latitude_deg",
        "splash_longitude_deg",
        "splash_speed_m_s",
        "downrange_km",
        "steps",
        "rhs_evals",
    ] {
        assert!(v.get(k).is_some(), "case --json lacks {k}: {v:#}");
    }
    let (cd, cl, ld) = (
        v["c_d"].as_f64().unwrap(),
        v["c_l"].as_f64().unwrap(),
        v["lift_to_drag"].as_f64().unwrap(),
    );
    // (serde_json's parser may round the last digit.)
    assert!(
        (ld - cl / cd).abs() <= 4e-16 * ld.abs(),
        "{ld} vs {}",
        cl / cd
    );
}

#[test]
fn mission_refuses_a_changed_spec_unless_fresh() {
    let root = scratch("mission");
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("campaigns/lunar-return.toml");
    let text = fs::read_to_string(&base).unwrap();
    let spec = root.join("m.toml");
    fs::write(&spec, &text).unwrap();
    let out = root.join("out");
    let run = |extra: &[&str]| {
        let mut a = vec![
            "mission",
            s(&spec),
            "--output",
            s(&out),
            "--quiet",
            "--no-plots",
        ];
        a.extend_from_slice(extra);
        code_and_err(&a)
    };
    let (code, err) = run(&[]);
    assert!(matches!(code, Some(0) | Some(3)), "{err}");
    let first = code;
    assert!(out.join("mission.json").is_file());
    // The same spec again (comments changed): accepted, same outcome.
    fs::write(&spec, format!("# a comment\n{text}")).unwrap();
    assert_eq!(run(&[]).0, first);
    // A changed value: refused, nothing overwritten; --fresh starts over.
    let before = fs::read(out.join("mission/summary.parquet")).unwrap();
    let changed = text.replacen("count = 25", "count = 26", 1);
    assert_ne!(changed, text, "the spec has a sweep count");
    fs::write(&spec, &changed).unwrap();
    let (code, err) = run(&[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("different spec") && err.contains("--fresh"),
        "{err}"
    );
    assert_eq!(
        fs::read(out.join("mission/summary.parquet")).unwrap(),
        before
    );
    let (code, err) = run(&["--fresh"]);
    assert!(matches!(code, Some(0) | Some(3)), "{err}");
    assert_ne!(
        fs::read(out.join("mission/summary.parquet")).unwrap(),
        before
    );
    // plot draws only from files that verify.
    let p = out.join("mission/summary.parquet");
    let mut b = fs::read(&p).unwrap();
    let mid = b.len() / 2;
    b[mid] ^= 0xff;
    fs::write(&p, b).unwrap();
    let (code, err) = code_and_err(&["plot", s(&out)]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("mission/summary.parquet"), "{err}");
}

#[test]
fn a_bad_horizons_table_is_bad_input_for_mission() {
    let root = scratch("horizons");
    let table = root.join("moon.txt");
    fs::write(&table, "no $$SOE marker here\n").unwrap();
    for (file, expect) in [
        (root.join("missing.txt"), "missing.txt"),
        (table.clone(), "moon.txt"),
    ] {
        let spec = root.join("mission.toml");
        fs::write(
            &spec,
            format!(
                "name = \"horizons\"\n[ephemeris]\nsource = \"horizons\"\nfile = \"{}\"\n[sweep]\n",
                s(&file)
            ),
        )
        .unwrap();
        let (code, err) = code_and_err(&[
            "mission",
            s(&spec),
            "--output",
            s(&root.join("out")),
            "--no-plots",
        ]);
        assert_eq!(code, Some(2), "{err}");
        assert!(err.contains("reading the Horizons table"), "{err}");
        assert!(err.contains(expect), "{err}");
    }
}

#[test]
fn a_mission_spec_given_to_validate_names_the_mission_command() {
    let mission = Path::new(env!("CARGO_MANIFEST_DIR")).join("campaigns/lunar-return.toml");
    let (code, err) = code_and_err(&["validate", s(&mission)]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("this is a mission spec"), "{err}");
    assert!(err.contains("use `reentry mission"), "{err}");
}

/// `reentry case --trajectory FILE` writes the case's time history as a trajectories table:
/// every `--trajectory-interval-s` of flight time from 0, the deploys, and the splashdown the
/// row reports; bad paths and flags given alone are bad input (exit 2), before any flight.
#[test]
fn a_case_writes_its_time_history() {
    let dir = scratch("case-trajectory");
    let file = dir.join("history.parquet");
    let v = case_json(&[
        "--heading-deg",
        "70",
        "--latitude-deg",
        "-40",
        "--trajectory",
        s(&file),
        "--trajectory-interval-s",
        "5",
    ]);
    let t = reentry::store::columns::Table::read(&file).unwrap();
    let times = t.f64s("time_s").unwrap();
    let lats = t.f64s("latitude_deg").unwrap();
    let q = t.f64s("dynamic_pressure_pa").unwrap();
    let splash = v["splash_time_s"].as_f64().unwrap();
    let last = times.last().unwrap().unwrap();
    assert!((last - splash).abs() < 1e-9, "{last} {splash}");
    assert!(
        (lats.last().unwrap().unwrap() - v["splash_latitude_deg"].as_f64().unwrap()).abs() < 1e-12
    );
    let grid = times
        .iter()
        .flatten()
        .filter(|t| (*t / 5.0).fract().abs() < 1e-12)
        .count();
    assert_eq!(grid, (splash / 5.0).floor() as usize + 1);
    assert_eq!(
        times.len(),
        grid + 3,
        "the grid, two deploys and the splashdown"
    );
    assert!(q.iter().flatten().all(|x| *x >= 0.0));
    for bad in [
        vec!["--trajectory", "/nonexistent-dir/h.parquet"],
        vec!["--trajectory", s(&dir)],
        vec!["--trajectory-interval-s", "2"],
        vec!["--trajectory", s(&file), "--trajectory-interval-s", "0"],
        vec!["--trajectory", s(&file), "--trajectory-interval-s", "1e-9"],
        vec!["--case-id", "3"],
    ] {
        let mut args = vec![
            "case",
            "--vehicle",
            "truncated-sphere",
            "--alpha-deg",
            "-3.52",
            "--gamma-deg",
            "-6.13",
        ];
        args.extend_from_slice(&bad);
        let (code, err) = code_and_err(&args);
        assert_eq!(code, Some(2), "{bad:?}: {err}");
    }
    let (code, err) = code_and_err(&["case", "--from", s(&dir), "--case-id", "0"]);
    assert_eq!(code, Some(2), "{err}");
}

/// `reentry case` takes every dispersion a campaign draws, applied as the campaign applies it:
/// a 5 % lift dispersion flies the vehicle whose C_L is 1.05 times the nominal, a flight-path
/// dispersion the entry at the summed angle (each sum computed here, so the two flights are
/// the same numbers and the results must be identical).
#[test]
fn case_takes_the_dispersions_and_applies_them_as_campaigns_do() {
    let vehicle = |cl: f64| {
        vec![
            "--vehicle".to_string(),
            "custom".into(),
            "--cd".into(),
            "1.2".into(),
            "--cl".into(),
            format!("{cl:?}"),
            "--area-m2".into(),
            "19.6".into(),
            "--nose-radius-m".into(),
            "5".into(),
            "--alpha-deg".into(),
            "0".into(),
            "--heading-deg".into(),
            "37".into(),
            "--latitude-deg".into(),
            "20".into(),
            "--bank-deg".into(),
            "60".into(),
        ]
    };
    let fly = |mut args: Vec<String>, extra: &[&str]| {
        args.extend(extra.iter().map(|s| s.to_string()));
        args.insert(0, "case".into());
        args.push("--json".into());
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = reentry(&args);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        serde_json::from_slice::<Value>(&o.stdout).unwrap()
    };
    let same = |a: &Value, b: &Value| {
        for k in [
            "g_max_entry",
            "heat_load_j_cm2",
            "splash_latitude_deg",
            "splash_longitude_deg",
        ] {
            assert!(a[k].is_f64(), "{k}: {}", a[k]);
            assert_eq!(a[k], b[k], "{k}");
        }
    };
    let dispersed = fly(vehicle(0.3), &["--gamma-deg", "-6.5", "--d-cl-pct", "5"]);
    let scaled = fly(vehicle(0.3 * (1.0 + 5.0 / 100.0)), &["--gamma-deg", "-6.5"]);
    same(&dispersed, &scaled);
    let nominal = fly(vehicle(0.3), &["--gamma-deg", "-6.5"]);
    assert_ne!(
        nominal["splash_longitude_deg"],
        dispersed["splash_longitude_deg"]
    );
    let gamma = format!("{:?}", -6.4 + -0.1);
    let by_d = fly(
        vehicle(0.3),
        &["--gamma-deg", "-6.4", "--d-gamma-deg", "-0.1"],
    );
    let summed = fly(vehicle(0.3), &["--gamma-deg", &gamma]);
    same(&by_d, &summed);
    // Refused at the edge with the flag's own name and range.
    let (code, err) = code_and_err(&[
        "case",
        "--vehicle",
        "truncated-sphere",
        "--alpha-deg",
        "-3.5",
        "--gamma-deg",
        "-6.1",
        "--d-cd-pct",
        "-100",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--d-cd-pct -100: must be in (-100,"), "{err}");
    // A draw whose sum with the design value is not a number is refused, as the spec refuses it
    // (the row would hold an infinite heading).
    let (code, err) = code_and_err(&[
        "case",
        "--vehicle",
        "truncated-sphere",
        "--alpha-deg",
        "-3.5",
        "--gamma-deg",
        "-6.1",
        "--heading-deg",
        "1e308",
        "--d-heading-deg",
        "1e308",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("--d-heading-deg 1e308: the flown heading inf must be a finite number"),
        "{err}"
    );
    let (code, err) = code_and_err(&[
        "case",
        "--vehicle",
        "truncated-sphere",
        "--alpha-deg",
        "-3.5",
        "--gamma-deg",
        "-6.1",
        "--density-perturbation",
        "0.1,0.2",
    ]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("2 values given, the profile has 76 nodes"),
        "{err}"
    );
}
