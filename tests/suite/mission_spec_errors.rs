//! Mission spec validation: every spec in `tests/specs/bad-mission/` is refused with the field
//! and message expected, in particular every setting that sizes memory or work; the shipped
//! missions load; the file is read by the same guarded reader as a campaign spec.

use std::path::{Path, PathBuf};

use reentry::mission::spec::load_mission_spec;

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/specs/bad-mission")
}

/// (file, field, fragments of the message in order, separated by "; ").
const BAD: &[(&str, Option<&str>, &str)] = &[
    (
        "table-step-tiny.toml",
        Some("ephemeris.table_step_h"),
        // (12 + 2) days / 1e-9 h = 336 h / 1e-9 h = 3.36e11 nodes.
        "makes a table of 3.360e11 nodes over max_days = 12; more than the 1000000 allowed",
    ),
    (
        "table-step-too-long.toml",
        Some("ephemeris.table_step_h"),
        "48 must be at most 24 h",
    ),
    (
        "search-step-tiny.toml",
        Some("escape.search_step_deg"),
        // 360 / 1e-9 = 3.6e11 flights; 360 / 3600 = 0.1 degree.
        "makes 360000000000 flights; more than the 3600 allowed; at least 0.1°",
    ),
    (
        "max-days-too-long.toml",
        Some("integrator.max_days"),
        "1000000 must be at most 365",
    ),
    (
        "max-step-tiny.toml",
        Some("integrator.max_step_s"),
        // 12 × 86400 s / 1e-3 s = 1.0368e9 steps; 1036800 s / 2e6 = 0.5184 s.
        "would need 1.037e9 steps; more than a flight's budget of 2000000; at least 0.5184 s",
    ),
    (
        "sample-interval-tiny.toml",
        Some("output.sample_interval_s"),
        "makes 1.037e9 samples; at least 1.0368 s",
    ),
    (
        "name-dotdot.toml",
        Some("name"),
        "\"../escape\" contains '/'; a mission name becomes a file or directory name",
    ),
    (
        "description-escape.toml",
        Some("description"),
        "contains the control character U+001B at character 1",
    ),
    (
        "bad+name.toml",
        Some("name"),
        "the name defaults to the file's name, and \"bad+name\" contains '+'; set `name`",
    ),
    // The entry's [guidance] is the campaign spec's section, refused the same way.
    (
        "guidance-cycle-too-long.toml",
        Some("guidance.cycle_s"),
        "must be between 0.1 s and 60 s, got 120",
    ),
    (
        "guidance-no-target.toml",
        Some("guidance.target"),
        "guided cases need a target",
    ),
    (
        "guidance-crossrange-only.toml",
        Some("guidance.target"),
        "an along-track target needs `downrange_km`",
    ),
    (
        "guidance-law-list.toml",
        Some("guidance.law"),
        "a mission flies one law: give its name",
    ),
    // Shape and types, from the front-end campaign specs share.
    (
        "unknown-key-suggestion.toml",
        Some("sweep.dv_min_ms"),
        "unknown field `dv_min_ms` (did you mean `dv_min_m_s`?); allowed in `sweep`: `dv_min_m_s`",
    ),
    (
        "escape-dv-wrong-type.toml",
        Some("escape.dv_m_s"),
        "wrong type: expected a number (m/s) or \"patched-conic\", found an array `[800.0, 820.0]`",
    ),
    (
        "word-typo.toml",
        Some("gravity.third_body"),
        "unknown value \"corect\" (did you mean \"correct\"?); allowed: \"correct\", \"paper\"",
    ),
    (
        "wrong-type.toml",
        Some("integrator.rtol"),
        "wrong type: expected a number, found a string `\"1e-11\"`",
    ),
    // "# not UTF-8\n" is 12 bytes, `name = "lunar` 13 more.
    ("binary.toml", None, "not UTF-8 text: byte 25 (0xFF)"),
];

fn contains_in_order(message: &str, fragment: &str) -> bool {
    let mut rest = message;
    for part in fragment.split("; ") {
        match rest.find(part) {
            Some(i) => rest = &rest[i + part.len()..],
            None => return false,
        }
    }
    true
}

#[test]
fn every_bad_mission_spec_is_refused_with_field_and_message() {
    let mut failures = Vec::new();
    for &(file, field, fragment) in BAD {
        let path = dir().join(file);
        match load_mission_spec(&path) {
            Ok(_) => failures.push(format!("{file}: accepted")),
            Err(e) => {
                let shown = e.to_string();
                if e.field.as_deref() != field
                    || !contains_in_order(&e.message, fragment)
                    || !shown.starts_with(&path.display().to_string())
                    || shown.chars().any(|c| c.is_control())
                {
                    failures.push(format!("{file}: got {shown:?} (field {:?})", e.field));
                }
            }
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn errors_point_at_the_line_and_column_of_the_field() {
    // (file, line and column of the offending key, as the files are written); a value left
    // to its default (the name taken from the file's name) has no position.
    for (file, at) in [
        ("max-days-too-long.toml", Some((5, 1))),
        ("description-escape.toml", Some((2, 1))),
        ("binary.toml", Some((2, 14))),
        ("bad+name.toml", None),
    ] {
        let path = dir().join(file);
        let e = load_mission_spec(&path).unwrap_err();
        assert_eq!(e.line.zip(e.column), at, "{file}: {e}");
        if let Some((l, c)) = at {
            assert!(e
                .to_string()
                .starts_with(&format!("{}:{l}:{c}: ", path.display())));
        }
    }
    // A key that does not belong, found by toml's own pass: its position too.
    let text = "name = \"m\"\n[sweep]\n\n[escape]\nphase = 3\n";
    let e = reentry::mission::spec::parse_mission_spec(text, Path::new("m.toml")).unwrap_err();
    assert_eq!(e.line.zip(e.column), Some((5, 1)), "{e}");
    assert!(e.message.contains("unknown field `phase`"), "{e}");
}

#[test]
fn the_bad_mission_corpus_and_the_table_agree() {
    let mut on_disk: Vec<String> = std::fs::read_dir(dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    on_disk.sort();
    let mut listed: Vec<String> = BAD.iter().map(|(f, ..)| f.to_string()).collect();
    listed.sort();
    assert_eq!(on_disk, listed);
}

#[test]
fn mission_guidance_errors_do_not_offer_campaign_factors() {
    // The section is the campaign spec's, but a mission has no [factors] to put a target in.
    for file in ["guidance-no-target.toml", "guidance-crossrange-only.toml"] {
        let e = load_mission_spec(&dir().join(file)).unwrap_err();
        assert!(!e.message.contains("factors"), "{file}: {}", e.message);
    }
}

#[test]
fn the_shipped_missions_load() {
    let campaigns = Path::new(env!("CARGO_MANIFEST_DIR")).join("campaigns");
    for name in [
        "lunar-return.toml",
        "lunar-return-guided.toml",
        "correction-sweep.toml",
    ] {
        load_mission_spec(&campaigns.join(name)).unwrap_or_else(|e| panic!("{e}"));
    }
}

#[cfg(unix)]
#[test]
fn a_fifo_or_directory_is_refused_without_blocking() {
    let scratch = std::env::temp_dir().join(format!("reentry-mission-fifo-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&scratch);
    std::fs::create_dir_all(&scratch).unwrap();
    let fifo = scratch.join("mission.toml");
    let c = std::ffi::CString::new(fifo.as_os_str().as_encoded_bytes()).unwrap();
    assert_eq!(
        unsafe { libc::mkfifo(c.as_ptr(), 0o600) },
        0,
        "mkfifo failed"
    );
    for (path, fragment) in [
        (fifo.clone(), "named pipe (FIFO)"),
        (scratch.clone(), "a directory"),
    ] {
        let (tx, rx) = std::sync::mpsc::channel();
        let p = path.clone();
        std::thread::spawn(move || {
            let _ = tx.send(load_mission_spec(&p).map(|_| ()));
        });
        let result = rx
            .recv_timeout(std::time::Duration::from_secs(20))
            .unwrap_or_else(|_| panic!("loading {} blocked", path.display()));
        let e = result.expect_err("accepted");
        assert!(e.message.contains(fragment), "{e}");
    }
    let _ = std::fs::remove_dir_all(&scratch);
}
