//! Property tests of validation, sampling and expansion together: for random specs whose
//! distributions lie inside the physical domains (over wide and extreme ranges: sd down to
//! 1e-300, bounds up to ±1.7e308 where the domain allows) the spec is accepted, and every
//! design value, every drawn dispersion and every flown input of every case is finite and
//! inside its domain. And for random truncated normals, the quantile is finite, inside its
//! bounds and non-decreasing in u.

use std::f64::consts::FRAC_PI_2;
use std::path::Path;

use proptest::prelude::*;

use reentry::campaign::expand::Expansion;
use reentry::campaign::sampling::dist::{quantile, support, Z_MAX};
use reentry::campaign::spec::{parse_spec, Distribution, MAX_SIGMA_PCT};

/// A random number in [0, 1) that is often extreme: 10^-k or 1 - 10^-k.
fn knob() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => 0.0f64..1.0,
        1 => (1i32..300).prop_map(|k| 10f64.powi(-k)),
        1 => (1i32..16).prop_map(|k| 1.0 - 10f64.powi(-k)),
        1 => Just(0.0),
    ]
}

/// The knobs, read in turn.
struct Knobs {
    v: Vec<f64>,
    i: usize,
}

impl Knobs {
    fn next(&mut self) -> f64 {
        let k = self.v[self.i % self.v.len()];
        self.i += 1;
        k
    }
    fn choice(&mut self, n: usize) -> usize {
        ((self.next() * n as f64) as usize).min(n - 1)
    }
    /// 10^e, e uniform in [lo, hi].
    fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        10f64.powf(lo + self.next() * (hi - lo))
    }
}

/// A point strictly inside (lo, hi) about a fraction t of the way (the nearest double inside
/// when t is so close to an end that it rounds onto it).
fn inside(lo: f64, hi: f64, t: f64) -> Option<f64> {
    let x = if (hi - lo).is_finite() {
        lo + t * (hi - lo)
    } else {
        lo * (1.0 - t) + hi * t
    };
    let x = x.max(lo.next_up()).min(hi.next_down());
    (x > lo && x < hi).then_some(x)
}

/// A distribution whose draws, as sampled, lie strictly inside (lo, hi).
fn distribution_in(k: &mut Knobs, lo: f64, hi: f64) -> Option<Distribution> {
    let (t1, t2) = (k.next(), k.next());
    let a = inside(lo, hi, t1.min(t2))?;
    let b = inside(lo, hi, t1.max(t2))?.max(a.next_up());
    if b >= hi {
        return None;
    }
    match k.choice(3) {
        0 => Some(Distribution::Uniform { min: a, max: b }),
        1 => {
            // Any mean at all, near or far, and any sd.
            let mean = match k.choice(3) {
                0 => inside(lo, hi, k.next())?,
                1 => a - k.log_uniform(-300.0, 300.0),
                _ => b + k.log_uniform(-300.0, 300.0),
            };
            let sd = k.log_uniform(-300.0, 300.0);
            (mean.is_finite() && sd.is_finite()).then_some(Distribution::TruncatedNormal {
                mean,
                sd,
                min: a,
                max: b,
            })
        }
        _ => {
            let mean = inside(lo, hi, t1)?;
            let room = (mean - lo).min(hi - mean);
            let mut sd = 0.99 * room / Z_MAX * k.log_uniform(-300.0, 0.0);
            // Near an end the rounding of mean ± Z_MAX·sd can still reach it: narrow.
            for _ in 0..60 {
                let (dlo, dhi) = support(&Distribution::Normal { mean, sd });
                if dlo > lo && dhi < hi {
                    break;
                }
                sd /= 2.0;
            }
            let d = Distribution::Normal { mean, sd };
            let (dlo, dhi) = support(&d);
            (sd > 0.0 && sd.is_finite() && dlo > lo && dhi < hi).then_some(d)
        }
    }
}

fn toml(d: &Distribution) -> String {
    match *d {
        Distribution::Uniform { min, max } => {
            format!("{{ distribution = \"uniform\", min = {min:e}, max = {max:e} }}")
        }
        Distribution::Normal { mean, sd } => {
            format!("{{ distribution = \"normal\", mean = {mean:e}, sd = {sd:e} }}")
        }
        Distribution::TruncatedNormal { mean, sd, min, max } => format!(
            "{{ distribution = \"truncated-normal\", mean = {mean:e}, sd = {sd:e}, min = {min:e}, \
             max = {max:e} }}"
        ),
    }
}

/// Heading values (design and dispersion) are kept to this magnitude so that their sum, which
/// the row stores, is finite.
const HEADING_MAX: f64 = 1e307;

/// A random accepted spec and the distributions it was built from.
struct Generated {
    text: String,
    dispersions: Vec<(&'static str, Distribution)>,
    sigma_max_pct: f64,
}

fn generate(k: &mut Knobs, seed: u64) -> Option<Generated> {
    let kind = ["monte-carlo", "latin-hypercube", "sobol"][k.choice(3)];
    let vehicle = ["sphere-cone-45", "sphere-cone-60", "truncated-sphere"][k.choice(3)];
    let samples = 1 + k.choice(6);
    let mut factors = String::new();
    let mut factor = |k: &mut Knobs, name: &str, lo: f64, hi: f64| -> Option<(f64, f64)> {
        let d = distribution_in(k, lo, hi)?;
        factors.push_str(&format!("{name} = {}\n", toml(&d)));
        Some(support(&d))
    };
    factor(k, "alpha_deg", -90.0, 90.0)?;
    let (g_lo, g_hi) = factor(k, "gamma_deg", -90.0, 90.0)?;
    let mut v = (11_000.0, 11_000.0);
    for (name, lo, hi) in [
        ("bank_deg", f64::MIN, f64::MAX),
        ("heading_deg", -HEADING_MAX, HEADING_MAX),
        ("latitude_deg", -90.0, 90.0),
        ("longitude_deg", f64::MIN, f64::MAX),
        ("velocity_m_s", 0.0, 1e5),
        ("altitude_km", 0.0, 1000.0),
        ("mass_kg", 1e-280, 1e6),
    ] {
        if k.next() < 0.5 {
            let range = factor(k, name, lo, hi)?;
            if name == "velocity_m_s" {
                v = range;
            }
        }
    }

    let mut dispersions = Vec::new();
    let mut text = String::new();
    for (name, lo, hi) in [
        ("density_scale_pct", -100.0, 1000.0),
        ("mass_pct", -100.0, 1000.0),
        ("cd_pct", -100.0, 1000.0),
        ("cl_pct", -1000.0, 1000.0),
        ("parachute_cd_pct", -100.0, 1000.0),
        // Additive: the flown value must stay inside the domain too.
        ("gamma_deg", -90.0 - g_lo, 90.0 - g_hi),
        ("velocity_m_s", -v.0, 1e5 - v.1),
        ("heading_deg", -HEADING_MAX, HEADING_MAX),
    ] {
        if k.next() < 0.6 {
            // A hair inside, so that rounding of the limits cannot push a sum onto the edge.
            let (lo, hi) = (lo + 1e-9 * (1.0 + lo.abs()), hi - 1e-9 * (1.0 + hi.abs()));
            let d = distribution_in(k, lo, hi)?;
            text.push_str(&format!("{name} = {}\n", toml(&d)));
            dispersions.push((name, d));
        }
    }
    let mut sigma_max_pct = 0.0f64;
    if k.next() < 0.5 {
        let rows = 1 + k.choice(5);
        let mut alt = 0.0;
        let mut table = Vec::new();
        for _ in 0..rows {
            let sigma = k.next() * MAX_SIGMA_PCT;
            sigma_max_pct = sigma_max_pct.max(sigma);
            table.push(format!("[{alt:e}, {sigma:e}]"));
            alt += 1.0 + k.next() * 100.0;
        }
        text.push_str(&format!(
            "density_profile = {{ sigma_pct = [{}], correlation_km = {:e} }}\n",
            table.join(", "),
            k.log_uniform(-300.0, 300.0)
        ));
    }
    let text = format!(
        "name = \"prop\"\nseed = {seed}\nvehicles = [\"{vehicle}\"]\n[design]\nkind = \"{kind}\"\n\
         samples = {samples}\n[factors]\n{factors}[dispersions]\n{text}[limits]\n\
         skip_out_altitude_km = 1001\n"
    );
    Some(Generated {
        text,
        dispersions,
        sigma_max_pct,
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn accepted_specs_fly_only_physical_cases(
        knobs in prop::collection::vec(knob(), 64),
        seed in any::<u64>(),
    ) {
        let mut k = Knobs { v: knobs, i: 0 };
        // About nine in ten knob vectors make a spec (the rest ask for an empty range).
        let Some(g) = generate(&mut k, seed) else { return Ok(()) };
        let spec = parse_spec(&g.text, Path::new("prop.toml"))
            .map_err(|e| TestCaseError::fail(format!("refused: {e}\n{}", g.text)))?;
        let exp = Expansion::new(&spec);
        for id in 0..exp.total_cases() {
            let x = exp.case(id);
            let (i, c) = (&x.inputs, &x.case);
            let ctx = || format!("case {id} of\n{}\n{i:?}\n{c:?}", g.text);
            // A dispersion's column, which must exist.
            let col = |name: &str| i.dispersion(name).unwrap_or_else(|| panic!("no column {name}"));
            // Design values, each inside its factor's range.
            for (pos, (name, _)) in spec.factors.iter().enumerate() {
                // The row holds design value + draw for these two; taking the draw off again
                // is exact only to rounding.
                let (value, rounding) = match name.key() {
                    "alpha_deg" => (i.alpha_deg, 0.0),
                    "gamma_deg" => (i.gamma_deg, 0.0),
                    "bank_deg" => (i.bank_deg, 0.0),
                    "velocity_m_s" => (
                        i.entry_velocity_m_s - col("d_velocity_m_s"),
                        i.entry_velocity_m_s.abs() + col("d_velocity_m_s").abs(),
                    ),
                    "altitude_km" => (i.entry_altitude_m / 1e3, i.entry_altitude_m / 1e3),
                    "heading_deg" => (
                        i.entry_heading_deg - col("d_heading_deg"),
                        i.entry_heading_deg.abs() + col("d_heading_deg").abs(),
                    ),
                    "latitude_deg" => (i.entry_latitude_deg, 0.0),
                    "longitude_deg" => (i.entry_longitude_deg, 0.0),
                    "mass_kg" => continue, // checked as flown below
                    other => panic!("factor {other} is not checked here: add it"),
                };
                let (lo, hi) = exp.factor_range(pos);
                let slack = 4.0 * f64::EPSILON * rounding;
                prop_assert!(value.is_finite() && value >= lo - slack && value <= hi + slack,
                    "{} = {value} outside [{lo}, {hi}]: {}", name.key(), ctx());
            }
            // Every drawn dispersion inside what its distribution can draw.
            for (name, d) in &g.dispersions {
                let drawn = match *name {
                    "density_scale_pct" => (x.density_scale - 1.0) * 100.0,
                    "mass_pct" => col("d_mass_pct"),
                    "cd_pct" => col("d_cd_pct"),
                    "cl_pct" => col("d_cl_pct"),
                    "parachute_cd_pct" => col("d_parachute_cd_pct"),
                    "gamma_deg" => col("d_gamma_deg"),
                    "velocity_m_s" => col("d_velocity_m_s"),
                    "heading_deg" => col("d_heading_deg"),
                    other => panic!("dispersion {other} is not checked here: add it"),
                };
                let (lo, hi) = support(d);
                let slack = if *name == "density_scale_pct" { 1e-12 * (1.0 + hi.abs()) * 100.0 } else { 0.0 };
                prop_assert!(drawn.is_finite() && drawn >= lo - slack && drawn <= hi + slack,
                    "{name} drew {drawn} outside [{lo}, {hi}]: {}", ctx());
            }
            // The case as flown: finite and physical.
            let e = &c.entry;
            prop_assert!(e.gamma_rad.abs() < FRAC_PI_2 && i.entry_gamma_deg.abs() < 90.0, "γ: {}", ctx());
            prop_assert!(e.velocity_m_s > 0.0 && e.velocity_m_s <= 1e5, "V: {}", ctx());
            prop_assert!(e.altitude_m > 0.0 && e.altitude_m <= 1e6, "h: {}", ctx());
            prop_assert!(e.latitude_rad.abs() < FRAC_PI_2, "latitude: {}", ctx());
            for angle in [e.heading_rad, e.longitude_rad, c.bank_rad] {
                prop_assert!(angle.abs() < 2.0 * std::f64::consts::TAU, "angle {angle}: {}", ctx());
            }
            prop_assert!(i.entry_heading_deg.is_finite() && i.entry_longitude_deg.is_finite()
                && i.bank_deg.is_finite(), "row angles: {}", ctx());
            let ev = &c.vehicle;
            prop_assert!(ev.mass_kg > 0.0 && ev.mass_kg.is_finite(), "mass: {}", ctx());
            prop_assert!(ev.c_d > 0.0 && ev.c_d.is_finite() && ev.c_l.is_finite(), "C_D, C_L: {}", ctx());
            for chute in [ev.drogue, ev.main] {
                prop_assert!(chute.cd_area_m2 > 0.0 && chute.cd_area_m2.is_finite(), "chute: {}", ctx());
            }
            prop_assert!(i.ballistic_coefficient_kg_m2 > 0.0 && i.ballistic_coefficient_kg_m2.is_finite(),
                "β: {}", ctx());
            prop_assert!(x.density_scale > 0.0 && x.density_scale.is_finite(), "scale: {}", ctx());
            // The density profile: |δ_k| ≤ 0.01 σ_max Z_MAX (1 + √(2k)) (gauss_markov), so
            // exp(δ) is finite and positive.
            if let Some(nodes) = &x.density_profile {
                for (n, &delta) in nodes.iter().enumerate() {
                    let bound = 0.01 * g.sigma_max_pct * Z_MAX * (1.0 + (2.0 * n as f64).sqrt());
                    prop_assert!(delta.is_finite() && delta.abs() <= bound * (1.0 + 1e-6),
                        "δ[{n}] = {delta} beyond {bound}: {}", ctx());
                    prop_assert!(delta.exp() > 0.0 && delta.exp().is_finite(), "exp δ: {}", ctx());
                }
            }
        }
    }

    #[test]
    fn truncated_quantile_is_finite_bounded_and_monotone(
        mean_exp in -300.0f64..308.0,
        mean_sign in prop::bool::ANY,
        sd_exp in -300.0f64..300.0,
        bounds in (-308.0f64..308.0, -308.0f64..308.0, prop::bool::ANY, prop::bool::ANY),
        mut us in prop::collection::vec(knob(), 24),
    ) {
        let mean = if mean_sign { 1.0 } else { -1.0 } * 10f64.powf(mean_exp).min(f64::MAX);
        let sd = 10f64.powf(sd_exp);
        let (e1, e2, s1, s2) = bounds;
        let x1 = if s1 { 1.0 } else { -1.0 } * 10f64.powf(e1).min(f64::MAX);
        let x2 = if s2 { 1.0 } else { -1.0 } * 10f64.powf(e2).min(f64::MAX);
        prop_assume!(x1 != x2);
        let (min, max) = (x1.min(x2), x1.max(x2));
        let d = Distribution::TruncatedNormal { mean, sd, min, max };
        us.extend([0.0, 1.0, 0.5]);
        us.sort_by(f64::total_cmp);
        let mut last = f64::NEG_INFINITY;
        for &u in &us {
            let x = quantile(&d, u);
            prop_assert!(x.is_finite() && x >= min && x <= max, "{d:?} at u = {u}: {x}");
            prop_assert!(x >= last, "{d:?}: not monotone at u = {u}: {x} after {last}");
            last = x;
        }
    }
}
