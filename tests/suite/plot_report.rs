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

fn run_campaign(spec: &str, out: &Path) {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join(spec);
    reentry(&[
        "run",
        spec.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
        "--quiet",
    ]);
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
            density_scale: 1.0,
            d_mass_pct: 0.0,
            d_cd_pct: 0.0,
            d_cl_pct: 0.0,
            d_gamma_deg: 0.0,
            d_velocity_m_s: 0.0,
            d_heading_deg: 0.0,
            d_parachute_cd_pct: 0.0,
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
    // Nearest design point to (−3.52, −6.13): α −4 (0.48 away) is nearer than −3 (0.52),
    // γ −6.0 (0.13) nearer than −6.5 (0.37): case 1.
    assert_eq!(ts["nearest_to_paper_flown_case"]["case_id"], 1);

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
    assert_eq!(r["ours"]["ranking_matches_paper"], Value::Null);
    assert_eq!(r["paper"]["best_truncated_sphere_tps_pct"], 14.65);
    assert_eq!(r["paper"]["flown_alpha_deg"], -3.52);
    assert_eq!(r["paper"]["flown_gamma_deg"], -6.13);
    assert_eq!(r["paper"]["flown_tps_pct"], 15.19);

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
    run_campaign("campaigns/paper-figs-8-10.toml", &dir);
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
    assert!(String::from_utf8_lossy(&out.stdout).contains("figures     5"));
}

#[test]
fn dispersed_campaign_figures_png_and_svg() {
    let dir = scratch("smoke");
    run_campaign("campaigns/smoke.toml", &dir);
    let expected = [
        ("tps-map-sphere-cone-45", 1200, 900),
        ("tps-map-sphere-cone-60", 1200, 900),
        ("tps-map-truncated-sphere", 1200, 900),
        ("tps-map-combined", 190 + 3 * 640, 860),
        ("corridor", 1200, 900),
        ("hist-heat-load", 1200, 920),
        ("hist-g-max-entry", 1200, 920),
        ("hist-tps", 1200, 920),
        ("splash", 1200, 900),
    ];
    let png = dir.join("png");
    reentry(&[
        "plot",
        dir.to_str().unwrap(),
        "--out",
        png.to_str().unwrap(),
    ]);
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
    }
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
