//! Apollo's entry guidance as flown (`apollo`, the CMC's entry program): where it lands, across
//! the geometry of its designed range, on an Apollo-like capsule and on the truncated sphere,
//! and whether its status says so. Every miss is recomputed here from the splash point.

use crate::common::haversine_km;
use arrow_array::cast::AsArray;
use arrow_array::types::{Float64Type, Int32Type};
use arrow_array::Array;
use reentry::dynamics::entry::Planet;
use reentry::guidance::apollo::{Apollo, Mode};
use reentry::guidance::{fly_guided, GuidanceSettings, GuidanceStatus, Guided, Law, Target};
use reentry::kernel::control::ActuatorLimits;
use reentry::kernel::{
    simulate_controlled, CaseResult, EntryCase, EntryInterface, EntryVehicle, KernelSettings,
    Status,
};
use reentry::physics::atmosphere::standard_table;
use reentry::physics::vehicle::{builtin, Parachutes, Shape, Vehicle};

const NMI_M: f64 = 1_852.0;

/// A capsule with fixed coefficients, the CM's area and mass (`--vehicle custom --cd 1.29
/// --cl 0.387 --area-m2 12.02 --nose-radius-m 4.69 --mass-kg 5560`: L/D 0.30, β 359 kg/m²).
fn apollo_like(c_l: f64) -> EntryVehicle {
    let v = Vehicle {
        name: "custom".into(),
        shape: Shape::Custom {
            c_d: 1.29,
            c_l,
            area_m2: 12.02,
            nose_radius_m: 4.69,
        },
        mass_kg: 5_560.0,
        cp_max: 2.0,
        parachutes: Parachutes::default(),
    };
    EntryVehicle::at_alpha(&v, 0.0)
}

/// The truncated sphere at α −20° (L/D 0.33, β 336 kg/m²).
fn truncated_sphere() -> EntryVehicle {
    EntryVehicle::at_alpha(&builtin("truncated-sphere").unwrap(), (-20f64).to_radians())
}

/// An entry geometry: latitude, longitude and heading (from east toward north), degrees.
#[derive(Clone, Copy, Debug)]
struct Geometry {
    lat: f64,
    lon: f64,
    heading: f64,
}

/// Due east, north, west (retrograde), south, north-west from 30° N, south-west from 30° S,
/// south from 65° N, north from 65° S, over the north pole, and east across the antimeridian.
const GEOMETRIES: [Geometry; 10] = [
    Geometry {
        lat: 0.0,
        lon: 0.0,
        heading: 0.0,
    },
    Geometry {
        lat: 0.0,
        lon: 0.0,
        heading: 90.0,
    },
    Geometry {
        lat: 0.0,
        lon: 0.0,
        heading: 180.0,
    },
    Geometry {
        lat: 0.0,
        lon: 0.0,
        heading: 270.0,
    },
    Geometry {
        lat: 30.0,
        lon: 0.0,
        heading: 135.0,
    },
    Geometry {
        lat: -30.0,
        lon: 0.0,
        heading: 225.0,
    },
    Geometry {
        lat: 65.0,
        lon: 0.0,
        heading: 270.0,
    },
    Geometry {
        lat: -65.0,
        lon: 0.0,
        heading: 90.0,
    },
    Geometry {
        lat: 65.0,
        lon: 0.0,
        heading: 90.0,
    },
    Geometry {
        lat: 10.0,
        lon: 170.0,
        heading: 0.0,
    },
];

/// What a flight came to: its result, the law's status and reversals, whether it flew the
/// Kepler phase, and the miss recomputed from the splash point (infinite unless landed).
struct Flown {
    result: CaseResult,
    status: GuidanceStatus,
    reversals: u32,
    kepler: bool,
    miss_km: f64,
}

/// Flies `truth` from the paper's entry interface (120 km, 11 km/s, γ −6.13°) at `g` to a
/// target `nmi` down the entry track, the flight computer knowing `onboard`.
fn fly(onboard: EntryVehicle, truth: EntryVehicle, g: Geometry, nmi: f64) -> Flown {
    let entry = EntryInterface {
        latitude_rad: g.lat.to_radians(),
        longitude_rad: g.lon.to_radians(),
        heading_rad: g.heading.to_radians(),
        ..EntryInterface::default()
    };
    let target = Target::along_track(
        entry.latitude_rad,
        entry.longitude_rad,
        entry.heading_rad,
        nmi * NMI_M,
        0.0,
    );
    let case = EntryCase {
        vehicle: truth,
        entry,
        bank_rad: 0.0,
    };
    let kernel = KernelSettings::default();
    let mut law = Apollo::new(
        target,
        onboard,
        Planet::earth(kernel.rotating_earth),
        standard_table(),
        case.bank_rad,
    )
    .with_load_limit(&GuidanceSettings::default(), kernel.g_limit);
    let limits = ActuatorLimits::default();
    let result = simulate_controlled(&case, &kernel, standard_table(), &mut (), &mut law, limits);
    let miss_km = match (result.splash_latitude_deg, result.splash_longitude_deg) {
        (Some(la), Some(lo)) => haversine_km(la, lo, &target),
        _ => f64::INFINITY,
    };
    Flown {
        status: law.status(),
        reversals: law.bank_reversals(),
        kepler: law.flew(Mode::Kepler),
        result,
        miss_km,
    }
}

/// With a perfect onboard model, direct entries of 1,200 to 2,500 nmi at every geometry of the
/// table land within 3 km, `converged`, with at most 10 reversals and under the g limit. Measured
/// 1.1–1.6 km (Apollo-like) and 0.7–1.3 km (truncated sphere), mostly short: the CM's table
/// counts 2.2 NM from 994 ft/s to the splash, and these canopies fly about 1.3 km less.
#[test]
fn direct_entries_land_within_three_kilometres_across_the_geometry() {
    for (name, v) in [
        ("apollo-like", apollo_like(0.387)),
        ("truncated sphere", truncated_sphere()),
    ] {
        for g in GEOMETRIES {
            for nmi in [1_200.0, 2_000.0, 2_500.0] {
                let f = fly(v, v, g, nmi);
                let row = format!("{name}, {g:?}, {nmi} nmi");
                println!(
                    "{row}: {:.3} km, {}, {} reversals, {:.2} g",
                    f.miss_km, f.status, f.reversals, f.result.g_max_entry
                );
                assert_eq!(f.result.status, Status::Landed, "{row}");
                assert!(f.miss_km <= 3.0, "{row}: {} km", f.miss_km);
                assert_eq!(f.status, GuidanceStatus::Converged, "{row}");
                assert!(f.reversals <= 10, "{row}: {} reversals", f.reversals);
                assert!(
                    f.result.g_max_entry < 9.0,
                    "{row}: {} g",
                    f.result.g_max_entry
                );
            }
        }
    }
}

/// A skip to 3,000 nmi at the inertial entry speed Apollo's program was built for (11.0 km/s:
/// the paper's 11 km/s Earth-relative, flown north or south, where the ground adds nothing
/// along the track): HUNTEST's upcontrol, a Kepler phase above the sensible atmosphere, and
/// the final phase on the CM's table bring both capsules within 3 km (measured 0.8–1.5 km).
#[test]
fn skips_at_apollos_entry_speed_fly_the_kepler_phase_to_the_target() {
    for (name, v) in [
        ("apollo-like", apollo_like(0.387)),
        ("truncated sphere", truncated_sphere()),
    ] {
        for (lat, heading) in [(0.0, 90.0), (0.0, 270.0), (30.0, 90.0), (-30.0, 270.0)] {
            let g = Geometry {
                lat,
                lon: 0.0,
                heading,
            };
            let f = fly(v, v, g, 3_000.0);
            let row = format!("{name}, {g:?}");
            println!(
                "{row}: {:.3} km, {}, apogee {:?} km",
                f.miss_km, f.status, f.result.skip_apogee_km
            );
            assert!(f.kepler, "{row}: no Kepler phase");
            assert!(f.result.skip_apogee_km.is_some(), "{row}: no skip");
            assert!(f.miss_km <= 3.0, "{row}: {} km", f.miss_km);
            assert_eq!(f.status, GuidanceStatus::Converged, "{row}");
            assert!(f.reversals <= 10, "{row}: {} reversals", f.reversals);
        }
    }
}

/// `guidance_status` describes the outcome wherever the flown law is taken, in or out of its
/// reach: 1,500, 3,000 and 3,500 nmi at every geometry of the table, both capsules, and a true
/// L/D 17.5 % below the onboard value (LAD). A case is `converged` only when it lands on target
/// (the end-of-guidance prediction leaves out the descent under the open mains, a few hundred
/// metres: within 2 km ± 1 km), and a miss is never called `converged`. Measured: many of these
/// miss (docs/guidance.md, "How far it reaches"): the table holds both kinds.
#[test]
fn converged_means_on_target_across_the_designed_range() {
    let (mut on, mut off) = (0, 0);
    for (name, onboard, truth) in [
        ("apollo-like", apollo_like(0.387), apollo_like(0.387)),
        (
            "apollo-like, L/D −17.5 %",
            apollo_like(0.387),
            apollo_like(0.387 * 0.825),
        ),
        ("truncated sphere", truncated_sphere(), truncated_sphere()),
        ("truncated sphere, L/D −17.5 %", truncated_sphere(), {
            let mut t = truncated_sphere();
            t.c_l *= 0.825;
            t
        }),
    ] {
        for g in GEOMETRIES {
            for nmi in [1_500.0, 3_000.0, 3_500.0] {
                let f = fly(onboard, truth, g, nmi);
                let row = format!("{name}, {g:?}, {nmi} nmi");
                println!("{row}: {:.3} km, {}", f.miss_km, f.status);
                if f.status == GuidanceStatus::Converged {
                    on += 1;
                    assert!(f.miss_km < 3.0, "{row}: converged {} km off", f.miss_km);
                } else {
                    off += 1;
                    assert!(
                        f.miss_km > 1.0,
                        "{row}: {} but {} km off",
                        f.status,
                        f.miss_km
                    );
                }
            }
        }
    }
    assert!(on >= 10 && off >= 10, "{on} converged, {off} not");
}

/// Without lift (L/D 0) or nearly (0.05), onboard and true alike, no target of the designed
/// range can be reached: the law ends at full lift up, `saturated` (or `no_solution`), never
/// `converged`.
#[test]
fn without_lift_the_law_saturates() {
    for c_l in [0.0, 0.05 * 1.29] {
        let v = apollo_like(c_l);
        for g in [GEOMETRIES[0], GEOMETRIES[2], GEOMETRIES[4]] {
            for nmi in [2_000.0, 2_500.0] {
                let f = fly(v, v, g, nmi);
                let row = format!("L/D {:.2}, {g:?}, {nmi} nmi", c_l / 1.29);
                println!("{row}: {:.1} km, {}", f.miss_km, f.status);
                assert!(
                    matches!(
                        f.status,
                        GuidanceStatus::Saturated | GuidanceStatus::NoSolution
                    ),
                    "{row}: {}",
                    f.status
                );
                assert!(f.miss_km > 100.0, "{row}: {} km", f.miss_km);
            }
        }
    }
}

/// A guided case through `fly_guided`, as campaigns fly it: the flown law needs no reference
/// and predicts nothing.
#[test]
fn a_campaign_flies_the_flown_law_without_a_reference() {
    let v = apollo_like(0.387);
    let entry = EntryInterface::default();
    let target = Target::along_track(0.0, 0.0, 0.0, 2_000.0 * NMI_M, 0.0);
    let g = Guided {
        law: Law::of(reentry::guidance::GuidanceLaw::Apollo, None),
        settings: GuidanceSettings::default(),
        limits: ActuatorLimits::default(),
        target,
        onboard: v,
    };
    let case = EntryCase {
        vehicle: v,
        entry,
        bank_rad: 0.0,
    };
    let (r, o) = fly_guided(
        &case,
        &KernelSettings::default(),
        standard_table(),
        &mut (),
        &g,
    );
    assert_eq!(g.law, Law::Apollo);
    assert_eq!(o.guidance_predictions, 0);
    assert_eq!(o.guidance_status, GuidanceStatus::Converged);
    let miss = haversine_km(
        r.splash_latitude_deg.unwrap(),
        r.splash_longitude_deg.unwrap(),
        &target,
    );
    assert!((o.miss_km.unwrap() - miss).abs() < 1e-6, "{o:?} {miss}");
}

/// The misses of the landed cases of a campaign's `cases` table, recomputed from the splash
/// and target columns, with each row's g_max_entry and guidance status.
fn campaign_misses(dir: &std::path::Path) -> Vec<(f64, f64, String)> {
    let mut rows = Vec::new();
    let mut parts: Vec<_> = std::fs::read_dir(dir.join("cases"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "parquet"))
        .collect();
    parts.sort();
    for p in parts {
        for b in reentry::store::parquet::read_parquet(&p).unwrap() {
            let col = |n: &str| {
                b.column_by_name(n)
                    .unwrap()
                    .as_primitive::<Float64Type>()
                    .clone()
            };
            let (la, lo) = (col("splash_latitude_deg"), col("splash_longitude_deg"));
            let (tla, tlo) = (col("target_latitude_deg"), col("target_longitude_deg"));
            let g = col("g_max_entry");
            let st = b
                .column_by_name("guidance_status")
                .unwrap()
                .as_dictionary::<Int32Type>()
                .clone();
            let names = st.values().as_string::<i32>().clone();
            for i in 0..b.num_rows() {
                let t = Target {
                    latitude_rad: tla.value(i).to_radians(),
                    longitude_rad: tlo.value(i).to_radians(),
                };
                let miss = if la.is_null(i) {
                    f64::INFINITY
                } else {
                    haversine_km(la.value(i), lo.value(i), &t)
                };
                let s = names.value(st.keys().value(i) as usize).to_string();
                rows.push((miss, g.value(i), s));
            }
        }
    }
    rows
}

/// The nearest-rank percentile `p` of sorted `x`.
fn percentile(x: &[f64], p: f64) -> f64 {
    let k = ((p / 100.0 * x.len() as f64).ceil() as usize).clamp(1, x.len());
    x[k - 1]
}

/// The stress campaign `campaigns/apollo-stress.toml` (300 cases, density ±30 %, C_D ±10 %,
/// C_L ±15 %, γ ±0.2°, mass ±2 %, uniform, at 2,000 nmi), run by the CLI. Every case lands,
/// none over the 9 g limit, the median is within 1.5 km, and the status says which cases
/// miss. Measured: median 1.31 km, p99 15.8 km, 81 % within 5 km (the acceptance asks p99
/// ≤ 5 km and 99 % within 5 km; the flown law does not meet them: an L/D below LAD, from C_L
/// or C_D, is what it cannot absorb; docs/guidance.md).
#[test]
fn the_stress_campaign() {
    let spec =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("campaigns/apollo-stress.toml");
    let out = crate::common::scratch("apollo", "stress");
    crate::common::run_ok([
        "run".as_ref(),
        "--quiet".as_ref(),
        "--output".as_ref(),
        out.as_os_str(),
        spec.as_os_str(),
    ]);
    let rows = campaign_misses(&out);
    assert_eq!(rows.len(), 300);
    let mut miss: Vec<f64> = rows.iter().map(|r| r.0).collect();
    miss.sort_by(f64::total_cmp);
    let within5 = miss.iter().filter(|&&m| m <= 5.0).count() as f64 / miss.len() as f64;
    println!(
        "median {:.3} km, p99 {:.3} km, max {:.3} km, {:.1} % within 5 km",
        percentile(&miss, 50.0),
        percentile(&miss, 99.0),
        miss[miss.len() - 1],
        100.0 * within5
    );
    assert!(miss.iter().all(|m| m.is_finite()), "every case lands");
    assert!(
        percentile(&miss, 50.0) <= 1.5,
        "median {}",
        percentile(&miss, 50.0)
    );
    for (m, g, s) in &rows {
        assert!(*g < 9.0, "{g} g");
        if s == "converged" {
            assert!(*m < 3.0, "converged {m} km off");
        } else {
            assert!(*m > 1.0, "{s} but {m} km off");
        }
    }
}

/// One factor at a time, 100 cases each at 2,000 nmi on the Apollo-like capsule: the density
/// bias (±30 %) and the entry flight-path angle (±0.2°) keep every case within 2 km (the drag
/// the final phase tracks is sensed; measured 1.5 and 1.5 km at most). C_L ±15 % and C_D
/// ±10 % change the L/D the program assumes (LAD) and reach 12.5 and 5.8 km (measured on the
/// campaign's 300 draws): the status must say so.
#[test]
fn one_factor_at_a_time() {
    use reentry::campaign::expand::Expansion;
    use reentry::campaign::runner::fly_case;
    use reentry::campaign::spec::parse_spec;
    let base = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("campaigns/apollo-stress.toml"),
    )
    .unwrap();
    let head = &base[..base.find("[dispersions]").unwrap()];
    for (factor, bound_km) in [
        (
            "density_scale_pct = { distribution = \"uniform\", min = -30.0, max = 30.0 }",
            Some(2.0),
        ),
        (
            "gamma_deg = { distribution = \"uniform\", min = -0.2, max = 0.2 }",
            Some(2.0),
        ),
        (
            "cl_pct = { distribution = \"uniform\", min = -15.0, max = 15.0 }",
            None,
        ),
        (
            "cd_pct = { distribution = \"uniform\", min = -10.0, max = 10.0 }",
            None,
        ),
    ] {
        let text = format!(
            "{}[dispersions]\n{factor}\n",
            head.replace("samples = 300", "samples = 100")
        );
        let spec = parse_spec(&text, std::path::Path::new("one-factor.toml")).unwrap();
        let exp = Expansion::new(&spec);
        let mut worst: f64 = 0.0;
        for id in 0..exp.total_cases() {
            let (row, _) = fly_case(&exp, &spec, id, false, 1.0);
            let o = row.guidance.unwrap();
            let t = Target {
                latitude_rad: o.target_latitude_deg.to_radians(),
                longitude_rad: o.target_longitude_deg.to_radians(),
            };
            let r = &row.result;
            let miss = haversine_km(
                r.splash_latitude_deg.unwrap(),
                r.splash_longitude_deg.unwrap(),
                &t,
            );
            worst = worst.max(miss);
            if o.guidance_status == GuidanceStatus::Converged {
                assert!(miss < 3.0, "{factor}, case {id}: converged {miss} km off");
            } else {
                assert!(
                    miss > 1.0,
                    "{factor}, case {id}: {} but {miss} km off",
                    o.guidance_status
                );
            }
        }
        println!("{factor}: at most {worst:.3} km");
        if let Some(b) = bound_km {
            assert!(worst <= b, "{factor}: {worst} km");
        }
    }
}
