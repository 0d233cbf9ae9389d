//! Campaign spec validation: every malformed spec in `tests/specs/bad/` is rejected with the
//! expected line, field and message, and the valid specs in `tests/specs/good/` are converted
//! to the model with the right units.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use reentry::campaign::spec::{
    load_spec, parse_spec, CampaignSpec, Design, Distribution, Factor, FactorName, NominalEntry,
    OutputSpec, TrajectorySpec,
};
use reentry::integrate::{AdaptiveSettings, IntegratorChoice};
use reentry::kernel::KernelSettings;
use reentry::physics::vehicle::{builtin, Shape};

fn specs_dir(kind: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/specs")
        .join(kind)
}

fn close(actual: f64, expected: f64) {
    assert!(
        (actual - expected).abs() <= 1e-12 * expected.abs().max(1.0),
        "expected {expected}, got {actual}"
    );
}

/// (file in tests/specs/bad, line, field, fragment of the message).
const BAD: &[(&str, usize, Option<&str>, &str)] = &[
    // Guidance.
    ("guidance-cycle-zero.toml", 16, Some("guidance.cycle_s"), "must be between 0.1 s and 60 s, got 0"),
    (
        "guidance-downrange-too-far.toml",
        15,
        Some("guidance.target.downrange_km"),
        "must be at most 20000 km (half the Earth's circumference), got 25000",
    ),
    (
        "guidance-downrange-twice.toml",
        16,
        Some("guidance.target.downrange_km"),
        "is given both here and as `factors.target_downrange_km` (line 12)",
    ),
    (
        "guidance-key-unguided.toml",
        14,
        Some("guidance.cycle_s"),
        "applies to guided cases only; set [guidance] law = \"predictor-corrector\"",
    ),
    (
        "guidance-law-typo.toml",
        14,
        Some("guidance.law"),
        "unknown value \"predictor_corrector\" (did you mean \"predictor-corrector\"?)",
    ),
    ("guidance-no-target.toml", 13, Some("guidance.target"), "guided cases need a target"),
    (
        "guidance-target-both.toml",
        15,
        Some("guidance.target"),
        "give the target either along the entry track",
    ),
    (
        "guidance-target-factor-unguided.toml",
        12,
        Some("factors.target_downrange_km"),
        "applies to guided cases only",
    ),
    // Unknown keys.
    ("unknown-key-top.toml", 4, Some("sede"), "unknown field `sede` (did you mean `seed`?)"),
    (
        "mission-spec.toml",
        4,
        Some("epoch"),
        "this is a mission spec (it has `epoch` and no [design]): use `reentry mission",
    ),
    ("unknown-key-entry.toml", 14, Some("entry.altitud_km"), "unknown field `altitud_km`"),
    ("unknown-key-factors.toml", 12, Some("factors.alpha_rad"), "unknown field `alpha_rad`"),
    (
        "unknown-key-dispersions.toml",
        14,
        Some("dispersions.density_pct"),
        "unknown field `density_pct`; allowed in `dispersions`: `density_scale_pct`",
    ),
    ("unknown-key-design.toml", 8, Some("design.seed"), "it belongs in the top level"),
    // Wrong types and TOML syntax.
    (
        "wrong-type-string-for-number.toml",
        14,
        Some("entry.altitude_km"),
        "wrong type: expected a number, found a string `\"120\"`",
    ),
    (
        "wrong-type-seed.toml",
        3,
        Some("seed"),
        "expected a non-negative integer, found a float `1.5`",
    ),
    (
        "wrong-type-vehicles-table.toml",
        12,
        Some("vehicles"),
        "expected an array of vehicle names",
    ),
    (
        "wrong-type-target-array.toml",
        15,
        Some("guidance.target"),
        "wrong type: expected a table, e.g. target = { downrange_km = 3000.0",
    ),
    (
        "number-overflow.toml",
        14,
        Some("entry.velocity_m_s"),
        "`1e999` is beyond the range of numbers",
    ),
    (
        "unknown-key-vehicle-parachutes.toml",
        11,
        Some("vehicle[0].parachutes.main.deploy_mac"),
        "unknown field `deploy_mac` (did you mean `deploy_mach`?); allowed in \
         `vehicle[0].parachutes.main`: `count`",
    ),
    ("syntax-error.toml", 2, None, "TOML syntax error"),
    ("syntax-duplicate-key.toml", 5, Some("seed"), "duplicate key `seed`"),
    ("empty.toml", 1, None, "the spec is empty"),
    ("comments-only.toml", 1, None, "the spec is empty"),
    // Required keys and tables.
    ("missing-name.toml", 1, Some("name"), "missing required key `name`"),
    ("missing-seed.toml", 1, Some("seed"), "missing required key `seed`"),
    ("missing-vehicles.toml", 1, Some("vehicles"), "missing required key `vehicles`"),
    ("missing-design.toml", 1, Some("design"), "missing required table [design]"),
    ("missing-factors.toml", 1, Some("factors"), "missing required table [factors]"),
    ("missing-gamma.toml", 9, Some("factors.gamma_deg"), "missing required factor `gamma_deg`"),
    // Name and vehicles.
    (
        "bad-name-characters.toml",
        2,
        Some("name"),
        "only ASCII letters, digits, `.`, `_` and `-` are allowed",
    ),
    ("empty-vehicles.toml", 4, Some("vehicles"), "must list at least one vehicle"),
    ("duplicate-vehicle.toml", 4, Some("vehicles[2]"), "duplicate vehicle \"sphere-cone-45\""),
    (
        "unknown-vehicle.toml",
        4,
        Some("vehicles[1]"),
        "unknown vehicle \"sphere-cone-50\" (did you mean \"sphere-cone-60\"?); allowed: \
         built-in \"sphere-cone-45\", \"sphere-cone-60\", \"truncated-sphere\"",
    ),
    (
        "custom-vehicle-cd-huge.toml",
        16,
        Some("vehicle[0].c_d"),
        "vehicle field `c_d` = 1e300 is not allowed; it must be at most 10",
    ),
    (
        "custom-vehicle-area-huge.toml",
        17,
        Some("vehicle[0].area_m2"),
        "it must be at most 100000 m²",
    ),
    (
        "invalid-inline-vehicle.toml",
        16,
        Some("vehicle[0].half_angle_deg"),
        "vehicle field `half_angle_deg` = 95 is not allowed; it must be between 0 and 90",
    ),
    (
        "inline-vehicle-unknown-field.toml",
        17,
        Some("vehicle[0].nose_radius"),
        "unknown field `nose_radius`",
    ),
    (
        "inline-vehicle-builtin-name.toml",
        14,
        Some("vehicle[0].name"),
        "is the name of a built-in vehicle",
    ),
    // Grid ranges.
    (
        "reversed-range.toml",
        10,
        Some("factors.alpha_deg.start"),
        "the range is reversed: start = 0 is greater than stop = -10",
    ),
    ("empty-range.toml", 10, Some("factors.alpha_deg.count"), "must be at least 1, got 0"),
    (
        "degenerate-range.toml",
        10,
        Some("factors.alpha_deg.count"),
        "start = stop = -5 gives a single level, but count = 3",
    ),
    // Distributions.
    (
        "negative-sd.toml",
        15,
        Some("dispersions.mass_pct.sd"),
        "the standard deviation must be greater than 0, got -1",
    ),
    (
        "uniform-min-ge-max.toml",
        11,
        Some("factors.alpha_deg.min"),
        "min = 0 must be less than max = 0",
    ),
    (
        "truncated-min-ge-max.toml",
        12,
        Some("factors.gamma_deg.min"),
        "min = -5 must be less than max = -7",
    ),
    (
        "unknown-distribution.toml",
        11,
        Some("factors.alpha_deg.distribution"),
        "unknown value \"gaussian\"; allowed: \"uniform\", \"normal\", \"truncated-normal\"",
    ),
    (
        "percent-dispersion-below-minus-100.toml",
        14,
        Some("dispersions.mass_pct.min"),
        "must be greater than -100 %",
    ),
    // Physical ranges.
    (
        "alpha-grid-90.toml",
        10,
        Some("factors.alpha_deg.start"),
        "must be strictly between -90 and 90 degrees, got -90",
    ),
    (
        "alpha-list-90.toml",
        10,
        Some("factors.alpha_deg[2]"),
        "must be strictly between -90 and 90 degrees, got 120",
    ),
    (
        "alpha-uniform-90.toml",
        11,
        Some("factors.alpha_deg.max"),
        "must be strictly between -90 and 90 degrees, got 90",
    ),
    (
        "alpha-truncated-90.toml",
        11,
        Some("factors.alpha_deg.min"),
        "must be strictly between -90 and 90 degrees, got -95",
    ),
    (
        "alpha-normal-too-wide.toml",
        11,
        Some("factors.alpha_deg.sd"),
        // -5 ± 8.3 × 12 = [-104.6, 94.6]; the widest sd that fits is 85/8.3 = 10.24.
        "draws from mean ± 8.3 sd = [-104.6, 94.6]; must be strictly between -90 and 90 degrees; \
         use sd ≤ 10.2, or distribution = \"truncated-normal\" with min and max inside (-90, 90)",
    ),
    (
        "gamma-90.toml",
        11,
        Some("factors.gamma_deg"),
        "must be strictly between -90 and 90 degrees, got -90",
    ),
    (
        "latitude-90.toml",
        14,
        Some("entry.latitude_deg"),
        "must be strictly between -90 and 90 degrees, got 90",
    ),
    ("velocity-nonpositive.toml", 14, Some("entry.velocity_m_s"), "must be greater than 0 m/s, got 0"),
    ("altitude-nonpositive.toml", 12, Some("factors.altitude_km[1]"), "must be greater than 0 km, got -5"),
    ("mass-nonpositive.toml", 12, Some("factors.mass_kg"), "must be greater than 0 kg, got 0"),
    ("not-finite.toml", 14, Some("limits.max_time_s"), "must be a finite number, got `inf`"),
    // Design.
    ("zero-samples.toml", 8, Some("design.samples"), "must be at least 1, got 0"),
    (
        "samples-for-grid.toml",
        8,
        Some("design.samples"),
        "not applicable to kind = \"grid\"",
    ),
    (
        "samples-missing.toml",
        6,
        Some("design.samples"),
        "kind = \"sobol\" needs `samples`",
    ),
    (
        "distribution-in-grid.toml",
        10,
        Some("factors.alpha_deg"),
        "kind = \"grid\" needs values (a list), a grid range { start, stop, count } or a fixed value",
    ),
    (
        "range-in-sampling.toml",
        11,
        Some("factors.alpha_deg"),
        "use distribution = \"uniform\" with min and max",
    ),
    (
        "unknown-design-kind.toml",
        7,
        Some("design.kind"),
        "unknown value \"random\"; allowed: \"grid\", \"monte-carlo\", \"latin-hypercube\", \"sobol\"",
    ),
    (
        "entry-factor-overlap.toml",
        12,
        Some("factors.velocity_m_s"),
        "`velocity_m_s` is given both in [entry] (`entry.velocity_m_s`, line 15) and in [factors]",
    ),
    // Integrator, limits, output.
    (
        "rtol-out-of-range.toml",
        15,
        Some("integrator.rtol"),
        "must be between 0 and 1, both excluded",
    ),
    ("dt-with-adaptive.toml", 15, Some("integrator.dt_s"), "not applicable: `dt_s`"),
    ("rtol-with-rk4.toml", 15, Some("integrator.rtol"), "not applicable: `rtol`"),
    (
        "unknown-integrator.toml",
        14,
        Some("integrator.method"),
        "unknown value \"euler\"; allowed: \"adaptive\", \"rk4\"",
    ),
    ("batch-size-zero.toml", 14, Some("output.batch_size"), "must be at least 1, got 0"),
    (
        "skip-out-below-entry.toml",
        17,
        Some("limits.skip_out_altitude_km"),
        "must be above the entry altitude `entry.altitude_km` (120 km), got 100 km",
    ),
    (
        "skip-out-below-altitude-factor.toml",
        12,
        Some("factors.altitude_km"),
        "250 km is not below the skip-out altitude, 200 km",
    ),
    (
        "density-profile-unsorted.toml",
        14,
        Some("dispersions.density_profile.sigma_pct[2][0]"),
        "rows not sorted by altitude: 20 km follows 50 km",
    ),
    (
        "density-profile-negative-sigma.toml",
        14,
        Some("dispersions.density_profile.sigma_pct[1][1]"),
        "sigma must be ≥ 0 %, got -2",
    ),
    (
        "density-profile-correlation.toml",
        14,
        Some("dispersions.density_profile.correlation_km"),
        "must be greater than 0 km, got 0",
    ),
    // Sizes: every count is bounded and multiplied without overflow.
    (
        "samples-too-many.toml",
        8,
        Some("design.samples"),
        "must be at most 10000000000, the most cases a campaign may have, got 1000000000000",
    ),
    (
        "samples-u64-max.toml",
        8,
        Some("design.samples"),
        "must be at most 10000000000; got 18446744073709551615",
    ),
    (
        "samples-times-vehicles.toml",
        8,
        Some("design.samples"),
        "5000000000 samples × 3 vehicles = 15000000000 cases, more than the 10000000000",
    ),
    (
        "grid-product-overflow.toml",
        9,
        Some("factors"),
        "the grid has 10000000000 × 10000000000 = more than 18446744073709551615 points per vehicle",
    ),
    (
        "grid-product-too-large.toml",
        9,
        Some("factors"),
        "the grid has 100000 × 200000 = 20000000000 points per vehicle, more than the 10000000000",
    ),
    (
        "grid-count-too-large.toml",
        10,
        Some("factors.alpha_deg.count"),
        "must be at most 10000000000",
    ),
    (
        "grid-times-vehicles.toml",
        9,
        Some("factors"),
        "10000000000 grid points × 2 vehicles = 20000000000 cases",
    ),
    (
        "too-many-batches.toml",
        15,
        Some("output.batch_size"),
        // 2e9 / 1000 = 2e6 parts; 2e9 / 1e6 = 2000 cases per part at the least.
        "make 2000000 part files, more than the 1000000; raise output.batch_size to at least 2000",
    ),
    (
        "too-many-batches-default.toml",
        8,
        Some("output.batch_size"),
        // ⌈5e9 / 4096⌉ = 1220704 parts.
        "batches of 4096 (the default) make 1220704 part files; at least 5000",
    ),
    (
        "trajectories-interval-tiny.toml",
        14,
        Some("output.trajectories.interval_s"),
        "must be in [0.01, 1e6] s",
    ),
    (
        "trajectories-too-much-memory.toml",
        16,
        Some("output.trajectories.every"),
        // 4096 cases × (3000 s / 0.01 s + 2) samples × 240 B = 2.949e11 B = 274.7 GiB.
        "the histories of every case, sampled every 0.01 s, in batches of 4096 cases hold about \
         274.7 GiB per batch",
    ),
    // Dispersions whose draws leave the physical domain, as sampled (|z| ≤ 8.3).
    (
        "mass-pct-normal-too-wide.toml",
        15,
        Some("dispersions.mass_pct.sd"),
        // 8.3 × 30 = 249; 100 / 8.3 = 12.05.
        "draws from mean ± 8.3 sd = [-249, 249]; must be greater than -100 %; use sd ≤ 12, or \
         distribution = \"truncated-normal\" with min and max inside (-100, 1000], or \"uniform\"",
    ),
    (
        "cd-pct-normal-too-wide.toml",
        15,
        Some("dispersions.cd_pct.sd"),
        "[-124.5, 124.5]; must be greater than -100 %",
    ),
    (
        "parachute-cd-pct-normal-too-wide.toml",
        15,
        Some("dispersions.parachute_cd_pct.sd"),
        // 5 ± 166; (5 + 100) / 8.3 = 12.65.
        "mean 5 and sd 20 draws from mean ± 8.3 sd = [-161, 171]; use sd ≤ 12.6",
    ),
    (
        "density-scale-normal-too-wide.toml",
        15,
        Some("dispersions.density_scale_pct.sd"),
        "[-107.9, 107.9]; must be greater than -100 %",
    ),
    (
        "mass-pct-normal-mean-outside.toml",
        15,
        Some("dispersions.mass_pct.mean"),
        "the mean itself is outside (-100, 1000]",
    ),
    (
        "mass-pct-above-max.toml",
        15,
        Some("dispersions.mass_pct.max"),
        "must be at most 1000 %",
    ),
    (
        "correlation-not-positive-definite.toml",
        18,
        Some("dispersions.correlation"),
        "is not positive definite (its smallest eigenvalue is -0.8), so no draws can have these \
         correlations; weaken them: every correlation multiplied by less than 0.5555",
    ),
    (
        "correlation-undispersed.toml",
        16,
        Some("dispersions.correlation[0]"),
        "\"cl_pct\" is not dispersed: give it a distribution in [dispersions] to correlate it",
    ),
    (
        "cl-pct-huge.toml",
        15,
        Some("dispersions.cl_pct.min"),
        "must be between -1000 % and 1000 %",
    ),
    (
        "gamma-dispersion-past-90.toml",
        14,
        Some("dispersions.gamma_deg.min"),
        // -89.5 - 1 = -90.5; the dispersion may go down to -90 - (-89.5) = -0.5.
        "added to the design value of `factors.gamma_deg` (-89.5 to -85) that makes the flown \
         entry flight-path angle -90.5; strictly between -90 and 90 degrees; keep min and max \
         inside (-0.5, 175)",
    ),
    (
        "gamma-dispersion-normal-past-90.toml",
        14,
        Some("dispersions.gamma_deg.sd"),
        // -88 - 8.3 × 0.5 = -92.15; 2 / 8.3 = 0.241.
        "flight-path angle -92.15; use sd ≤ 0.24",
    ),
    (
        "velocity-dispersion-nonpositive.toml",
        15,
        Some("dispersions.velocity_m_s.sd"),
        // 11000 - 8.3 × 2000 = -5600; 11000 / 8.3 = 1325.
        "the default `entry.velocity_m_s` (11000) that makes the flown entry velocity -5600; \
         greater than 0 m/s; use sd ≤ 1320",
    ),
    (
        "velocity-dispersion-uniform-nonpositive.toml",
        16,
        Some("dispersions.velocity_m_s.min"),
        "`factors.velocity_m_s` (100 to 200) that makes the flown entry velocity -50",
    ),
    (
        "heading-dispersion-overflow.toml",
        16,
        Some("dispersions.heading_deg.max"),
        "that makes the flown heading inf, but it must be a finite number",
    ),
    // Huge ranges.
    (
        "bank-normal-overflow.toml",
        13,
        Some("factors.bank_deg.sd"),
        "draws from mean ± 8.3 sd = [-inf, inf]; must be a finite number",
    ),
    (
        "gamma-uniform-huge.toml",
        12,
        Some("factors.gamma_deg.min"),
        "must be strictly between -90 and 90 degrees, got -1.7e308",
    ),
    (
        "velocity-1e300.toml",
        15,
        Some("entry.velocity_m_s"),
        "must be at most 100000 m/s (above any solar-system entry",
    ),
    (
        "altitude-too-high.toml",
        15,
        Some("entry.altitude_km"),
        "must be at most 1000 km",
    ),
    (
        "mass-factor-too-large.toml",
        13,
        Some("factors.mass_kg[1]"),
        "must be at most 1000000 kg",
    ),
    (
        "vehicle-mass-too-large.toml",
        16,
        Some("vehicle[0].mass_kg"),
        "must be at most 1000000 kg",
    ),
    (
        "density-profile-sigma-too-large.toml",
        15,
        Some("dispersions.density_profile.sigma_pct[1][1]"),
        "sigma must be at most 100 %",
    ),
    (
        "heating-k-huge.toml",
        14,
        Some("physics.heating_k"),
        "must be at most 0.01 SI (the constants of planetary atmospheres are of order 1e-4), got \
         1e300",
    ),
    (
        "heating-radiative-unknown.toml",
        14,
        Some("physics.heating.radiative"),
        "unknown value \"tauber-suton\" (did you mean \"tauber-sutton\"?)",
    ),
    (
        "heating-radiative-flat.toml",
        14,
        Some("physics.radiative"),
        "`radiative` goes in the heating table: heating = { radiative = \"...\" }",
    ),
    (
        "heating-not-a-table.toml",
        14,
        Some("physics.heating"),
        "wrong type: expected a table, e.g. heating = { convective = \"sutton-graves\"",
    ),
    (
        "rk4-dt-too-large.toml",
        16,
        Some("integrator.dt_s"),
        "must be greater than 0 and at most 0.5 s",
    ),
    // Names: one alphabet for campaigns and vehicles; nothing printed raw.
    (
        "vehicle-name-dotdot.toml",
        15,
        Some("vehicle[0].name"),
        "\"../../etc/evil\" contains '/'; only ASCII letters, digits, `.`, `_` and `-` are allowed",
    ),
    (
        "vehicle-name-nul.toml",
        15,
        Some("vehicle[0].name"),
        "\"cone\\u{0}x\" contains the control character U+0000",
    ),
    (
        "vehicle-name-escape.toml",
        15,
        Some("vehicle[0].name"),
        "\"\\u{1b}[31mred\" contains the control character U+001B",
    ),
    (
        "vehicle-name-leading-dot.toml",
        15,
        Some("vehicle[0].name"),
        "\".cone\" starts with '.'",
    ),
    (
        "vehicle-name-too-long.toml",
        15,
        Some("vehicle[0].name"),
        "the vehicle name is 129 characters long; at most 128 are allowed",
    ),
    (
        "campaign-name-dotdot.toml",
        2,
        Some("name"),
        "\"..\" starts with '.'; starting with a letter or digit",
    ),
    ("campaign-name-leading-dash.toml", 2, Some("name"), "\"-rf\" starts with '-'"),
    (
        "campaign-name-control.toml",
        2,
        Some("name"),
        "\"bad\\u{7f}\" contains the control character U+007F",
    ),
    (
        "campaign-name-too-long.toml",
        2,
        Some("name"),
        "the campaign name is 200 characters long",
    ),
    (
        "description-escape.toml",
        3,
        Some("description"),
        "contains the control character U+001B at character 1",
    ),
    (
        "vehicles-list-escape.toml",
        4,
        Some("vehicles[0]"),
        "unknown vehicle \"\\u{1b}[2J\"",
    ),
    (
        "guidance-law-twice.toml",
        14,
        Some("guidance.law[2]"),
        "duplicate law \"apollo\" (already law[0]); list each law once",
    ),
    (
        "guidance-law-none-listed.toml",
        14,
        Some("guidance.law[1]"),
        "a list of laws compares guidance laws on one target; \"none\" flies no target",
    ),
    (
        "guidance-law-empty.toml",
        14,
        Some("guidance.law"),
        "must list at least one law; allowed: \"predictor-corrector\", \"apollo\", \"terminal-point\"",
    ),
    (
        "guidance-law-misspelt.toml",
        14,
        Some("guidance.law[1]"),
        "unknown value \"apolo\" (did you mean \"apollo\"?)",
    ),
    (
        "guidance-terminal-point-too-many-points.toml",
        15,
        Some("guidance.law"),
        "this campaign has up to 20000; at most 10000 are allowed",
    ),
    // A file that is not UTF-8: the line and column of the first bad byte (0xE9 of a
    // Latin-1 "café", at byte 39 + 13 + 9 + 18 = 79).
    ("binary.toml", 4, None, "not UTF-8 text: byte 79 (0xE9)"),
];

/// Whether the parts of `fragment` separated by `; ` all occur in `message`, in that order (so
/// a fragment can skip the middle of a long message).
fn contains_fragment(message: &str, fragment: &str) -> bool {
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
fn every_bad_spec_is_rejected_with_line_field_and_message() {
    let dir = specs_dir("bad");
    let mut failures = Vec::new();
    for &(file, line, field, fragment) in BAD {
        let path = dir.join(file);
        assert!(path.exists(), "corpus file {file} is missing");
        let err = match load_spec(&path) {
            Ok(_) => {
                failures.push(format!("{file}: accepted"));
                continue;
            }
            Err(e) => e,
        };
        let shown = err.to_string();
        let mut problems = Vec::new();
        if err.path != path {
            problems.push(format!("path {:?}", err.path));
        }
        if err.line != Some(line) {
            problems.push(format!("line {:?}, expected {line}", err.line));
        }
        if err.column.is_none_or(|c| c < 1) {
            problems.push(format!("column {:?}", err.column));
        }
        if err.field.as_deref() != field {
            problems.push(format!("field {:?}, expected {field:?}", err.field));
        }
        if !contains_fragment(&err.message, fragment) {
            problems.push(format!("message lacks {fragment:?}"));
        }
        let prefix = format!("{}:{line}:{}: ", path.display(), err.column.unwrap_or(0));
        if !shown.starts_with(&prefix) {
            problems.push(format!("display does not start with {prefix:?}"));
        }
        if let Some(f) = field {
            if !shown.contains(&format!("`{f}`: ")) {
                problems.push("display does not name the field".to_string());
            }
        }
        if shown.chars().any(|c| c.is_control()) {
            problems.push("the message holds a control character".to_string());
        }
        if !problems.is_empty() {
            failures.push(format!("{file}: {} — got: {shown}", problems.join("; ")));
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn the_bad_corpus_and_the_table_agree() {
    let mut on_disk: Vec<String> = std::fs::read_dir(specs_dir("bad"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    on_disk.sort();
    let mut listed: Vec<String> = BAD.iter().map(|(f, ..)| f.to_string()).collect();
    listed.sort();
    let before = listed.len();
    listed.dedup();
    assert_eq!(listed.len(), before, "a corpus file is listed twice");
    assert_eq!(
        on_disk, listed,
        "every file in tests/specs/bad must be checked, and only those"
    );
    assert!(listed.len() >= 100);
}

#[test]
fn an_unreadable_file_is_a_spec_error() {
    let path = specs_dir("bad").join("does-not-exist.toml");
    let err = load_spec(&path).unwrap_err();
    assert_eq!(err.path, path);
    assert_eq!(
        (err.line, err.column, err.field.as_deref()),
        (None, None, None)
    );
    assert!(
        err.message.starts_with("cannot read the spec file"),
        "{err}"
    );
    assert!(err
        .to_string()
        .starts_with(&format!("{}: ", path.display())));
}

// ---------------------------------------------------------------------------------------------
// File-level inputs, made at run time
// ---------------------------------------------------------------------------------------------

/// A fresh directory for one test's files, removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(test: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("reentry-{test}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Loads `path` on another thread and fails the test if that blocks (a FIFO opened for
/// reading waits for a writer forever).
fn load_within_seconds(path: &Path) -> Result<CampaignSpec, reentry::campaign::spec::SpecError> {
    let (tx, rx) = std::sync::mpsc::channel();
    let p = path.to_path_buf();
    std::thread::spawn(move || {
        let _ = tx.send(load_spec(&p));
    });
    rx.recv_timeout(std::time::Duration::from_secs(20))
        .unwrap_or_else(|_| panic!("loading {} blocked", path.display()))
}

fn assert_file_refused(path: &Path, fragment: &str) {
    let err = load_within_seconds(path).err().unwrap_or_else(|| {
        panic!("{} was accepted", path.display());
    });
    assert_eq!(err.path, path);
    assert_eq!((err.line, err.field.as_deref()), (None, None), "{err}");
    assert!(err.message.contains(fragment), "{err}");
    assert!(err
        .to_string()
        .starts_with(&format!("{}: ", path.display())));
}

#[cfg(unix)]
#[test]
fn a_fifo_is_refused_without_blocking() {
    let dir = Scratch::new("fifo");
    let fifo = dir.0.join("spec.toml");
    let c = std::ffi::CString::new(fifo.as_os_str().as_encoded_bytes()).unwrap();
    assert_eq!(
        unsafe { libc::mkfifo(c.as_ptr(), 0o600) },
        0,
        "mkfifo failed"
    );
    assert_file_refused(&fifo, "not a regular file (a named pipe (FIFO))");
    // Through a symlink too.
    let link = dir.0.join("link.toml");
    std::os::unix::fs::symlink(&fifo, &link).unwrap();
    assert_file_refused(&link, "named pipe");
}

#[cfg(unix)]
#[test]
fn a_device_is_refused() {
    assert_file_refused(
        Path::new("/dev/zero"),
        "not a regular file (a character device)",
    );
}

#[test]
fn a_directory_is_refused() {
    let dir = Scratch::new("dir");
    assert_file_refused(&dir.0, "not a regular file (a directory)");
}

#[test]
fn an_oversized_file_is_refused() {
    let dir = Scratch::new("big");
    let valid = std::fs::read_to_string(specs_dir("good").join("minimal.toml")).unwrap();
    // A valid spec padded with a comment to one byte over 1 MiB, and one exactly at it.
    let pad = |total: usize| {
        let mut t = valid.clone();
        t.push('#');
        t.push_str(&"x".repeat(total - t.len() - 1));
        t.push('\n');
        assert_eq!(t.len(), total);
        t
    };
    let big = dir.0.join("big.toml");
    std::fs::write(&big, pad((1 << 20) + 1)).unwrap();
    assert_file_refused(
        &big,
        "too large: a spec may have at most 1048576 bytes (1 MiB), this one has 1048577 bytes",
    );
    let at_limit = dir.0.join("at-limit.toml");
    std::fs::write(&at_limit, pad(1 << 20)).unwrap();
    load_spec(&at_limit).unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn a_list_longer_than_the_limit_is_refused() {
    let values: Vec<String> = (0..100_001)
        .map(|i| format!("{}", -1.0 - i as f64 * 1e-6))
        .collect();
    let text = format!(
        "name = \"long\"\nseed = 1\nvehicles = [\"sphere-cone-45\"]\n[design]\nkind = \"grid\"\n\
         [factors]\nalpha_deg = -5.0\ngamma_deg = [{}]\n",
        values.join(", ")
    );
    let err = parse_spec(&text, Path::new("long.toml")).unwrap_err();
    assert_eq!(err.field.as_deref(), Some("factors.gamma_deg"), "{err}");
    assert_eq!(err.line, Some(8));
    assert!(
        err.message.contains("lists 100001 values; at most 100000"),
        "{err}"
    );
}

// ---------------------------------------------------------------------------------------------
// Valid specs
// ---------------------------------------------------------------------------------------------

fn good(file: &str) -> CampaignSpec {
    let path = specs_dir("good").join(file);
    load_spec(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn factor(spec: &CampaignSpec, name: FactorName) -> &Factor {
    &spec
        .factors
        .iter()
        .find(|(n, _)| *n == name)
        .unwrap_or_else(|| panic!("no factor {name:?}"))
        .1
}

#[test]
fn every_good_spec_parses() {
    let mut n = 0;
    for entry in std::fs::read_dir(specs_dir("good")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let spec = load_spec(&path).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(spec.source_path, path);
            assert_eq!(spec.source_text, std::fs::read_to_string(&path).unwrap());
            let names: Vec<FactorName> = spec.factors.iter().map(|(n, _)| *n).collect();
            let mut sorted = names.clone();
            sorted.sort_by_key(|n| FactorName::ALL.iter().position(|a| a == n));
            assert_eq!(names, sorted, "{}: factors out of order", path.display());
            assert_eq!(&names[..2], &[FactorName::AlphaDeg, FactorName::GammaDeg]);
            n += 1;
        }
    }
    assert!(n >= 3);
}

#[test]
fn paper_grid_spec_converts_units() {
    let s = good("paper-figs-8-10.toml");
    assert_eq!(s.name, "paper-figs-8-10");
    assert_eq!(s.seed, 20260326);
    assert_eq!(s.design, Design::Grid);

    let names: Vec<&str> = s.vehicles.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "sphere-cone-45",
            "sphere-cone-60",
            "truncated-sphere",
            "my-cone"
        ]
    );
    assert_eq!(s.vehicles[0], builtin("sphere-cone-45").unwrap());
    match s.vehicles[3].shape {
        Shape::SphereCone {
            half_angle_rad,
            nose_radius_m,
            base_radius_m,
        } => {
            close(half_angle_rad, 50.0 * PI / 180.0);
            assert_eq!((nose_radius_m, base_radius_m), (1.2, 2.3));
        }
        other => panic!("{other:?}"),
    }

    // [entry]: km → m; degrees kept exactly as given.
    close(s.entry.altitude_m, 120_000.0);
    close(s.entry.velocity_m_s, 11_000.0);
    assert_eq!(s.entry.heading_deg, 90.0);
    assert_eq!(s.entry.latitude_deg, 28.5);
    assert_eq!(s.entry.longitude_deg, -80.6);
    assert_eq!(s.entry.bank_deg, 0.0);

    // Factors keep their edge units, in FactorName::ALL order.
    assert_eq!(
        s.factors,
        vec![
            (
                FactorName::AlphaDeg,
                Factor::Grid {
                    start: -10.0,
                    stop: 0.0,
                    count: 41
                }
            ),
            (FactorName::GammaDeg, Factor::Values(vec![-7.0, -6.5, -6.0])),
            (FactorName::BankDeg, Factor::Fixed(0.0)),
        ]
    );

    let d = &s.dispersions;
    assert_eq!(
        d.get("density_scale_pct").cloned(),
        Some(Distribution::Normal { mean: 0.0, sd: 5.0 })
    );
    assert_eq!(
        d.get("gamma_deg").cloned(),
        Some(Distribution::Normal {
            mean: 0.0,
            sd: 0.05
        })
    );
    assert_eq!(
        d.get("parachute_cd_pct").cloned(),
        Some(Distribution::Uniform {
            min: -10.0,
            max: 10.0
        })
    );
    let profile = d.density_profile.as_ref().unwrap();
    assert_eq!(profile.sigma_pct[4], (120.0, 15.0));
    assert_eq!(profile.correlation_km, 10.0);

    assert_eq!(
        s.kernel,
        KernelSettings {
            integrator: IntegratorChoice::Adaptive(AdaptiveSettings {
                rtol: 1e-8,
                ..AdaptiveSettings::default()
            }),
            ..KernelSettings::default()
        }
    );
    close(s.kernel.skip_out_altitude_m, 200_000.0);
    assert_eq!(
        s.output,
        OutputSpec {
            batch_size: 4096,
            trajectories: Some(TrajectorySpec {
                every: 0,
                best: true,
                interval_s: 1.0
            }),
        }
    );
}

#[test]
fn monte_carlo_spec_converts_units() {
    let s = good("monte-carlo.toml");
    assert_eq!(s.design, Design::MonteCarlo { samples: 5000 });
    assert_eq!(s.vehicles.len(), 1);
    // Unspecified entry values keep the defaults; given ones are converted.
    close(s.entry.altitude_m, 120_000.0);
    close(s.entry.velocity_m_s, 11_000.0);
    assert_eq!(s.entry.latitude_deg, -12.5);
    assert_eq!(s.entry.heading_deg, NominalEntry::default().heading_deg);

    let names: Vec<FactorName> = s.factors.iter().map(|(n, _)| *n).collect();
    assert_eq!(
        names,
        [
            FactorName::AlphaDeg,
            FactorName::GammaDeg,
            FactorName::AltitudeKm,
            FactorName::MassKg
        ]
    );
    // The altitude factor stays in km.
    assert_eq!(
        factor(&s, FactorName::AltitudeKm),
        &Factor::Values(vec![120.0, 125.0])
    );
    // A truncated normal whose mean lies outside its bounds is allowed.
    assert_eq!(
        factor(&s, FactorName::GammaDeg),
        &Factor::Distribution(Distribution::TruncatedNormal {
            mean: -4.0,
            sd: 0.3,
            min: -6.5,
            max: -5.5
        })
    );

    // density_profile = true: the documented defaults.
    let profile = s.dispersions.density_profile.as_ref().unwrap();
    assert_eq!(
        profile.sigma_pct,
        vec![
            (0.0, 1.0),
            (20.0, 2.0),
            (50.0, 4.0),
            (80.0, 8.0),
            (120.0, 15.0)
        ]
    );
    assert_eq!(profile.correlation_km, 10.0);
    assert_eq!(
        s.dispersions.get("cd_pct").cloned(),
        Some(Distribution::TruncatedNormal {
            mean: 0.0,
            sd: 3.0,
            min: -9.0,
            max: 9.0
        })
    );
    assert_eq!(s.dispersions.get("mass_pct"), None);

    assert_eq!(s.kernel.integrator, IntegratorChoice::Rk4 { dt_s: 0.05 });
    close(s.kernel.skip_out_altitude_m, 180_000.0);
    assert!(!s.kernel.rotating_earth);
    assert_eq!(s.kernel.g_limit, KernelSettings::default().g_limit);
    assert_eq!(s.output.batch_size, 1000);
    assert_eq!(
        s.output.trajectories,
        Some(TrajectorySpec {
            every: 500,
            best: false,
            interval_s: 1.0
        })
    );
}

#[test]
fn minimal_spec_takes_the_defaults() {
    let s = good("minimal.toml");
    assert_eq!(s.description, "");
    assert_eq!(s.entry, NominalEntry::default());
    assert_eq!(s.kernel, KernelSettings::default());
    assert_eq!(s.output, OutputSpec::default());
    assert!(!s.dispersions.any());
    assert_eq!(
        s.factors,
        vec![
            (FactorName::AlphaDeg, Factor::Fixed(-20.0)),
            (FactorName::GammaDeg, Factor::Fixed(-6.13)),
        ]
    );
}

#[test]
fn user_defined_vehicles_are_resolved() {
    let s = good("sobol-custom-vehicles.toml");
    assert_eq!(s.design, Design::Sobol { samples: 1024 });
    let light = &s.vehicles[0];
    let base = builtin("sphere-cone-45").unwrap();
    assert_eq!(light.name, "light-45");
    assert_eq!(light.shape, base.shape);
    assert_eq!(light.mass_kg, 8000.0);
    assert_eq!(light.parachutes.main.fill_time_s, 0.0);
    assert_eq!(light.parachutes.drogue, base.parachutes.drogue);
    assert_eq!(
        s.vehicles[1].shape,
        Shape::Custom {
            c_d: 1.3,
            c_l: 0.35,
            area_m2: 19.6,
            nose_radius_m: 6.0
        }
    );
    let profile = s.dispersions.density_profile.as_ref().unwrap();
    assert_eq!(profile.correlation_km, 6.0);
    assert_eq!(profile.sigma_pct.len(), 5);
    assert_eq!(
        factor(&s, FactorName::BankDeg),
        &Factor::Values(vec![0.0, 30.0, 60.0])
    );
}

// ---------------------------------------------------------------------------------------------
// spec_hash
// ---------------------------------------------------------------------------------------------

fn hash_of(text: &str) -> String {
    parse_spec(text, Path::new("h.toml"))
        .unwrap_or_else(|e| panic!("{e}"))
        .spec_hash()
}

#[test]
fn spec_hash_follows_meaning_not_text() {
    let path = specs_dir("good").join("paper-figs-8-10.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let h = hash_of(&text);
    assert_eq!(h.len(), 32);
    assert!(h
        .chars()
        .all(|c| c.is_ascii_hexdigit() && !c.is_ascii_uppercase()));
    assert_eq!(h, hash_of(&text), "not deterministic");
    // The stored path does not enter it either.
    assert_eq!(h, load_spec(&path).unwrap().spec_hash());

    // Comments, blank lines, description, number spelling: same meaning, same hash.
    let cosmetic = format!("# a new comment at the top\n\n{text}\n# and one at the end\n")
        .replace(
            "description = \"alpha x gamma sweep, three built-in vehicles and a 50-degree cone\"",
            "description = \"a different description\"",
        )
        .replace("altitude_km = 120.0", "altitude_km   =   120")
        .replace("count = 41 }", "count = 41 }   # 0.25 degree steps");
    assert_ne!(cosmetic, text);
    assert_eq!(hash_of(&cosmetic), h);
    // Leaving out a value that equals its default changes nothing either.
    assert_eq!(hash_of(&text.replace("g_limit = 9.0\n", "")), h);

    // Any value change does.
    let changes = [
        ("seed = 20260326", "seed = 20260327"),
        ("count = 41", "count = 40"),
        ("gamma_deg = [-7.0, -6.5, -6.0]", "gamma_deg = [-7.0, -6.5]"),
        ("rtol = 1e-8", "rtol = 1e-9"),
        ("half_angle_deg = 50.0", "half_angle_deg = 51.0"),
        ("latitude_deg = 28.5", "latitude_deg = 28.6"),
        (
            "cd_pct = { distribution = \"normal\", sd = 3.0 }",
            "cd_pct = { distribution = \"normal\", sd = 3.5 }",
        ),
        ("batch_size = 4096", "batch_size = 4095"),
        ("rotating_earth = true", "rotating_earth = false"),
        ("every = 0, best = true", "every = 10, best = true"),
        (
            "vehicles = [\"sphere-cone-45\", \"sphere-cone-60\"",
            "vehicles = [\"sphere-cone-60\", \"sphere-cone-45\"",
        ),
    ];
    for (from, to) in changes {
        assert!(text.contains(from), "{from}");
        let changed = text.replace(from, to);
        assert_ne!(
            hash_of(&changed),
            h,
            "changing `{from}` to `{to}` kept the hash"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// What the expansion flies
// ---------------------------------------------------------------------------------------------

#[test]
fn entry_angles_come_back_in_the_rows_exactly_as_given() {
    use reentry::campaign::expand::Expansion;
    // None of these is a multiple of a binary fraction of π: a round trip through radians
    // would change their last digits (-178.7 came back as -178.70000000000002).
    let text = r#"
name = "degrees"
seed = 1
vehicles = ["sphere-cone-45"]
[entry]
heading_deg = -178.7
latitude_deg = 28.3
longitude_deg = -80.6
bank_deg = 33.3
[design]
kind = "grid"
[factors]
alpha_deg = -3.0
gamma_deg = -6.0
"#;
    let s = parse_spec(text, Path::new("degrees.toml")).unwrap_or_else(|e| panic!("{e}"));
    let x = Expansion::new(&s).case(0).inputs;
    assert_eq!(x.entry_heading_deg, -178.7);
    assert_eq!(x.entry_latitude_deg, 28.3);
    assert_eq!(x.entry_longitude_deg, -80.6);
    assert_eq!(x.bank_deg, 33.3);
}

#[test]
fn huge_angles_are_reduced_modulo_360_before_conversion() {
    use reentry::campaign::expand::Expansion;
    // 1e17 is exact in a double; 10^17 ≡ 0 (mod 40) and ≡ 1 (mod 9), so 10^17 mod 360 = 280.
    let text = r#"
name = "angles"
seed = 3
vehicles = ["sphere-cone-45"]
[entry]
longitude_deg = 1e17
heading_deg = -1e17
[design]
kind = "grid"
[factors]
alpha_deg = -3.0
gamma_deg = -6.0
bank_deg = 1e17
[dispersions]
heading_deg = { distribution = "uniform", min = 0.5, max = 0.5000001 }
density_scale_pct = { distribution = "uniform", min = -99.9, max = -99.8 }
"#;
    let s = parse_spec(text, Path::new("angles.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.entry.longitude_deg, 1e17);
    assert_eq!(s.entry.heading_deg, -1e17);
    let x = Expansion::new(&s).case(0);
    assert_eq!(x.case.bank_rad, 280f64.to_radians());
    assert_eq!(x.case.entry.longitude_rad, 280f64.to_radians());
    // The dispersion is added to the reduced heading, so it is not lost against 1e17.
    let flown = x.case.entry.heading_rad.to_degrees();
    assert!((flown - (-280.0 + 0.5)).abs() < 1e-6, "{flown}");
    // The row keeps the degrees as given.
    assert_eq!(x.inputs.bank_deg, 1e17);
    assert_eq!(x.inputs.entry_longitude_deg, 1e17);
    // No silent floor on the density scale: 1 - 99.9 % .. 1 - 99.8 % is flown as drawn.
    assert!(
        (0.001 - 1e-12..=0.002 + 1e-12).contains(&x.density_scale),
        "{}",
        x.density_scale
    );
}
