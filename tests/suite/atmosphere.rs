//! Atmosphere models against the reference CSVs in `tests/data/` (third-party implementations,
//! copied from `shared/reference/` with their provenance), the standards' defining
//! constants and analytic properties; the table against the exact composite model.

use reentry::physics::atmosphere::{
    self, geometric_m, geopotential_m, standard_breakpoints_m, standard_slopes, standard_state,
    standard_table, ussa1962, ussa1976, AirState, AtmosphereTable, BLEND_END_M, BLEND_START_M,
    BOTTOM_M, DEFAULT_SPACING_M, TOP_M,
};

const CSV_1976: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/ussa1976.csv"
));
const CSV_1962: &str = include_str!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/ussa1962.csv"
));

// Defining constants of the standards (not taken from the crate, so the tests check them too).
const R_STAR: f64 = 8314.32;
const M0: f64 = 28.9644;
const G0: f64 = 9.80665;
const R0: f64 = 6_356_766.0;

/// A parsed reference CSV: `#` lines are comments, the first other line is the header, empty
/// fields are missing values.
struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<Option<f64>>>,
    comments: Vec<String>,
}

impl Csv {
    fn parse(text: &str) -> Self {
        let mut header = Vec::new();
        let mut rows = Vec::new();
        let mut comments = Vec::new();
        for line in text.lines().map(str::trim).filter(|l| !l.is_empty()) {
            if let Some(c) = line.strip_prefix('#') {
                comments.push(c.trim().to_string());
            } else if header.is_empty() {
                header = line.split(',').map(|s| s.trim().to_string()).collect();
            } else {
                let row: Vec<Option<f64>> = line
                    .split(',')
                    .map(|s| {
                        let s = s.trim();
                        (!s.is_empty()).then(|| s.parse().expect("number in CSV"))
                    })
                    .collect();
                assert_eq!(row.len(), header.len(), "ragged CSV row: {line}");
                rows.push(row);
            }
        }
        assert!(!rows.is_empty(), "no data rows");
        Self {
            header,
            rows,
            comments,
        }
    }

    fn col(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("column {name} missing"))
    }

    fn get(&self, row: usize, name: &str) -> Option<f64> {
        self.rows[row][self.col(name)]
    }
}

fn rel(got: f64, want: f64) -> f64 {
    (got / want - 1.0).abs()
}

#[track_caller]
fn check(what: &str, z: f64, got: f64, want: f64, tol: f64) {
    let e = rel(got, want);
    assert!(
        e < tol,
        "{what} at z = {z} m: got {got}, want {want} (rel. error {e:.3e} >= {tol:.0e})"
    );
}

/// Checks T, p, ρ and (if given) a of `s` against one CSV column group.
#[track_caller]
fn check_group(model: &str, s: &AirState, csv: &Csv, row: usize, prefix: &str, tols: [f64; 4]) {
    let z = csv.get(row, "z_m").unwrap();
    let names = ["T_K", "p_Pa", "rho_kgm3", "a_ms"];
    let got = [
        s.temperature_k,
        s.pressure_pa,
        s.density_kg_m3,
        s.speed_of_sound_m_s,
    ];
    for i in 0..4 {
        let name = format!("{prefix}_{}", names[i]);
        if !csv.header.contains(&name) {
            // The one column the sources do not publish: pyatmos gives no speed of sound. Any
            // other missing column is a broken reference file, not a check to skip.
            assert_eq!(
                name, "pyatmos_a_ms",
                "column {name} is missing from the reference CSV"
            );
            continue;
        }
        if let Some(want) = csv.get(row, &name) {
            check(&format!("{model} vs {name}"), z, got[i], want, tols[i]);
        }
    }
}

fn speed_of_sound(t: f64) -> f64 {
    (1.4 * R_STAR / M0 * t).sqrt()
}

const TOL: f64 = 1e-4;

// --- US Standard Atmosphere 1976 -----------------------------------------------------------

#[test]
fn ussa1976_matches_all_reference_groups_up_to_86_km() {
    let csv = Csv::parse(CSV_1976);
    let mut rows = 0;
    for r in 0..csv.rows.len() {
        let z = csv.get(r, "z_m").unwrap();
        if z > 86_000.0 {
            continue; // the lower-atmosphere model ends at 86 km
        }
        rows += 1;
        let s = ussa1976::state(z);
        check_group("ussa1976", &s, &csv, r, "ussa1976", [TOL; 4]);
        check_group("ussa1976", &s, &csv, r, "fluids", [TOL; 4]);
        // ambiance is empty above 81 km.
        check_group("ussa1976", &s, &csv, r, "ambiance", [TOL; 4]);
        // pyatmos's p and ρ drift steadily below the other three implementations (by 4.9e-5 at
        // 32 km, 1.0e-4 at 47–50 km, 4.5e-4 at 86 km); its temperature agrees everywhere.
        let pyatmos_tol = if z <= 40_000.0 { TOL } else { 5e-4 };
        check_group(
            "ussa1976",
            &s,
            &csv,
            r,
            "pyatmos",
            [TOL, pyatmos_tol, pyatmos_tol, TOL],
        );
    }
    assert!(rows >= 21, "expected the 0–86 km rows, found {rows}");
}

#[test]
fn composite_and_table_match_1976_below_the_blend() {
    let csv = Csv::parse(CSV_1976);
    let table = standard_table();
    let mut rows = 0;
    for r in 0..csv.rows.len() {
        let z = csv.get(r, "z_m").unwrap();
        if z >= BLEND_START_M {
            continue;
        }
        rows += 1;
        for (name, s) in [
            ("standard_state", standard_state(z)),
            ("table", table.state(z)),
        ] {
            check_group(name, &s, &csv, r, "ussa1976", [TOL; 4]);
            check_group(name, &s, &csv, r, "fluids", [TOL; 4]);
            check_group(name, &s, &csv, r, "ambiance", [TOL; 4]);
        }
    }
    assert!(rows >= 18, "expected the 0–71 km rows, found {rows}");
}

#[test]
fn ussa1976_defining_constants() {
    let s = ussa1976::state(0.0);
    assert_eq!(s.temperature_k, 288.15);
    check("p0", 0.0, s.pressure_pa, 101_325.0, 1e-13);
    check(
        "rho0",
        0.0,
        s.density_kg_m3,
        101_325.0 * M0 / (R_STAR * 288.15),
        1e-13,
    );
    check(
        "a0",
        0.0,
        s.speed_of_sound_m_s,
        speed_of_sound(288.15),
        1e-13,
    );

    // Base temperatures from T0 and the lapse rates, at the geopotential bases.
    let bases = [
        (11_000.0, 216.65),
        (20_000.0, 216.65),
        (32_000.0, 228.65),
        (47_000.0, 270.65),
        (51_000.0, 270.65),
        (71_000.0, 214.65),
        (84_852.0, 186.946),
    ];
    for (h, t) in bases {
        let z = R0 * h / (R0 - h);
        check("1976 base T", z, ussa1976::state(z).temperature_k, t, 1e-12);
    }

    // Isothermal 11–20 km′: p ratio exp(−g0 M0 ΔH / (R* T)).
    let (z11, z20) = (R0 * 11e3 / (R0 - 11e3), R0 * 20e3 / (R0 - 20e3));
    let ratio = ussa1976::state(z20).pressure_pa / ussa1976::state(z11).pressure_pa;
    check(
        "isothermal p ratio",
        z20,
        ratio,
        (-G0 * M0 * 9_000.0 / (R_STAR * 216.65)).exp(),
        1e-12,
    );

    // Lapse layer 0–11 km′: p/p0 = (T/T0)^(−g0 M0/(R* L)).
    let p11 = ussa1976::state(z11).pressure_pa;
    let want = 101_325.0 * (216.65_f64 / 288.15).powf(G0 * M0 / (R_STAR * 6.5e-3));
    check("gradient-layer p", z11, p11, want, 1e-12);

    // Isothermal layer slope: d ln ρ/dz = −g(z) M0/(R* T).
    let z = 15_000.0;
    let g = G0 * (R0 / (R0 + z)).powi(2);
    let slope = ussa1976::slopes(z);
    check(
        "isothermal slope",
        z,
        slope.dln_rho_dz,
        -g * M0 / (R_STAR * 216.65),
        1e-12,
    );
    assert_eq!(slope.dt_dz, 0.0);

    // Geopotential conversion round-trips.
    for h in [0.0, 11e3, 84_852.0, 500e3] {
        assert!((geopotential_m(geometric_m(h)) - h).abs() < 1e-6);
    }
}

// --- US Standard Atmosphere 1962 -----------------------------------------------------------

#[test]
fn ussa1962_composite_and_table_match_reference_rows() {
    let csv = Csv::parse(CSV_1962);
    let table = standard_table();
    assert!(csv.rows.len() >= 10);
    for r in 0..csv.rows.len() {
        let z = csv.get(r, "z_m").unwrap();
        let t = csv.get(r, "coesa62_T_or_TM_K").unwrap();
        let p = csv.get(r, "coesa62_p_Pa").unwrap();
        let rho = csv.get(r, "coesa62_rho_kgm3").unwrap();
        for (name, s) in [
            ("ussa1962", ussa1962::state(z)),
            ("standard_state", standard_state(z)),
            ("table", table.state(z)),
        ] {
            check(&format!("{name} T"), z, s.temperature_k, t, TOL);
            check(&format!("{name} p"), z, s.pressure_pa, p, TOL);
            check(&format!("{name} rho"), z, s.density_kg_m3, rho, TOL);
            check(
                &format!("{name} a"),
                z,
                s.speed_of_sound_m_s,
                speed_of_sound(t),
                TOL,
            );
        }
    }
}

#[test]
fn ussa1962_reproduces_published_layer_bases() {
    let csv = Csv::parse(CSV_1962);
    let bases: Vec<Vec<f64>> = csv
        .comments
        .iter()
        .filter_map(|c| c.strip_prefix("base,"))
        .map(|b| b.split(',').map(|x| x.trim().parse().unwrap()).collect())
        .collect();
    assert_eq!(
        bases.len(),
        6,
        "base rows at 79.994, 90, 100, 110, 120, 150 km"
    );
    for b in bases {
        let (zb, hb, tb, pb, rhob) = (b[0] * 1e3, b[1] * 1e3, b[2], b[3], b[4]);
        // The published Zb and Hb are rounded to the metre and convert into each other to 1.1 m.
        assert!((geopotential_m(zb) - hb).abs() < 1.5, "Hb at {zb}");
        let s = ussa1962::state(zb);
        check("1962 base T_M", zb, s.temperature_k, tb, 1e-5);
        check("1962 base p", zb, s.pressure_pa, pb, TOL);
        check("1962 base rho", zb, s.density_kg_m3, rhob, TOL);
    }
}

#[test]
fn ussa1962_defining_constants() {
    // T_M at the geometric bases from 180.65 K at 90 km and the gradients (K/km).
    let gradients = [
        (90.0, 3.0),
        (100.0, 5.0),
        (110.0, 10.0),
        (120.0, 20.0),
        (150.0, 15.0),
        (160.0, 10.0),
        (170.0, 7.0),
        (190.0, 5.0),
        (230.0, 4.0),
        (300.0, 3.3),
        (400.0, 2.6),
        (500.0, 1.7),
        (600.0, 1.1),
    ];
    let mut t = 180.65;
    for (i, &(zb, l)) in gradients.iter().enumerate() {
        let z = zb * 1e3;
        check(
            "1962 T_M base",
            z,
            ussa1962::state(z).temperature_k,
            t,
            1e-12,
        );
        let mid = z + 1e3;
        check(
            "1962 gradient",
            mid,
            ussa1962::slopes(mid).dt_dz,
            l * 1e-3,
            1e-9,
        );
        let top = gradients.get(i + 1).map_or(700.0, |g| g.0);
        t += l * (top - zb);
    }
    check(
        "1962 T_M at 700 km",
        TOP_M,
        ussa1962::state(TOP_M).temperature_k,
        t,
        1e-12,
    );
    // The isothermal layer from 79 km′ to 90 km and the 79 km′ base from the standard.
    let z79 = R0 * 79e3 / (R0 - 79e3);
    assert_eq!(ussa1962::state(z79).temperature_k, 180.65);
    check(
        "1962 p at 79 km′",
        z79,
        ussa1962::state(z79).pressure_pa,
        1.0377,
        1e-12,
    );
    let ratio = ussa1962::state(85e3).pressure_pa / ussa1962::state(82e3).pressure_pa;
    let dh = R0 * 85e3 / (R0 + 85e3) - R0 * 82e3 / (R0 + 82e3);
    check(
        "1962 isothermal ratio",
        85e3,
        ratio,
        (-G0 * M0 * dh / (R_STAR * 180.65)).exp(),
        1e-12,
    );
    // In a geometric layer: d ln ρ/dz = −g(z) M0/(R* T_M) − L/T_M.
    let z = 130e3;
    let s = ussa1962::state(z);
    let g = G0 * (R0 / (R0 + z)).powi(2);
    let want = -g * M0 / (R_STAR * s.temperature_k) - 20e-3 / s.temperature_k;
    check("1962 slope", z, ussa1962::slopes(z).dln_rho_dz, want, 1e-12);
}

// --- Composite: blend, continuity, monotonicity, continuation --------------------------------

#[test]
fn composite_is_exact_outside_the_blend() {
    for z in [-5e3, 0.0, 30e3, 74_999.0] {
        assert_eq!(standard_state(z), ussa1976::state(z));
    }
    for z in [80e3, 80_001.0, 150e3, 699e3, 800e3] {
        assert_eq!(standard_state(z), ussa1962::state(z));
    }
}

#[test]
fn composite_is_c1_at_the_blend_ends() {
    let d = 1e-3; // 1 mm
    let ln_rho = |z: f64| standard_state(z).density_kg_m3.ln();
    let temp = |z: f64| standard_state(z).temperature_k;
    for z0 in [BLEND_START_M, BLEND_END_M] {
        let (lo, hi) = (standard_state(z0 - d), standard_state(z0 + d));
        check("rho across", z0, hi.density_kg_m3, lo.density_kg_m3, 1e-6);
        check("p across", z0, hi.pressure_pa, lo.pressure_pa, 1e-6);
        check("T across", z0, hi.temperature_k, lo.temperature_k, 1e-7);
        check(
            "a across",
            z0,
            hi.speed_of_sound_m_s,
            lo.speed_of_sound_m_s,
            1e-7,
        );

        let left = (ln_rho(z0 - d) - ln_rho(z0 - 2.0 * d)) / d;
        let right = (ln_rho(z0 + 2.0 * d) - ln_rho(z0 + d)) / d;
        check("d ln rho/dz across", z0, right, left, 1e-5);
        let analytic = standard_slopes(z0);
        check("d ln rho/dz analytic", z0, analytic.dln_rho_dz, left, 1e-5);

        let left_t = (temp(z0 - d) - temp(z0 - 2.0 * d)) / d;
        let right_t = (temp(z0 + 2.0 * d) - temp(z0 + d)) / d;
        assert!(
            (left_t - right_t).abs() < 1e-7,
            "dT/dz at {z0}: {left_t} vs {right_t}"
        );
        assert!((analytic.dt_dz - left_t).abs() < 1e-7);
    }
    // At the ends the composite is the exact model of each side, whose values differ by 8 % in ρ.
    let csv = Csv::parse(CSV_1962);
    check(
        "T at 80 km",
        80e3,
        standard_state(80e3).temperature_k,
        180.65,
        1e-12,
    );
    check(
        "rho at 80 km",
        80e3,
        standard_state(80e3).density_kg_m3,
        csv.get(0, "coesa62_rho_kgm3").unwrap(),
        TOL,
    );
}

#[test]
fn composite_is_continuous_at_every_breakpoint() {
    for b in standard_breakpoints_m() {
        let (lo, hi) = (standard_state(b - 1e-3), standard_state(b + 1e-3));
        check(
            "rho across breakpoint",
            b,
            hi.density_kg_m3,
            lo.density_kg_m3,
            1e-6,
        );
        check(
            "p across breakpoint",
            b,
            hi.pressure_pa,
            lo.pressure_pa,
            1e-6,
        );
        check(
            "T across breakpoint",
            b,
            hi.temperature_k,
            lo.temperature_k,
            1e-7,
        );
    }
}

/// −5 km … 200 km every 7.3 m, then every 73 m to 700 km, then every 730 m to 1000 km, plus
/// every breakpoint and points just around it.
fn dense_grid() -> Vec<f64> {
    let mut z = Vec::new();
    let mut push_range = |lo: f64, hi: f64, step: f64| {
        let n = ((hi - lo) / step) as usize;
        z.extend((0..n).map(|i| lo + i as f64 * step));
    };
    push_range(BOTTOM_M, 200e3, 7.3);
    push_range(200e3, TOP_M, 73.0);
    push_range(TOP_M, 1_000e3, 730.0);
    for b in standard_breakpoints_m() {
        z.extend([b - 1.0, b - 1e-3, b, b + 1e-3, b + 1.0]);
    }
    z.retain(|&z| z >= BOTTOM_M);
    z.sort_by(f64::total_cmp);
    z.dedup();
    z
}

#[test]
fn density_strictly_decreasing() {
    let table = standard_table();
    let grid = dense_grid();
    for w in grid.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (ea, eb) = (
            standard_state(a).density_kg_m3,
            standard_state(b).density_kg_m3,
        );
        assert!(
            eb < ea,
            "exact density not decreasing between {a} and {b}: {ea} -> {eb}"
        );
        let (ta, tb) = (table.density(a), table.density(b));
        assert!(
            tb < ta,
            "table density not decreasing between {a} and {b}: {ta} -> {tb}"
        );
    }
    // Far beyond the top it keeps falling and stays positive.
    let far = [TOP_M, 1_500e3, 3_000e3, 5_000e3];
    for w in far.windows(2) {
        assert!(standard_state(w[1]).density_kg_m3 < standard_state(w[0]).density_kg_m3);
        assert!(table.density(w[1]) < table.density(w[0]));
        assert!(table.density(w[1]) > 0.0);
    }
}

#[test]
fn continuation_above_the_top_is_exponential_and_smooth() {
    let top = standard_state(TOP_M);
    // T held.
    assert_eq!(standard_state(900e3).temperature_k, top.temperature_k);
    // Constant scale height: equal steps give equal density ratios.
    let r1 = standard_state(800e3).density_kg_m3 / standard_state(700e3).density_kg_m3;
    let r2 = standard_state(900e3).density_kg_m3 / standard_state(800e3).density_kg_m3;
    check("constant scale height", 900e3, r2, r1, 1e-10);
    // Slope continuous at the top.
    let ln_rho = |z: f64| standard_state(z).density_kg_m3.ln();
    let d = 1e-3;
    let left = (ln_rho(TOP_M - d) - ln_rho(TOP_M - 2.0 * d)) / d;
    let right = (ln_rho(TOP_M + 2.0 * d) - ln_rho(TOP_M + d)) / d;
    check("slope at top", TOP_M, right, left, 1e-5);
    // Gas law holds there too.
    let s = standard_state(1_000e3);
    check(
        "gas law",
        1_000e3,
        s.pressure_pa,
        s.density_kg_m3 * R_STAR / M0 * s.temperature_k,
        1e-12,
    );
}

// --- Table -----------------------------------------------------------------------------------

/// Largest relative error of `table` against the exact composite on the dense grid:
/// (ρ, speed of sound, T, p).
fn table_errors(table: &AtmosphereTable) -> [(f64, f64); 4] {
    let mut worst = [(0.0, 0.0); 4];
    for z in dense_grid() {
        let e = standard_state(z);
        let s = table.state(z);
        let (rho, a) = table.density_and_sound_speed(z);
        assert_eq!(rho, table.density(z));
        assert_eq!((rho, a), (s.density_kg_m3, s.speed_of_sound_m_s));
        let errs = [
            rel(rho, e.density_kg_m3),
            rel(a, e.speed_of_sound_m_s),
            rel(s.temperature_k, e.temperature_k),
            rel(s.pressure_pa, e.pressure_pa),
        ];
        for (w, err) in worst.iter_mut().zip(errs) {
            if err > w.0 {
                *w = (err, z);
            }
        }
    }
    worst
}

#[test]
fn table_error_below_1e5_everywhere() {
    let table = standard_table();
    assert_eq!(table.spacing_m(), DEFAULT_SPACING_M);
    let [rho, a, t, p] = table_errors(table);
    eprintln!(
        "table max rel. error: rho {:.2e} at {} m, a {:.2e} at {} m, T {:.2e}, p {:.2e}",
        rho.0, rho.1, a.0, a.1, t.0, p.0
    );
    assert!(rho.0 < 1e-5, "rho error {:.3e} at {} m", rho.0, rho.1);
    assert!(a.0 < 1e-5, "speed of sound error {:.3e} at {} m", a.0, a.1);
    assert!(t.0 < 2e-5 && p.0 < 3e-5, "T {:.3e}, p {:.3e}", t.0, p.0);
}

#[test]
fn table_is_exact_at_nodes_and_converges() {
    let table = standard_table();
    for b in standard_breakpoints_m() {
        let e = standard_state(b);
        check("node rho", b, table.density(b), e.density_kg_m3, 1e-13);
    }
    // Fourth-order convergence: halving the spacing cuts the error by about 16.
    let coarse = table_errors(&AtmosphereTable::with_spacing(2.0 * DEFAULT_SPACING_M))[0].0;
    let fine = table_errors(table)[0].0;
    let ratio = coarse / fine;
    assert!((8.0..32.0).contains(&ratio), "convergence ratio {ratio}");
}

#[test]
fn table_range_and_out_of_range_behaviour() {
    let table = standard_table();
    assert_eq!(table.bottom_m(), BOTTOM_M);
    assert_eq!(table.top_m(), TOP_M);
    assert!(table.bottom_m() <= -5_000.0 && table.top_m() >= 700_000.0);
    // Below the bottom: the bottom state.
    assert_eq!(table.state(-50e3), table.state(BOTTOM_M));
    assert_eq!(table.density(f64::NEG_INFINITY), table.density(BOTTOM_M));
    // Above the top: the composite's own continuation.
    for z in [TOP_M + 1.0, 850e3, 2_000e3] {
        let (e, s) = (standard_state(z), table.state(z));
        check("rho above top", z, s.density_kg_m3, e.density_kg_m3, 1e-12);
        check(
            "a above top",
            z,
            s.speed_of_sound_m_s,
            e.speed_of_sound_m_s,
            1e-12,
        );
    }
    assert_eq!(table.density(f64::INFINITY), 0.0);
    assert!(table.density(f64::NAN).is_nan());
    assert!(table.density_and_sound_speed(f64::NAN).1.is_nan());
}

#[test]
fn table_is_shared_and_thread_safe() {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<AtmosphereTable>();
    assert!(std::ptr::eq(standard_table(), atmosphere::standard_table()));
    let table = standard_table();
    let serial: Vec<f64> = (0..1000).map(|i| table.density(i as f64 * 97.0)).collect();
    std::thread::scope(|s| {
        let handles: Vec<_> = (0..4)
            .map(|_| {
                s.spawn(|| {
                    let t = standard_table();
                    (0..1000)
                        .map(|i| t.density(i as f64 * 97.0))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        for h in handles {
            assert_eq!(h.join().unwrap(), serial);
        }
    });
}

#[test]
#[should_panic(expected = "finite and positive")]
fn table_rejects_bad_spacing() {
    let _ = AtmosphereTable::with_spacing(0.0);
}

/// The table reports its kinks where the standards put them: the 1976 layer bases at 11, 20,
/// 32, 47, 51 and 71 km geopotential (z = r₀H / (r₀ − H), r₀ = 6,356,766 m), the ends of the
/// 1976–1962 blend at 75 and 80 km, and the 1962 bases above.
#[test]
fn the_table_reports_the_standards_layer_boundaries_as_kinks() {
    let kinks = reentry::physics::atmosphere::standard_table().kinks_m();
    let r0 = 6_356_766.0;
    for h_km in [11.0, 20.0, 32.0, 47.0, 51.0, 71.0] {
        let h: f64 = h_km * 1e3;
        let z = r0 * h / (r0 - h);
        assert!(
            kinks.iter().any(|&k| (k - z).abs() < 0.5),
            "no kink at {z} m (H = {h_km} km) in {kinks:?}"
        );
    }
    for z in [75e3, 80e3, 90e3, 100e3, 110e3] {
        assert!(
            kinks.iter().any(|&k| (k - z).abs() < 0.5),
            "no kink at {z} m"
        );
    }
    assert!(kinks.windows(2).all(|w| w[0] < w[1]), "not ascending");
}
