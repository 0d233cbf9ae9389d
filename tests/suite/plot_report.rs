//! `reentry report` and `reentry plot` on real and hand-built campaigns.
//!
//! - A hand-built `cases` table (two parts, values chosen here) checks every report field
//!   against numbers worked out by hand: counts, the g limit read from the stored spec, the
//!   best survivable case and its tie rule, the ranking, the TPS mean.
//! - The shipped paper campaign is run and its vehicle ranking checked against the paper's
//!   (truncated sphere < 60° cone < 45° cone, Section VI.B), with 1600 cases per vehicle
//!   (the paper's "1600 potential combinations of α and γ").
//! - The figures of the paper campaign and of the dispersed smoke campaign are written,
//!   non-empty, well-formed PNG (signature, chunk CRCs, IHDR size) or SVG of the size drawn.
//!
//! The ignored test `report_agrees_with_duckdb` (run by scripts/test.sh with `--ignored`)
//! checks the report's JSON against DuckDB queries over the same tables and fully decodes
//! every PNG, with `tests/python/check_report.py`.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use reentry::campaign::row::{CaseInputs, CaseRow, DENSITY_PROFILE_NODES};
use reentry::campaign::shard::Shard;
use reentry::campaign::spec::parse_spec;
use reentry::kernel::{CaseResult, Status};
use reentry::store::parquet::{write_cases_part, CasesWriterOptions};
use reentry::store::run::CampaignWriter;
use serde_json::Value;

fn reentry(args: &[&str]) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_reentry"))
        .args(args)
        .output()
        .expect("runs the reentry binary");
    assert!(
        out.status.success(),
        "reentry {args:?} failed ({:?}):\n{}\n{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn scratch(name: &str) -> PathBuf {
    crate::common::scratch("plot_report", name)
}

/// Runs a shipped spec into `out`; returns the summary printed.
fn run_campaign(spec: &str, out: &Path) -> String {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join(spec);
    let o = reentry(&[
        "run",
        spec.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    String::from_utf8(o.stdout).unwrap()
}

fn report_json(dir: &Path) -> Value {
    let out = reentry(&["report", dir.to_str().unwrap(), "--json"]);
    serde_json::from_slice(&out.stdout).expect("report --json prints JSON")
}

// ---------------------------------------------------------------------------------------
// A hand-built table

const SPEC: &str = r#"
name = "hand-built"
seed = 1
vehicles = ["truncated-sphere", "sphere-cone-60", "sphere-cone-45"]
[design]
kind = "grid"
[factors]
alpha_deg = [-4.0, -3.0]
gamma_deg = [-6.5, -6.0]
[limits]
g_limit = 8.0
[output]
batch_size = 6
"#;

/// One row: vehicle index, status, g_max_entry, tps, with the other results derived.
fn row(
    case_id: u64,
    vehicle: u16,
    alpha: f64,
    gamma: f64,
    status: Status,
    g: f64,
    tps: f64,
) -> CaseRow {
    let landed = status == Status::Landed;
    CaseRow {
        input: CaseInputs {
            case_id,
            vehicle_index: vehicle,
            design_index: case_id % 4,
            alpha_deg: alpha,
            gamma_deg: gamma,
            bank_deg: 0.0,
            entry_altitude_m: 120_000.0,
            entry_velocity_m_s: 11_000.0,
            entry_gamma_deg: gamma,
            entry_heading_deg: 0.0,
            entry_latitude_deg: 0.0,
            entry_longitude_deg: 0.0,
            mass_kg: 9229.57,
            c_d: 1.8,
            c_l: 0.1,
            ballistic_coefficient_kg_m2: 280.0,
            dispersions: reentry::campaign::dispersion::NONE,
            density_perturbation: [0.0; DENSITY_PROFILE_NODES],
            guidance_law: Default::default(),
            target_downrange_km: None,
            target_crossrange_km: None,
        },
        result: CaseResult {
            status,
            message: (!landed).then(|| "not landed".into()),
            g_max_entry: g,
            g_max: g,
            // The limit of the stored spec is 8 g.
            survivable: landed && g < 8.0,
            peak_heat_rate_w_cm2: 100.0 + case_id as f64,
            heat_load_j_cm2: 1000.0 * tps,
            tps_fraction_pct: tps,
            g_max_entry_time_s: 100.0,
            peak_heat_rate_time_s: 80.0,
            drogue_time_s: landed.then_some(400.0),
            drogue_altitude_m: landed.then_some(20_000.0),
            main_time_s: landed.then_some(450.0),
            main_altitude_m: landed.then_some(15_000.0),
            splash_time_s: landed.then_some(1800.0),
            splash_latitude_deg: landed.then_some(0.0),
            splash_longitude_deg: landed.then_some(20.0),
            splash_speed_m_s: landed.then_some(8.0),
            downrange_km: landed.then_some(2200.0),
            final_time_s: if landed { 1800.0 } else { 700.0 },
            steps: 800,
            rhs_evals: 5000,
            peak_convective_w_cm2: 100.0 + case_id as f64,
            peak_radiative_w_cm2: 0.0,
            heat_load_convective_j_cm2: 1000.0 * tps,
            heat_load_radiative_j_cm2: 0.0,
            heating_extrapolated: false,
            skip_apogee_km: None,
            q_max_pa: 30_000.0,
            q_max_time_s: 90.0,
            mach_drogue: landed.then_some(0.7),
            q_drogue_pa: landed.then_some(4_000.0),
            drogue_in_envelope: None,
        },
        guidance: None,
    }
}

#[test]
fn report_of_a_hand_built_table() {
    let dir = scratch("hand-built");
    let cases = dir.join("cases");
    fs::create_dir_all(&cases).unwrap();
    let vehicle_names: Vec<String> = ["truncated-sphere", "sphere-cone-60", "sphere-cone-45"]
        .map(String::from)
        .to_vec();
    use Status::*;
    // truncated-sphere (0): survivable 12.0 (case 3) and 12.0 (case 1): tie, case 1 wins;
    // 8.5 g landed is over the 8 g limit; one skip-out.
    // sphere-cone-60 (1): survivable 15.0 and 17.0; one over the limit at exactly 8.0 g
    // (>= counts); one time limit.
    // sphere-cone-45 (2): nothing survivable: over the limit, skip-out, failed, over.
    let first = vec![
        row(0, 0, -4.0, -6.5, Landed, 8.5, 10.0),
        row(1, 0, -4.0, -6.0, Landed, 6.0, 12.0),
        row(2, 0, -3.0, -6.5, SkipOut, 3.0, 9.0),
        row(3, 0, -3.0, -6.0, Landed, 7.0, 12.0),
        row(4, 1, -4.0, -6.5, Landed, 8.0, 14.0),
        row(5, 1, -4.0, -6.0, Landed, 7.5, 17.0),
    ];
    let second = vec![
        row(6, 1, -3.0, -6.5, Landed, 7.9, 15.0),
        row(7, 1, -3.0, -6.0, TimeLimit, 2.0, 11.0),
        row(8, 2, -4.0, -6.5, Landed, 9.0, 20.0),
        row(9, 2, -4.0, -6.0, SkipOut, 4.0, 18.0),
        row(10, 2, -3.0, -6.5, Failed, 0.0, 0.0),
        row(11, 2, -3.0, -6.0, Landed, 8.1, 19.0),
    ];
    // Stored through the store's writer, as a run would (identity, parts, journal).
    let spec = parse_spec(SPEC, Path::new("hand-built.toml")).unwrap();
    let writer = CampaignWriter::open(&dir, &spec, Shard::WHOLE, &mut Vec::new()).unwrap();
    writer.write_batch(0, &first, &[]).unwrap();
    writer.write_batch(1, &second, &[]).unwrap();
    drop(writer);
    // A writer's hidden temporary file is not part of the table.
    fs::write(
        cases.join(".batch-00000002.parquet.tmp-1-2"),
        b"half a file",
    )
    .unwrap();

    let r = report_json(&dir);
    assert_eq!(r["campaign"], "hand-built");
    assert_eq!(r["g_limit"], 8.0);
    assert_eq!(r["design"], "grid");
    assert_eq!(r["parts"], 2);
    assert_eq!(r["rows"], 12);
    assert_eq!(r["expected_rows"], 12);
    assert_eq!(r["complete"], true);
    let v = r["vehicles"].as_array().unwrap();
    let names: Vec<&str> = v.iter().map(|v| v["vehicle"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        ["truncated-sphere", "sphere-cone-60", "sphere-cone-45"]
    );

    let ts = &v[0];
    assert_eq!(ts["cases"], 4);
    assert_eq!(ts["status_counts"]["landed"], 3);
    assert_eq!(ts["status_counts"]["skip_out"], 1);
    assert_eq!(ts["survivable"], 2);
    assert_eq!(ts["over_g_limit"], 1);
    assert_eq!(
        ts["best"]["case_id"], 1,
        "a TPS tie goes to the lower case_id"
    );
    assert_eq!(ts["best"]["tps_fraction_pct"], 12.0);
    assert_eq!(ts["best"]["heat_load_j_cm2"], 12_000.0);
    assert_eq!(ts["best"]["peak_heat_rate_w_cm2"], 101.0);
    assert_eq!(ts["best"]["g_max_entry"], 6.0);
    assert_eq!(ts["best"]["alpha_deg"], -4.0);
    assert_eq!(ts["best"]["gamma_deg"], -6.0);
    assert_eq!(ts["survivable_tps_mean_pct"], 12.0);
    // Not the paper's study (its criterion is 9 g, this spec's 8 g): no case is offered as
    // the flown entry's.
    assert_eq!(ts["nearest_to_paper_flown_case"], Value::Null);

    let c60 = &v[1];
    assert_eq!(c60["cases"], 4);
    assert_eq!(c60["status_counts"]["time_limit"], 1);
    assert_eq!(c60["survivable"], 2);
    assert_eq!(c60["over_g_limit"], 1, "8.0 g is at the 8 g limit: over");
    assert_eq!(c60["best"]["case_id"], 6);
    assert_eq!(c60["survivable_tps_mean_pct"], 16.0);
    assert_eq!(c60["survivable_tps_max_pct"], 17.0);

    let c45 = &v[2];
    assert_eq!(c45["survivable"], 0);
    assert_eq!(c45["status_counts"]["failed"], 1);
    assert_eq!(c45["over_g_limit"], 2);
    assert_eq!(c45["best"], Value::Null);

    let ranking: Vec<&str> = r["ranking"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["vehicle"].as_str().unwrap())
        .collect();
    assert_eq!(ranking, ["truncated-sphere", "sphere-cone-60"]);
    assert_eq!(r["no_survivable_case"][0], "sphere-cone-45");
    assert_eq!(r["paper_study"]["kind"], "other");
    assert!(
        r["paper_study"]["reason"]
            .as_str()
            .unwrap()
            .contains("its g limit is 8 g; the paper's criterion is 9 g"),
        "{}",
        r["paper_study"]
    );
    assert_eq!(r["paper"], Value::Null);
    assert_eq!(r["ours"], Value::Null);

    // Text output says the same.
    let text = String::from_utf8(reentry(&["report", dir.to_str().unwrap()]).stdout).unwrap();
    assert!(text.contains("12 rows in 2 parts"), "{text}");
    assert!(
        text.contains("truncated-sphere (12.00 %) < sphere-cone-60 (15.00 %)"),
        "{text}"
    );

    // Figures of the hand-built table render too (one time-limit and one failed case).
    let figs = dir.join("figs");
    reentry(&[
        "plot",
        dir.to_str().unwrap(),
        "--out",
        figs.to_str().unwrap(),
    ]);
    check_png(&figs.join("tps-map-truncated-sphere.png"), 1200, 900);

    // A part of another campaign in place of batch 1: the directory is no longer complete,
    // so report and plot refuse it (exit 2), and with --allow-incomplete summarise batch 0.
    let other = CasesWriterOptions {
        density_profile: false,
        metadata: vec![("reentry.spec_hash".into(), "other".into())],
    };
    write_cases_part(
        &cases,
        "batch-00000001.parquet",
        &second,
        &vehicle_names,
        &other,
    )
    .unwrap();
    for cmd in ["report", "plot"] {
        let out = Command::new(env!("CARGO_BIN_EXE_reentry"))
            .args([cmd, dir.to_str().unwrap()])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{cmd}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("is not a complete campaign"), "{err}");
    }
    let r = serde_json::from_slice::<Value>(
        &reentry(&[
            "report",
            dir.to_str().unwrap(),
            "--json",
            "--allow-incomplete",
        ])
        .stdout,
    )
    .unwrap();
    assert_eq!(r["rows"], 6);
    assert_eq!(r["complete"], false);
    assert!(
        r["missing"].as_str().unwrap().contains("6 of 12 cases"),
        "{r}"
    );
}

#[test]
fn report_and_plot_refuse_what_is_not_a_campaign() {
    let dir = scratch("empty");
    for cmd in ["report", "plot"] {
        let out = Command::new(env!("CARGO_BIN_EXE_reentry"))
            .args([cmd, dir.to_str().unwrap()])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{cmd}: as `status` says of it");
        assert!(String::from_utf8_lossy(&out.stderr).contains("has no campaign.json"));
        let out = Command::new(env!("CARGO_BIN_EXE_reentry"))
            .args([cmd, dir.join("missing").to_str().unwrap()])
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(2),
            "{cmd}: not a directory is a usage error"
        );
    }
}

// ---------------------------------------------------------------------------------------
// The shipped paper campaign

#[test]
fn paper_campaign_ranks_the_vehicles_as_the_paper_does() {
    let dir = scratch("paper");
    let summary = run_campaign("campaigns/paper-figs-8-10.toml", &dir);
    // An unguided campaign's summary has no miss statistics.
    assert!(!summary.contains("miss"), "{summary}");
    let r = report_json(&dir);
    assert_eq!(r["complete"], true);
    for v in r["vehicles"].as_array().unwrap() {
        // "A Monte Carlo simulation tested 1600 potential combinations of α and γ".
        assert_eq!(v["cases"], 1600, "{}", v["vehicle"]);
        let c = &v["status_counts"];
        let sum: u64 = ["landed", "skip_out", "time_limit", "failed"]
            .iter()
            .map(|k| c[k].as_u64().unwrap())
            .sum();
        assert_eq!(sum, 1600);
        assert!(v["survivable"].as_u64().unwrap() > 0);
        // The grid's corners: both ends of the corridor lie inside it, so some cases are
        // over the limit and some skip out.
        assert!(v["over_g_limit"].as_u64().unwrap() > 0);
        assert!(c["skip_out"].as_u64().unwrap() > 0);
    }
    // Section VI.B: "The truncated sphere has the best result"; Figs. 8-10 order the
    // others 60° cone then 45° cone.
    let ranking: Vec<&str> = r["ranking"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["vehicle"].as_str().unwrap())
        .collect();
    assert_eq!(
        ranking,
        ["truncated-sphere", "sphere-cone-60", "sphere-cone-45"]
    );
    assert_eq!(r["ours"]["ranking_matches_paper"], true);
    // The paper's own study, no variation; the case nearest its flown entry is the grid's
    // node α −10 + 25 · 10/39 = −3.5897°, γ −7.5 + 27 · 2/39 = −6.1154°, 0.070° and 0.015°
    // away, within half a step (0.128°, 0.026°): it is offered.
    assert_eq!(r["paper_study"]["kind"], "map");
    assert_eq!(r["paper_study"]["variations"], serde_json::json!([]));
    let near = &r["ours"]["nearest_to_paper_flown_case"];
    assert!(
        (near["alpha_deg"].as_f64().unwrap() - (-10.0 + 250.0 / 39.0)).abs() < 1e-9,
        "{near}"
    );
    assert!(
        (near["gamma_deg"].as_f64().unwrap() - (-7.5 + 54.0 / 39.0)).abs() < 1e-9,
        "{near}"
    );

    // Figures: Figs. 8-10, the combined panel and the corridor (a grid without
    // dispersions has no histograms or splashdown ellipses).
    let out = reentry(&["plot", dir.to_str().unwrap()]);
    let figs = dir.join("figures");
    let mut files: Vec<String> = fs::read_dir(&figs)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    files.sort();
    assert_eq!(
        files,
        [
            "corridor.png",
            "tps-map-combined.png",
            "tps-map-sphere-cone-45.png",
            "tps-map-sphere-cone-60.png",
            "tps-map-truncated-sphere.png",
        ]
    );
    for f in &files {
        let (w, h) = if f == "tps-map-combined.png" {
            (190 + 3 * 640, 860)
        } else {
            (1200, 900)
        };
        check_png(&figs.join(f), w, h);
    }
    let printed = String::from_utf8_lossy(&out.stdout);
    assert!(printed.contains("figures     5"));
    for n in [8, 9, 10] {
        assert!(
            printed.contains(&format!("Fig. {n}, reproduced")),
            "{printed}"
        );
    }
}

#[test]
fn dispersed_campaign_figures_png_and_svg() {
    let dir = scratch("smoke");
    run_campaign("campaigns/smoke.toml", &dir);
    // Smoke samples α and γ and disperses every case: not the paper's study, so neither its
    // report nor its maps are set beside the paper.
    let r = report_json(&dir);
    assert_eq!(r["paper_study"]["kind"], "other");
    assert_eq!((&r["paper"], &r["ours"]), (&Value::Null, &Value::Null));
    let expected = [
        ("tps-map-sphere-cone-45", 1200, 900),
        ("tps-map-sphere-cone-60", 1200, 900),
        ("tps-map-truncated-sphere", 1200, 900),
        ("tps-map-combined", 190 + 3 * 640, 860),
        ("corridor", 1200, 900),
        ("hist-heat-load", 1200, 920),
        // Its legend (three vehicles, the over-limit bars, the limit line) takes two rows.
        ("hist-g-max-entry", 1200, 920 + 12),
        ("hist-tps", 1200, 920),
        // 800 pixels and a legend of one row (32) with its padding (4).
        ("splash", 1200, 836),
    ];
    let png = dir.join("png");
    let printed = reentry(&[
        "plot",
        dir.to_str().unwrap(),
        "--out",
        png.to_str().unwrap(),
    ])
    .stdout;
    let printed = String::from_utf8(printed).unwrap();
    assert!(!printed.contains("Fig."), "{printed}");
    let svg = dir.join("svg");
    reentry(&[
        "plot",
        dir.to_str().unwrap(),
        "--out",
        svg.to_str().unwrap(),
        "--format",
        "svg",
    ]);
    assert_eq!(fs::read_dir(&png).unwrap().count(), expected.len());
    assert_eq!(fs::read_dir(&svg).unwrap().count(), expected.len());
    for (stem, w, h) in expected {
        check_png(&png.join(format!("{stem}.png")), w, h);
        check_svg(&svg.join(format!("{stem}.svg")), w, h);
        let texts = svg_texts(&svg.join(format!("{stem}.svg")));
        assert!(!texts.iter().any(|t| t.text.contains("Fig.")), "{stem}");
    }
    // Every design point flown once: no dispersion ellipse, and the figure says why.
    let splash = svg_texts(&svg.join("splash.svg"));
    assert!(
        splash.iter().any(|t| t.text.contains("so none is drawn")),
        "{splash:?}"
    );
    assert!(!splash.iter().any(|t| t.text.contains("semi-axes")));
}

// ---------------------------------------------------------------------------------------
// File checks

/// CRC-32 (ISO-HDLC, as PNG uses), bit by bit.
fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = 0xFFFF_FFFFu32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// A well-formed PNG of `w`×`h`: signature, every chunk's CRC, IHDR first with the size and
/// 8-bit colour, at least one non-trivial IDAT, IEND last.
fn check_png(path: &Path, w: u32, h: u32) {
    assert_eq!(crc32(b"123456789"), 0xCBF4_3926, "CRC-32 check value");
    let bytes = fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        bytes.len() > 10_000,
        "{}: only {} bytes",
        path.display(),
        bytes.len()
    );
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
    let mut at = 8;
    let mut types = Vec::new();
    let mut idat = 0usize;
    while at < bytes.len() {
        let len = u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
        let kind = &bytes[at + 4..at + 8];
        let data = &bytes[at + 8..at + 8 + len];
        let crc = u32::from_be_bytes(bytes[at + 8 + len..at + 12 + len].try_into().unwrap());
        assert_eq!(
            crc32(&bytes[at + 4..at + 8 + len]),
            crc,
            "{}: chunk CRC",
            path.display()
        );
        if kind == b"IHDR" {
            assert_eq!(
                u32::from_be_bytes(data[0..4].try_into().unwrap()),
                w,
                "{}",
                path.display()
            );
            assert_eq!(
                u32::from_be_bytes(data[4..8].try_into().unwrap()),
                h,
                "{}",
                path.display()
            );
            assert_eq!(data[8], 8, "bit depth");
        }
        if kind == b"IDAT" {
            idat += len;
        }
        types.push(String::from_utf8_lossy(kind).into_owned());
        at += 12 + len;
    }
    assert_eq!(at, bytes.len(), "{}: trailing bytes", path.display());
    assert_eq!(types.first().map(String::as_str), Some("IHDR"));
    assert_eq!(types.last().map(String::as_str), Some("IEND"));
    assert!(
        idat > 5_000,
        "{}: {idat} bytes of image data",
        path.display()
    );
}

/// An SVG document of `w`×`h` with text drawn in it.
fn check_svg(path: &Path, w: u32, h: u32) {
    let text = fs::read_to_string(path).unwrap();
    assert!(
        text.starts_with(&format!(
            r#"<svg width="{w}" height="{h}" viewBox="0 0 {w} {h}""#
        )),
        "{}: {}",
        path.display(),
        &text[..text.len().min(120)]
    );
    assert!(text.trim_end().ends_with("</svg>"));
    assert_eq!(text.matches("<svg").count(), 1);
    assert_eq!(
        text.matches("<text").count(),
        text.matches("</text>").count()
    );
    assert!(
        text.matches("<text").count() > 10,
        "{}: axis labels",
        path.display()
    );
}

// ---------------------------------------------------------------------------------------
// Against DuckDB

#[test]
#[ignore = "needs REENTRY_PYTHON with duckdb (scripts/test.sh provides it)"]
fn report_agrees_with_duckdb() {
    let python = std::env::var("REENTRY_PYTHON")
        .expect("REENTRY_PYTHON must name a Python with duckdb, pandas, pyarrow");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/check_report.py");
    for (name, spec) in [
        ("duckdb-paper", "campaigns/paper-figs-8-10.toml"),
        ("duckdb-smoke", "campaigns/smoke.toml"),
    ] {
        let dir = scratch(name);
        run_campaign(spec, &dir);
        let report = reentry(&["report", dir.to_str().unwrap(), "--json"]).stdout;
        let report_path = dir.join("report.json");
        fs::write(&report_path, report).unwrap();
        reentry(&["plot", dir.to_str().unwrap()]);
        let check = Command::new(&python)
            .arg(&script)
            .arg(&dir)
            .arg(&report_path)
            .arg(dir.join("figures"))
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&check.stdout);
        println!("{name}:\n{text}");
        assert!(
            check.status.success(),
            "{text}\n{}",
            String::from_utf8_lossy(&check.stderr)
        );
        assert!(text.contains(" passed, 0 failed"));
    }
}

/// A vehicle may be called like a figure: its map and the combined panel are both written,
/// and nothing lands outside the figure directory.
#[test]
fn a_vehicle_named_like_a_figure_overwrites_nothing() {
    let dir = scratch("named-combined");
    let spec = dir.join("spec.toml");
    fs::write(
        &spec,
        r#"
name = "named-combined"
seed = 1
vehicles = ["combined", "sphere-cone-45"]
[[vehicle]]
name = "combined"
base = "truncated-sphere"
[design]
kind = "grid"
[factors]
alpha_deg = [-4.0, -2.0]
gamma_deg = [-6.5, -6.0]
"#,
    )
    .unwrap();
    let out = dir.join("out");
    reentry(&[
        "run",
        spec.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let figs = dir.join("figs");
    let o = reentry(&[
        "plot",
        out.to_str().unwrap(),
        "--out",
        figs.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&o.stdout);
    let mut names: Vec<String> = fs::read_dir(&figs)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "corridor.png",
            "tps-map-combined-vehicle.png",
            "tps-map-combined.png",
            "tps-map-sphere-cone-45.png"
        ],
        "{text}"
    );
    // The vehicle's own map is a single map; the combined panel holds both vehicles' maps
    // side by side, so it is the wider of the two files (not one overwriting the other).
    check_png(&figs.join("tps-map-combined-vehicle.png"), 1200, 900);
    let width = |p: &Path| {
        let b = fs::read(p).unwrap();
        u32::from_be_bytes([b[16], b[17], b[18], b[19]])
    };
    assert!(width(&figs.join("tps-map-combined.png")) > 1200);
}

// ---------------------------------------------------------------------------------------
// The paper's study, and what is not

/// The hand-built grid again, at the paper's 9 g: the paper's α–γ study by its rule, on a
/// grid too coarse to hold a case near the flown entry.
const COARSE_PAPER_SPEC: &str = r#"
name = "coarse-paper"
seed = 1
vehicles = ["truncated-sphere", "sphere-cone-60", "sphere-cone-45"]
[design]
kind = "grid"
[factors]
alpha_deg = [-4.0, -3.0]
gamma_deg = [-6.5, -6.0]
[output]
batch_size = 12
"#;

#[test]
fn a_grid_far_from_the_flown_entry_offers_no_nearest_case() {
    let dir = scratch("coarse-paper");
    let spec = parse_spec(COARSE_PAPER_SPEC, Path::new("coarse-paper.toml")).unwrap();
    use Status::*;
    let rows: Vec<CaseRow> = (0..12u64)
        .map(|id| {
            let (a, g) = (
                [-4.0, -4.0, -3.0, -3.0][id as usize % 4],
                [-6.5, -6.0][id as usize % 2],
            );
            row(id, (id / 4) as u16, a, g, Landed, 7.0, 12.0 + id as f64)
        })
        .collect();
    let writer = CampaignWriter::open(&dir, &spec, Shard::WHOLE, &mut Vec::new()).unwrap();
    writer.write_batch(0, &rows, &[]).unwrap();
    drop(writer);
    let r = report_json(&dir);
    assert_eq!(r["paper_study"]["kind"], "map", "{}", r["paper_study"]);
    assert_eq!(r["paper_study"]["variations"], serde_json::json!([]));
    // The grid's nearest node to (−3.52, −6.13) is (−4, −6.0): 0.48° and 0.13° away, more
    // than half a step of the paper's grid (10/78 = 0.128° in α, 2/78 = 0.0256° in γ).
    assert_eq!(r["ours"]["nearest_to_paper_flown_case"], Value::Null);
    let off = &r["ours"]["nearest_offset"];
    assert!(
        (off["alpha_deg"].as_f64().unwrap() - 0.48).abs() < 1e-12,
        "{off}"
    );
    assert!(
        (off["gamma_deg"].as_f64().unwrap() - 0.13).abs() < 1e-12,
        "{off}"
    );
    for v in r["vehicles"].as_array().unwrap() {
        assert_eq!(
            v["nearest_to_paper_flown_case"],
            Value::Null,
            "{}",
            v["vehicle"]
        );
    }
    let text = String::from_utf8(reentry(&["report", dir.to_str().unwrap()]).stdout).unwrap();
    assert!(
        text.contains("the paper beside ours (the paper's study)"),
        "{text}"
    );
    assert!(text.contains("no case near it"), "{text}");
    assert!(!text.contains("nearest case"), "{text}");
}

/// One row of a guided case to `target_km` along the track: splashdown at (lat, lon), miss
/// (across, along) km.
fn guided_row(case_id: u64, target_km: f64, splash: (f64, f64), miss: (f64, f64)) -> CaseRow {
    use reentry::guidance::{GuidanceLaw, GuidanceStatus, Outcome};
    let mut r = row(case_id, 0, -20.0, -6.13, Status::Landed, 6.5, 13.0);
    r.input.guidance_law = GuidanceLaw::PredictorCorrector;
    r.input.target_downrange_km = Some(target_km);
    r.input.target_crossrange_km = Some(0.0);
    r.result.survivable = true;
    r.result.splash_latitude_deg = Some(splash.0);
    r.result.splash_longitude_deg = Some(splash.1);
    r.guidance = Some(Outcome {
        target_latitude_deg: 0.0,
        target_longitude_deg: target_km / 111.319_490_8,
        miss_km: Some(miss.0.hypot(miss.1)),
        miss_downrange_km: Some(miss.1),
        miss_crossrange_km: Some(miss.0),
        bank_reversals: 3,
        guidance_status: GuidanceStatus::Converged,
        guidance_predictions: 100,
        limited_load_s: 0.0,
        limited_heat_rate_s: 0.0,
        limited_dynamic_pressure_s: 0.0,
    });
    r
}

const GUIDED_SPEC: &str = r#"
name = "hand-guided"
seed = 1
vehicles = ["truncated-sphere"]
[design]
kind = "latin-hypercube"
samples = 24
[factors]
alpha_deg = -20.0
gamma_deg = -6.13
target_downrange_km = [3000.0, 8000.0]
[guidance]
law = "predictor-corrector"
[dispersions]
cd_pct = { distribution = "normal", sd = 3.0 }
[output]
batch_size = 24
"#;

/// Offsets (Δlon, Δlat) deg of the splashdowns about their group's centre, three times each:
/// mean 0, no correlation; binary fractions, exact in the f32 the figures keep.
const PATTERN: [(f64, f64); 4] = [(0.125, 0.0), (-0.125, 0.0), (0.0, 0.0625), (0.0, -0.0625)];

/// Two groups of 12 guided cases, to 3000 km (splashing about 27° E) and to 8000 km (about
/// 72° E), on the equator; the last case of the second misses by 300 km along the track.
fn hand_guided(dir: &Path) {
    let spec = parse_spec(GUIDED_SPEC, Path::new("hand-guided.toml")).unwrap();
    let rows: Vec<CaseRow> = (0..24u64)
        .map(|id| {
            let (target, lon) = if id < 12 {
                (3000.0, 27.0)
            } else {
                (8000.0, 72.0)
            };
            let (d, e) = PATTERN[id as usize % 4];
            let miss = if id == 23 {
                (0.0, 300.0)
            } else {
                (5.0 * d, 5.0 * e)
            };
            guided_row(id, target, (e, lon + d), miss)
        })
        .collect();
    let writer = CampaignWriter::open(dir, &spec, Shard::WHOLE, &mut Vec::new()).unwrap();
    writer.write_batch(0, &rows, &[]).unwrap();
}

#[test]
fn a_guided_campaign_is_not_compared_with_the_paper() {
    let dir = scratch("hand-guided-report");
    hand_guided(&dir);
    let r = report_json(&dir);
    assert_eq!(r["paper_study"]["kind"], "other");
    assert!(
        r["paper_study"]["reason"]
            .as_str()
            .unwrap()
            .contains("guided"),
        "{}",
        r["paper_study"]
    );
    assert_eq!(r["paper"], Value::Null);
    assert_eq!(r["ours"], Value::Null);
    assert_eq!(r["vehicles"][0]["nearest_to_paper_flown_case"], Value::Null);
    let text = String::from_utf8(reentry(&["report", dir.to_str().unwrap()]).stdout).unwrap();
    assert!(!text.contains("the paper beside ours"), "{text}");
    assert!(!text.contains("nearest case"), "{text}");
    assert!(
        text.contains("not compared: not the paper's study (its cases are guided"),
        "{text}"
    );
}

#[test]
fn splash_ellipses_are_per_group_and_the_footprint_is_scaled_to_the_bulk() {
    use reentry::output::plot::{footprint_axis, miss_axes, splash_groups, CampaignData};
    let dir = scratch("hand-guided-figures");
    hand_guided(&dir);
    let data = CampaignData::load(&dir, false).unwrap();
    let splash = splash_groups(&data);
    assert_eq!(splash.note, None);
    assert_eq!(splash.groups.len(), 2, "one per target, not one pooled");
    // By hand, at the equator (cos 0 = 1), k = π/180 · 6378.137 km per degree: each group's
    // mean is its centre, its east variance 6 · (0.125 k)² / 11, north 6 · (0.0625 k)² / 11,
    // no covariance. A pooled fit would centre at 49.5° E, where nothing lands.
    let k = std::f64::consts::PI / 180.0 * 6378.137;
    for (g, lon) in splash.groups.iter().zip([27.0, 72.0]) {
        let e = g.ellipse.expect("12 cases at one design point");
        assert_eq!(e.n, 12);
        assert!(e.mean_latitude_deg.abs() < 1e-12, "{e:?}");
        assert!((e.mean_longitude_deg - lon).abs() < 1e-12, "{e:?}");
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        assert!(
            rel(e.cov_ee, 6.0 * (0.125 * k).powi(2) / 11.0) < 1e-12,
            "{e:?}"
        );
        assert!(
            rel(e.cov_nn, 6.0 * (0.0625 * k).powi(2) / 11.0) < 1e-12,
            "{e:?}"
        );
        assert!(e.cov_en.abs() < 1e-9, "{e:?}");
    }

    // The footprint: larger of |across| and |along| of the 24 misses (5 km per degree of
    // the pattern): eleven of 0.3125 km, twelve of 0.625, one of 300. Nearest-rank quartiles
    // (ranks 6 and 18): 0.3125 and 0.625 km; the fence 0.625 + 3 · 0.3125 = 1.5625 km is
    // below the 5 km circle's 5.5 km floor: the axes reach 5.5 km, past the 95th percentile
    // (rank 23: 0.625 km), and one case lies beyond.
    let a = footprint_axis(&data);
    assert_eq!(a.max, 5.5);
    assert_eq!((a.beyond, a.largest), (1, 300.0));
    // The miss histograms: the 3000 km group's misses are 0.625 (six) and 0.3125 km (six):
    // the fence (1.5625 km) is past 1.05 × the largest, 0.65625 km, which rounds up to 33
    // bins of 0.02 km (the 1-2-5 step above 0.65625 / 40): 0.66 km. The 8000 km group's
    // fence, 1.5625 km, rounds up to 32 bins of 0.05 km: 1.6 km, short of its 300 km case.
    let h = miss_axes(&data);
    assert!((h[0].0.max - 0.66).abs() < 1e-12, "{:?}", h[0]);
    assert_eq!(h[0].0.beyond, 0);
    assert!((h[1].0.max - 1.6).abs() < 1e-12, "{:?}", h[1]);
    assert_eq!(h[1].0.beyond, 1);

    // The figures say so.
    let svg = dir.join("svg");
    reentry(&[
        "plot",
        dir.to_str().unwrap(),
        "--out",
        svg.to_str().unwrap(),
        "--format",
        "svg",
    ]);
    let footprint = svg_texts(&svg.join("footprint.svg"));
    assert!(
        footprint.iter().any(|t| t
            .text
            .contains("1 case beyond the axes, clipped at its edge (largest miss 300.00 km)")),
        "{footprint:?}"
    );
    let splash = svg_texts(&svg.join("splash.svg"));
    assert_eq!(
        splash
            .iter()
            .filter(|t| t.text.contains("n = 12, 1σ semi-axes"))
            .count(),
        2,
        "{splash:?}"
    );
}

/// Eight targets: the footprint's legend names each in a colour of its own, and every line
/// of it lies inside the image.
#[test]
fn eight_groups_get_eight_colours_and_a_legend_that_fits() {
    let dir = scratch("eight-targets");
    let spec = parse_spec(
        &GUIDED_SPEC
            .replace(
                "[3000.0, 8000.0]",
                "[2000.0, 3000.0, 4000.0, 5000.0, 6000.0, 7000.0, 8000.0, 9000.0]",
            )
            .replace("hand-guided", "eight-targets"),
        Path::new("eight-targets.toml"),
    )
    .unwrap();
    let rows: Vec<CaseRow> = (0..24u64)
        .map(|id| {
            let target = 2000.0 + 1000.0 * (id % 8) as f64;
            let (d, e) = PATTERN[id as usize % 4];
            guided_row(id, target, (e, target / 111.3 + d), (5.0 * d, 5.0 * e))
        })
        .collect();
    let writer = CampaignWriter::open(&dir, &spec, Shard::WHOLE, &mut Vec::new()).unwrap();
    writer.write_batch(0, &rows, &[]).unwrap();
    drop(writer);
    let svg = dir.join("svg");
    reentry(&[
        "plot",
        dir.to_str().unwrap(),
        "--out",
        svg.to_str().unwrap(),
        "--format",
        "svg",
    ]);
    let path = svg.join("footprint.svg");
    let text = fs::read_to_string(&path).unwrap();
    let (w, h) = svg_size(&text);
    let legend: Vec<SvgText> = svg_texts(&path)
        .into_iter()
        .filter(|t| t.text.contains("landed; within"))
        .collect();
    assert_eq!(legend.len(), 8, "{legend:?}");
    for t in &legend {
        assert!(
            t.x >= 0.0 && t.x < w && t.y - t.size >= 0.0 && t.y + t.size <= h,
            "legend line outside the {w}×{h} image: {t:?}"
        );
    }
    // The legend's markers (radius 7; the cases are drawn at 3): eight distinct colours.
    let mut fills: Vec<String> = text
        .split("<circle")
        .skip(1)
        .filter(|c| attr(c, "r") == Some(7.0))
        .filter_map(|c| c.split("fill=\"").nth(1).map(|f| f[..7].to_string()))
        .collect();
    let n = fills.len();
    fills.sort();
    fills.dedup();
    assert_eq!((n, fills.len()), (8, 8), "{fills:?}");
}

#[derive(Debug)]
struct SvgText {
    x: f64,
    y: f64,
    size: f64,
    text: String,
}

fn attr(element: &str, name: &str) -> Option<f64> {
    let at = element.find(&format!(" {name}=\""))? + name.len() + 3;
    element[at..].split('"').next()?.parse().ok()
}

fn svg_size(text: &str) -> (f64, f64) {
    let head = &text[..text.find('>').unwrap()];
    (attr(head, "width").unwrap(), attr(head, "height").unwrap())
}

/// The text elements of an SVG as plotters writes them (attributes, then the text on lines of
/// its own, then `</text>`).
fn svg_texts(path: &Path) -> Vec<SvgText> {
    let text = fs::read_to_string(path).unwrap();
    text.split("<text")
        .skip(1)
        .map(|t| {
            let (head, rest) = t.split_once('>').unwrap();
            let body = rest.split("</text>").next().unwrap().trim();
            SvgText {
                x: attr(head, "x").unwrap(),
                y: attr(head, "y").unwrap(),
                size: attr(head, "font-size").unwrap(),
                text: body.replace("&amp;", "&"),
            }
        })
        .collect()
}

// ---------------------------------------------------------------------------------------
// The run summary of a guided campaign

/// The miss statistics `reentry run` prints for a guided campaign are those of the cases
/// table, recomputed here from the part files with the parquet crate: per target, the cases,
/// those landed, the nearest-rank median and 95th percentile, the largest miss and the share
/// within 5 km.
#[test]
fn the_run_summary_of_a_guided_campaign_gives_the_miss_statistics() {
    use arrow_array::cast::AsArray;
    use arrow_array::types::Float64Type;
    use arrow_array::Array;
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    let dir = scratch("guided-run");
    let spec = dir.join("spec.toml");
    fs::write(
        &spec,
        r#"
name = "guided-run"
seed = 3
vehicles = ["truncated-sphere"]
[design]
kind = "latin-hypercube"
samples = 6
[factors]
alpha_deg = -20.0
gamma_deg = -6.13
target_downrange_km = [2500.0, 3500.0]
[guidance]
law = "predictor-corrector"
[dispersions]
density_scale_pct = { distribution = "normal", sd = 5.0 }
[output]
batch_size = 3
"#,
    )
    .unwrap();
    let out = dir.join("out");
    let o = reentry(&[
        "run",
        spec.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let stdout = String::from_utf8(o.stdout).unwrap();
    // The table, from the part files.
    let mut by_target: std::collections::BTreeMap<u64, (u64, Vec<f64>)> = Default::default();
    for e in fs::read_dir(out.join("cases")).unwrap() {
        let path = e.unwrap().path();
        if path.extension().and_then(|x| x.to_str()) != Some("parquet") {
            continue;
        }
        let reader = ParquetRecordBatchReaderBuilder::try_new(fs::File::open(&path).unwrap())
            .unwrap()
            .build()
            .unwrap();
        for b in reader {
            let b = b.unwrap();
            let target = b
                .column_by_name("target_downrange_km")
                .unwrap()
                .as_primitive::<Float64Type>()
                .clone();
            let miss = b
                .column_by_name("miss_km")
                .unwrap()
                .as_primitive::<Float64Type>()
                .clone();
            for i in 0..b.num_rows() {
                let g = by_target.entry(target.value(i) as u64).or_default();
                g.0 += 1;
                if miss.is_valid(i) {
                    g.1.push(miss.value(i));
                }
            }
        }
    }
    assert_eq!(by_target.len(), 2);
    for (target, (cases, mut miss)) in by_target {
        miss.sort_by(f64::total_cmp);
        let rank = |p: f64| miss[((p * miss.len() as f64).ceil() as usize).max(1) - 1];
        let within = 100.0 * miss.iter().filter(|&&m| m <= 5.0).count() as f64 / cases as f64;
        let line = stdout
            .lines()
            .find(|l| l.contains(&format!("downrange {target} km, crossrange 0 km")))
            .unwrap_or_else(|| panic!("no line for {target} km:\n{stdout}"));
        let cols: Vec<&str> = line.split_whitespace().rev().take(6).collect();
        let want = [
            format!("{within:.1}%"),
            format!("{:.3}", miss.last().unwrap()),
            format!("{:.3}", rank(0.95)),
            format!("{:.3}", rank(0.5)),
            format!("{}", miss.len()),
            format!("{cases}"),
        ];
        assert_eq!(cols, want, "{line}");
    }
    assert!(
        stdout.contains("miss per vehicle, target and law"),
        "{stdout}"
    );
}
