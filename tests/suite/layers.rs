//! The layer order that `src/lib.rs` states, enforced: no module of the library names a module
//! of a layer below it in that list (`crate::x` paths, in `use` or inline), and the library
//! names none of the command line's crates. Read from the sources, so a new upward import
//! fails here rather than in review.

use std::path::Path;

/// The layers of `src/lib.rs`, top (depended on by all) first; modules of one layer may use
/// each other.
const LAYERS: &[&[&str]] = &[
    &["named", "exit"],
    &["physics"],
    &["integrate"],
    &["dynamics"],
    &["kernel"],
    &["guidance"],
    &["campaign", "mission"],
    &["store"],
    &["output"],
];

fn rank(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

fn sources(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// Every `crate::NAME` in the code of `text` (comments left out).
fn crate_paths(text: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            let tail = &rest[i + "crate::".len()..];
            let name: String = tail
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            // `use crate::{a, b}` is not used in src/; a `{` here would need parsing.
            assert!(
                !name.is_empty(),
                "line {}: `crate::{{…}}` is not read by this test",
                n + 1
            );
            found.push((n + 1, name));
            rest = tail;
        }
    }
    found
}

#[test]
fn no_module_imports_a_layer_below_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    let mut checked = 0;
    let mut wrong = Vec::new();
    for f in &files {
        let rel = f.strip_prefix(&src).unwrap();
        let top = rel.iter().next().unwrap().to_string_lossy();
        let module = top.trim_end_matches(".rs");
        // The command line is the binary's (src/main.rs, src/cli/), not the library's.
        if module == "main" || module == "cli" || module == "lib" {
            continue;
        }
        let own = rank(module).unwrap_or_else(|| {
            panic!("src/{module} is in no layer of src/lib.rs: add it there and here")
        });
        let text = std::fs::read_to_string(f).unwrap();
        for (line, name) in crate_paths(&text) {
            checked += 1;
            match rank(&name) {
                Some(r) if r <= own => {}
                Some(_) => wrong.push(format!(
                    "src/{}:{line}: {module} uses crate::{name}",
                    rel.display()
                )),
                None => wrong.push(format!(
                    "src/{}:{line}: crate::{name} is in no layer",
                    rel.display()
                )),
            }
        }
        for dep in ["clap::", "anyhow::", "indicatif::"] {
            let uses = text
                .lines()
                .any(|l| l.split("//").next().unwrap_or("").contains(dep));
            if uses {
                wrong.push(format!("src/{}: the library uses {dep}", rel.display()));
            }
        }
    }
    assert!(
        checked > 250,
        "only {checked} crate paths found: is the scan broken?"
    );
    assert!(
        wrong.is_empty(),
        "imports against the layer order:\n{}",
        wrong.join("\n")
    );
}

/// Each layer module of `src/lib.rs` is one this test knows, and the reverse.
#[test]
fn the_layers_here_are_those_of_lib_rs() {
    let lib =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs")).unwrap();
    let mut declared: Vec<&str> = lib
        .lines()
        .filter_map(|l| l.strip_prefix("pub mod "))
        .map(|m| m.trim_end_matches(';'))
        .collect();
    declared.sort_unstable();
    let mut here: Vec<&str> = LAYERS.iter().flat_map(|l| l.iter().copied()).collect();
    here.sort_unstable();
    assert_eq!(declared, here);
}

/// The Python extension builds the library without the command line: its manifest takes
/// `reentry` without default features, and clap, anyhow and indicatif are optional
/// dependencies that only the `cli` feature (the binary's) turns on.
#[test]
fn the_extension_depends_on_no_command_line_crate() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let manifest: toml::Table =
        toml::from_str(&std::fs::read_to_string(root.join("Cargo.toml")).unwrap()).unwrap();
    let deps = manifest["dependencies"].as_table().unwrap();
    for dep in ["clap", "anyhow", "indicatif"] {
        assert_eq!(
            deps[dep].get("optional").and_then(|o| o.as_bool()),
            Some(true),
            "{dep} must be optional"
        );
    }
    let features = manifest["features"].as_table().unwrap();
    let on: Vec<&str> = features
        .iter()
        .filter(|(name, _)| *name != "cli" && *name != "default")
        .flat_map(|(_, v)| v.as_array().unwrap().iter().filter_map(|x| x.as_str()))
        .collect();
    assert!(
        on.iter().all(|f| !["clap", "anyhow", "indicatif"]
            .iter()
            .any(|d| f.contains(d))),
        "only the cli feature may enable the command line's crates: {on:?}"
    );
    let python: toml::Table =
        toml::from_str(&std::fs::read_to_string(root.join("python/Cargo.toml")).unwrap()).unwrap();
    let engine = &python["dependencies"]["reentry"];
    assert_eq!(
        engine.get("default-features").and_then(|d| d.as_bool()),
        Some(false)
    );
    assert!(engine.get("features").is_none(), "{engine:?}");
}

/// Each guidance setting of the one table (`guidance::options`) is a spec key, a case option
/// (the Python keywords and `reentry case` flags are those), a flag in `reentry case --help`,
/// and a row of the docs' table with the same range.
#[test]
fn every_guidance_setting_is_in_every_front_end_and_the_docs() {
    use reentry::campaign::single::OPTION_KEYS;
    use reentry::guidance::options::SETTINGS;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let docs = std::fs::read_to_string(root.join("docs/guidance.md")).unwrap();
    let help = crate::common::run_ok(["case", "--help"]);
    let help = String::from_utf8_lossy(&help.stdout);
    let fmt = |x: f64| format!("{x}");
    for s in &SETTINGS {
        assert!(OPTION_KEYS.contains(&s.key), "{} is no case option", s.key);
        let flag = format!("--{} ", s.key.replace('_', "-"));
        assert!(help.contains(&flag), "{flag}is not in reentry case --help");
        let row = docs
            .lines()
            .find(|l| l.starts_with(&format!("| `{}` |", s.key)))
            .unwrap_or_else(|| panic!("docs/guidance.md has no row for {}", s.key));
        let range = format!("| {}–{} |", fmt(s.lo), fmt(s.hi));
        assert!(
            row.contains(&range),
            "{}: the docs say {row}, the table {range}",
            s.key
        );
        // The spec takes the key: a value past the range is refused naming it.
        let spec = format!(
            "name = \"t\"\nseed = 1\nvehicles = [\"truncated-sphere\"]\n[design]\nkind = \"grid\"\n[factors]\nalpha_deg = -20.0\ngamma_deg = -6.13\n\
             [guidance]\nlaw = \"predictor-corrector\"\ntarget = {{ downrange_km = 3000.0 }}\n{} = {}\n",
            s.key,
            if s.integer { format!("{}", s.hi as i64 + 1) } else { fmt(s.hi * 2.0 + 1.0) }
        );
        let dir = crate::common::scratch("layers", s.key);
        let path = dir.join("spec.toml");
        std::fs::write(&path, spec).unwrap();
        let e = reentry::campaign::spec::load_spec(&path).unwrap_err();
        assert_eq!(
            e.field.as_deref(),
            Some(format!("guidance.{}", s.key).as_str()),
            "{e}"
        );
    }
}

/// Every scalar dispersion of the table reaches every front end: the spec's `[dispersions]`
/// key draws into its column and nowhere else, the `reentry case` flag's value comes back in
/// the JSON under the column's name, the Python stub takes the column as a keyword with the
/// no-dispersion default, and the README's table and the spec docs name it.
#[test]
fn every_dispersion_is_in_every_front_end_and_the_docs() {
    use reentry::campaign::dispersion::{Form, DISPERSIONS};
    use reentry::campaign::expand::Expansion;
    use reentry::campaign::single::OPTION_KEYS;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let read = |p: &str| std::fs::read_to_string(root.join(p)).unwrap();
    let (readme, stub, spec_docs) = (
        read("README.md"),
        read("python/reentry/__init__.pyi"),
        read("src/campaign/spec/mod.rs"),
    );
    let schema = reentry::store::schema::cases_schema(false);
    // One case with every flag, each its own value.
    let given = |j: usize| 0.75 + 0.01 * j as f64;
    let mut args: Vec<String> = [
        "case",
        "--vehicle",
        "truncated-sphere",
        "--alpha-deg",
        "-20",
    ]
    .map(String::from)
    .to_vec();
    args.extend(["--gamma-deg", "-6.13", "--json"].map(String::from));
    for (j, d) in DISPERSIONS.iter().enumerate() {
        args.push(format!("--{}", d.column.replace('_', "-")));
        args.push(format!("{}", given(j)));
    }
    let out = crate::common::run_ok(&args);
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();

    for (j, d) in DISPERSIONS.iter().enumerate() {
        let none = if d.form == Form::Factor { 1.0 } else { 0.0 };
        assert!(
            OPTION_KEYS.contains(&d.column),
            "{} is no case option",
            d.column
        );
        assert!(
            schema.field_with_name(d.column).is_ok(),
            "no column {}",
            d.column
        );
        assert!(
            readme.contains(&format!("`{}`", d.column)),
            "README: {}",
            d.column
        );
        assert!(
            spec_docs.contains(&format!("`{}`", d.key)),
            "spec docs: {}",
            d.key
        );
        let keyword = format!("    {}: float = {none:?},", d.column);
        assert!(
            stub.contains(&keyword),
            "the Python stub has no `{keyword}`"
        );
        assert_eq!(json[d.column].as_f64(), Some(given(j)), "{}", d.column);

        // Drawn from [0.5, 1.0] (as a percent for a factor), into its column alone.
        let spec = format!(
            "name = \"t\"\nseed = 7\nvehicles = [\"truncated-sphere\"]\n[design]\nkind = \"monte-carlo\"\n\
             samples = 4\n[factors]\nalpha_deg = -20.0\ngamma_deg = -6.13\n[dispersions]\n\
             {} = {{ distribution = \"uniform\", min = 0.5, max = 1.0 }}\n",
            d.key
        );
        let spec = reentry::campaign::spec::parse_spec(&spec, Path::new("t.toml")).unwrap();
        let x = Expansion::new(&spec).case(3);
        let (lo, hi) = match d.form {
            Form::Factor => (1.005, 1.01),
            _ => (0.5, 1.0),
        };
        for (k, other) in DISPERSIONS.iter().enumerate() {
            let v = x.inputs.dispersions[k];
            if k == j {
                assert!((lo - 1e-12..=hi + 1e-12).contains(&v), "{} drew {v}", d.key);
            } else {
                let none = if other.form == Form::Factor { 1.0 } else { 0.0 };
                assert_eq!(v, none, "{} moved {}", d.key, other.column);
            }
        }
    }
}

/// A renamed case option's old flag still flies the same case, and says the new name.
#[test]
fn a_renamed_flag_still_works_and_names_the_new_one() {
    use reentry::guidance::options::RENAMED;
    let case = [
        "case",
        "--vehicle",
        "truncated-sphere",
        "--alpha-deg",
        "-20",
        "--gamma-deg",
        "-6.13",
        "--guidance",
        "predictor-corrector",
        "--target-downrange-km",
        "3000",
        "--json",
    ];
    for (old, new) in RENAMED {
        let (old, new) = (old.replace('_', "-"), new.replace('_', "-"));
        let run = |flag: &str| {
            let mut args = case.map(String::from).to_vec();
            args.extend([format!("--{flag}"), "2".into()]);
            crate::common::run_ok(&args)
        };
        let (o, n) = (run(&old), run(&new));
        let strip = |out: &[u8]| {
            let mut v: serde_json::Value = serde_json::from_slice(out).unwrap();
            v.as_object_mut().unwrap().remove("wall_time_s");
            v
        };
        assert_eq!(
            strip(&o.stdout),
            strip(&n.stdout),
            "--{old} and --{new} differ"
        );
        let warning = String::from_utf8_lossy(&o.stderr);
        assert!(
            warning.contains(&format!("--{old} is now --{new}")),
            "{warning}"
        );
        assert!(
            n.stderr.is_empty(),
            "{}",
            String::from_utf8_lossy(&n.stderr)
        );
    }
}

/// No function in `src/` is longer than 150 lines (signature to closing brace, as rustfmt lays
/// it out): a longer one is split into named steps.
#[test]
fn no_function_is_longer_than_150_lines() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &mut files);
    let mut long = Vec::new();
    let mut seen = 0;
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        for (i, l) in lines.iter().enumerate() {
            let code = l.trim_start();
            let indent = l.len() - code.len();
            let is_fn = [
                "fn ",
                "pub fn ",
                "pub(crate) fn ",
                "pub(super) fn ",
                "const fn ",
                "pub const fn ",
            ]
            .iter()
            .any(|p| code.starts_with(p));
            if !is_fn || code.ends_with(';') {
                continue;
            }
            // rustfmt closes the body at the signature's indent.
            let close = format!("{}}}", " ".repeat(indent));
            let Some(end) = lines[i + 1..].iter().position(|x| x.trim_end() == close) else {
                continue;
            };
            seen += 1;
            if end + 2 > 150 {
                long.push(format!(
                    "{}:{} ({} lines)",
                    f.strip_prefix(&src).unwrap().display(),
                    i + 1,
                    end + 2
                ));
            }
        }
    }
    assert!(
        seen > 1000,
        "only {seen} functions found: is the scan broken?"
    );
    assert!(
        long.is_empty(),
        "functions over 150 lines:\n{}",
        long.join("\n")
    );
}
