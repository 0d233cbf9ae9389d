//! Closed-loop guidance: the predictor-corrector flies the capsule to targets it can reach,
//! seeing only the nominal models, the state and its sensors.

use crate::common::haversine_km;
use reentry::guidance::geo::destination;
use reentry::guidance::{
    fly_guided, GuidanceSettings, GuidanceStatus, Guided, Law, ReferenceInputs, Target,
};
use reentry::kernel::control::ActuatorLimits;
use reentry::kernel::{
    simulate, CaseResult, EntryCase, EntryInterface, EntryVehicle, KernelSettings, Status,
};
use reentry::physics::atmosphere::standard_table;
use reentry::physics::constants::EARTH_RADIUS_M;
use reentry::physics::density::DensityModel;
use reentry::physics::vehicle::builtin;

/// The truth atmosphere of a dispersed case: the standard one, denser by a factor.
struct Denser(f64);

impl DensityModel for Denser {
    fn density(&self, h: f64) -> f64 {
        self.0 * standard_table().density(h)
    }
    fn density_and_sound_speed(&self, h: f64) -> (f64, f64) {
        let (r, a) = standard_table().density_and_sound_speed(h);
        (self.0 * r, a)
    }
    fn kinks_m(&self) -> &[f64] {
        standard_table().kinks_m()
    }
}

/// The truncated sphere at α −20° (L/D 0.33) from the paper's entry interface, due east.
fn case() -> EntryCase {
    EntryCase {
        vehicle: EntryVehicle::at_alpha(
            &builtin("truncated-sphere").unwrap(),
            (-20f64).to_radians(),
        ),
        entry: EntryInterface::default(),
        bank_rad: 0.0,
    }
}

/// A target `down_km` along the entry heading (due east on the equator) and `cross_km` to
/// its right (south).
fn target(down_km: f64, cross_km: f64) -> Target {
    let (lat, lon) = destination(
        0.0,
        0.0,
        std::f64::consts::FRAC_PI_2,
        down_km * 1e3 / EARTH_RADIUS_M,
    );
    let (lat, lon) = destination(
        lat,
        lon,
        std::f64::consts::PI,
        cross_km * 1e3 / EARTH_RADIUS_M,
    );
    Target {
        latitude_rad: lat,
        longitude_rad: lon,
    }
}

/// Flies to `t` over `truth`: the result, the law's status and the miss in km (infinite
/// unless landed).
fn fly<D: DensityModel>(truth: &D, t: Target) -> (CaseResult, GuidanceStatus, f64) {
    fly_from(truth, t, case(), GuidanceSettings::default())
}

/// As [`fly`], from the case `c` under the law's settings `gs`.
fn fly_from<D: DensityModel>(
    truth: &D,
    t: Target,
    c: EntryCase,
    gs: GuidanceSettings,
) -> (CaseResult, GuidanceStatus, f64) {
    // The law is built with the nominal vehicle and the standard atmosphere, whatever the
    // truth flies.
    let g = Guided {
        law: Law::PredictorCorrector,
        settings: gs,
        limits: ActuatorLimits::default(),
        target: t,
        onboard: c.vehicle,
    };
    let (r, outcome) = fly_guided(&c, &KernelSettings::default(), truth, &mut (), &g);
    (
        r,
        outcome.guidance_status,
        outcome.miss_km.unwrap_or(f64::INFINITY),
    )
}

#[test]
fn direct_entries_land_within_a_kilometre_of_their_targets() {
    // Measured: 0.18–0.77 km, with g_max_entry 5.5–8.6 g.
    for down in [2_000.0, 3_000.0, 4_500.0] {
        for cross in [0.0, 100.0, -100.0] {
            let (r, status, miss) = fly(standard_table(), target(down, cross));
            assert_eq!(r.status, Status::Landed, "{down} {cross}: {:?}", r.message);
            assert_eq!(status, GuidanceStatus::Converged, "{down} {cross}");
            assert!(miss < 1.0, "{down} km, {cross} km: missed by {miss} km");
            assert!(r.g_max_entry < 9.0, "{down} {cross}: {} g", r.g_max_entry);
        }
    }
}

#[test]
fn the_density_estimate_absorbs_an_atmosphere_the_law_does_not_know() {
    // The truth is 10 % denser than the onboard atmosphere; the sensed drag says so.
    // Measured: 0.76 km at 2,000 km, 0.65 km at 4,500 km (0.76 and 0.51 in the nominal air).
    for down in [2_000.0, 4_500.0] {
        let (_, _, open) = fly(&Denser(1.0), target(down, 0.0));
        let (_, status, miss) = fly(&Denser(1.1), target(down, 0.0));
        println!("{down} km: {miss:.3} km in the denser air, {open:.3} km in the nominal");
        assert_eq!(status, GuidanceStatus::Converged);
        assert!(
            miss < 1.0,
            "{down} km: missed by {miss} km ({open} km in the nominal air)"
        );
    }
}

#[test]
fn skip_entries_land_within_a_kilometre_of_long_targets() {
    // 6,000–10,000 km need a skip: the law lofts the capsule out of the sensible atmosphere
    // and brings it back. Each lands within 1 km; the longer two fly a real skip (an apogee
    // with the load below 0.05 g), and none of them is a skip-out. Measured: misses
    // 0.43–0.78 km, apogees 95–122 km, g_max_entry 5.7–7.1 g.
    for down in [6_000.0, 8_000.0, 10_000.0] {
        for cross in [0.0, 100.0, -100.0] {
            let (r, status, miss) = fly(standard_table(), target(down, cross));
            assert_eq!(r.status, Status::Landed, "{down} {cross}: {:?}", r.message);
            assert_eq!(status, GuidanceStatus::Converged, "{down} {cross}");
            assert!(miss < 1.0, "{down} km, {cross} km: missed by {miss} km");
            if down >= 8_000.0 {
                let apogee = r.skip_apogee_km.unwrap_or(0.0);
                assert!(
                    (90.0..200.0).contains(&apogee),
                    "{down} {cross}: skip apogee {apogee} km"
                );
            }
        }
    }
}

#[test]
fn a_skip_that_comes_back_is_a_flight_and_one_that_leaves_is_a_skip_out() {
    // Guided to 14,000 km the law saturates lift up: the capsule climbs through the skip-out
    // altitude (200 km) on an arc that falls back within the time limit, so the kernel flies
    // on to a splashdown (far short: the target is out of reach), and the row says so.
    let (r, status, _) = fly(standard_table(), target(14_000.0, 0.0));
    assert_eq!(r.status, Status::Landed, "{:?}", r.message);
    assert_eq!(status, GuidanceStatus::Saturated);
    assert!(r.skip_apogee_km.unwrap() > 200.0, "{:?}", r.skip_apogee_km);
    // The same climb without guidance (the paper's open-loop entry, full lift up at a shallow
    // γ) ends at the skip-out altitude, as the paper counts it.
    let mut c = case();
    c.entry.gamma_rad = (-5.0f64).to_radians();
    let r = simulate(&c, &KernelSettings::default(), standard_table());
    assert_eq!(r.status, Status::SkipOut, "{:?}", r.message);
    assert!(r.splash_time_s.is_none());
}

#[test]
fn an_unreachable_target_saturates_and_says_so() {
    // 20,000 km, half the globe: every bank the law can choose lands short or leaves for
    // good, and it flies full lift up, saying it is saturated.
    let (r, status, miss) = fly(standard_table(), target(20_000.0, 0.0));
    assert_eq!(status, GuidanceStatus::Saturated, "{:?}", r.status);
    assert!(miss > 1_000.0);
}

#[test]
fn the_load_limiter_holds_the_g_limit_where_lift_up_can() {
    // Steeper than the paper's entry, the law asks for more load than the 9 g limit allows
    // (measured 9.62, 9.66 and 14.75 g with the limiter off); the limiter holds the predicted
    // peak to 95 % of it (8.55 g; measured 8.52–8.53 g) and the target is still met.
    let limit = 0.95 * KernelSettings::default().g_limit;
    let off = GuidanceSettings {
        g_limiter_fraction: 0.0,
        ..GuidanceSettings::default()
    };
    for (gamma, down) in [(-7.0f64, 3_000.0), (-6.5, 2_000.0), (-7.0, 1_500.0)] {
        let mut c = case();
        c.entry.gamma_rad = gamma.to_radians();
        let (free, _, _) = fly_from(standard_table(), target(down, 0.0), c, off);
        let (r, status, miss) = fly_from(
            standard_table(),
            target(down, 0.0),
            c,
            GuidanceSettings::default(),
        );
        println!(
            "γ {gamma}°, {down} km: {:.3} g unlimited, {:.3} g limited, miss {miss:.3} km",
            free.g_max_entry, r.g_max_entry
        );
        assert_eq!(status, GuidanceStatus::Converged, "γ {gamma}°, {down} km");
        assert!(miss < 1.0, "γ {gamma}°, {down} km: missed by {miss} km");
        assert!(
            r.g_max_entry <= 1.005 * limit && r.g_max_entry > 0.97 * limit,
            "γ {gamma}°, {down} km: {} g against a limit of {limit} g",
            r.g_max_entry
        );
        assert!(free.g_max_entry > 9.0, "{} g", free.g_max_entry);
    }
    // At γ −7.5° even full lift up passes 9 g (the open-loop entry at 0° bank: 9.67 g): the
    // limiter can only fly lift up through the peak, and the load is that floor.
    let mut c = case();
    c.entry.gamma_rad = (-7.5f64).to_radians();
    let floor = simulate(&c, &KernelSettings::default(), standard_table()).g_max_entry;
    assert!(floor > 9.0, "{floor} g");
    let (r, status, miss) = fly_from(
        standard_table(),
        target(3_000.0, 0.0),
        c,
        GuidanceSettings::default(),
    );
    println!(
        "γ −7.5°: {} g limited, {floor} g at full lift up",
        r.g_max_entry
    );
    assert!(
        (r.g_max_entry - floor).abs() < 1e-3 * floor,
        "{} g against full lift up's {floor} g",
        r.g_max_entry
    );
    assert_eq!(status, GuidanceStatus::Converged);
    assert!(miss < 1.0, "missed by {miss} km");
}

#[test]
fn a_negative_lift_trim_is_steered_in_its_lift_vectors_frame() {
    // The truncated sphere at α +20° has L/D −0.33: the same capsule as at α −20°, its lift
    // vector rolled 180°. Flown from a bank of 180° it is the mirror of the α −20° case from
    // 0°, so it must land on the same point; from 0° (lift down at first) it still lands.
    let vehicle = |alpha_deg: f64| {
        EntryVehicle::at_alpha(
            &builtin("truncated-sphere").unwrap(),
            alpha_deg.to_radians(),
        )
    };
    let mut up = case();
    up.vehicle = vehicle(20.0);
    assert!(up.vehicle.c_l < 0.0);
    up.bank_rad = std::f64::consts::PI;
    let t = target(3_000.0, 50.0);
    let (r, status, miss) = fly_from(standard_table(), t, up, GuidanceSettings::default());
    let (mirror, _, _) = fly_from(standard_table(), t, case(), GuidanceSettings::default());
    assert_eq!(status, GuidanceStatus::Converged);
    assert!(miss < 1.0, "missed by {miss} km");
    // Measured: equal to 1.2e-14°.
    for (a, b) in [
        (r.splash_latitude_deg, mirror.splash_latitude_deg),
        (r.splash_longitude_deg, mirror.splash_longitude_deg),
    ] {
        assert!(
            (a.unwrap() - b.unwrap()).abs() < 1e-12,
            "{a:?} against {b:?}"
        );
    }
    up.bank_rad = 0.0;
    let (_, status, miss) = fly_from(standard_table(), t, up, GuidanceSettings::default());
    assert_eq!(status, GuidanceStatus::Converged);
    assert!(miss < 1.0, "from 0°: missed by {miss} km");
}

/// Runs the shipped campaign `spec` (a file of `campaigns/`) with the CLI into a scratch
/// directory named `name`: the directory and `reentry report --json` of it.
fn run_and_report(spec: &str, name: &str) -> (std::path::PathBuf, serde_json::Value) {
    let spec = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("campaigns")
        .join(spec);
    let out = crate::common::scratch("guidance", name);
    let bin = env!("CARGO_BIN_EXE_reentry");
    crate::common::run_ok([
        "run".as_ref(),
        "--quiet".as_ref(),
        "--output".as_ref(),
        out.as_os_str(),
        spec.as_os_str(),
    ]);
    let report = std::process::Command::new(bin)
        .args(["report", "--json"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(report.status.success());
    (out, serde_json::from_slice(&report.stdout).unwrap())
}

/// `reentry plot` of the campaign in `out`, into `out/figures`: the directory, and what the
/// command listed.
fn plot(out: &std::path::Path) -> (std::path::PathBuf, String) {
    let figs = out.join("figures");
    let plot = std::process::Command::new(env!("CARGO_BIN_EXE_reentry"))
        .args(["plot", "--out"])
        .arg(&figs)
        .arg(out)
        .output()
        .unwrap();
    assert!(
        plot.status.success(),
        "{}",
        String::from_utf8_lossy(&plot.stderr)
    );
    (figs, String::from_utf8_lossy(&plot.stdout).into_owned())
}

/// The Monte Carlo acceptance: the shipped `campaigns/guided-footprint.toml` (1,000 dispersed
/// cases at each of a 3,000 km and an 8,000 km target), run by the CLI, summarised by
/// `reentry report --json`.
#[test]
fn the_dispersed_footprint_is_within_a_few_kilometres() {
    let (out, json) = run_and_report("guided-footprint.toml", "footprint");
    let v = &json["vehicles"][0];
    assert_eq!(v["status_counts"]["failed"], 0, "{v}");
    let groups = json["guidance"].as_array().unwrap();
    assert_eq!(groups.len(), 2);
    // Measured: median 0.61 and 0.65 km, 99th percentile 1.30 and 1.50 km, max 1.70 and
    // 27.7 km (99.8 % within 5 km at 8,000 km); 1,000 of 1,000 land at each target, and the
    // load limiter keeps every case under the 9 g limit (62 of 2,000 passed it without one).
    assert_eq!(v["over_g_limit"], 0, "{v}");
    for g in groups {
        assert_eq!(g["cases"], 1000, "{g}");
        assert_eq!(g["landed"], 1000, "{g}");
        let median = g["miss_median_km"].as_f64().unwrap();
        let p99 = g["miss_p99_km"].as_f64().unwrap();
        assert!(median <= 1.0, "{g}");
        assert!(p99 <= 5.0, "{g}");
        // The bound: 99 % of the cases within 5 km.
        assert!(g["within_pct"]["5 km"].as_f64().unwrap() >= 99.0, "{g}");
    }
    // The footprint figure is drawn for a guided campaign.
    let (figs, listed) = plot(&out);
    // The footprint, the bank commanded against flown, and the skips' ground tracks (the
    // spec stores every 250th case's time history: half of them skip to 8,000 km).
    for name in ["footprint.png", "bank.png", "ground-track.png"] {
        let png = std::fs::read(figs.join(name)).unwrap();
        assert!(
            png.starts_with(b"\x89PNG") && png.len() > 20_000,
            "{name}: {} bytes",
            png.len()
        );
    }
    assert!(listed.contains("guided skip entries"), "{listed}");
}

/// Flies `c` under the terminal-point law to `t`, its reference computed for the case's own
/// entry and target (as a campaign does for each design point).
fn fly_terminal_point(t: Target, c: EntryCase) -> (CaseResult, GuidanceStatus, f64) {
    use reentry::dynamics::entry::Planet;
    let gs = GuidanceSettings::default();
    let kernel = KernelSettings::default();
    let reference = ReferenceInputs::for_target(
        &c.vehicle,
        &c.entry,
        c.bank_rad,
        &t,
        &gs,
        Planet::earth(kernel.rotating_earth),
        standard_table(),
    )
    .build()
    .expect("a reference");
    let g = Guided {
        law: Law::TerminalPoint(Some(&reference)),
        settings: gs,
        limits: ActuatorLimits::default(),
        target: t,
        onboard: c.vehicle,
    };
    let (r, outcome) = fly_guided(&c, &kernel, standard_table(), &mut (), &g);
    assert_eq!(
        outcome.guidance_predictions, 0,
        "the terminal-point law predicts nothing"
    );
    (
        r,
        outcome.guidance_status,
        outcome.miss_km.unwrap_or(f64::INFINITY),
    )
}

#[test]
fn terminal_point_guidance_lands_direct_targets_within_two_kilometres() {
    // The acceptance, from the paper's entry interface. Measured: 0.90, 0.92 and
    // 0.31 km, g_max_entry 6.3–6.8 g.
    for down in [2_000.0, 3_000.0, 4_500.0] {
        let (r, status, miss) = fly_terminal_point(target(down, 0.0), case());
        assert_eq!(r.status, Status::Landed, "{down}: {:?}", r.message);
        assert_eq!(status, GuidanceStatus::Converged, "{down}");
        assert!(miss < 2.0, "{down} km: missed by {miss} km");
        assert!(r.g_max_entry < 9.0, "{down}: {} g", r.g_max_entry);
    }
}

#[test]
fn terminal_point_guidance_says_when_its_skip_does_not_reach() {
    // Past the longest direct reference (4,645 km here) the law plans a skip; its upcontrol
    // does not converge (docs/guidance.md): such a case must end `saturated`, never
    // `converged`, and still be a physical row.
    let (r, status, miss) = fly_terminal_point(target(6_000.0, 0.0), case());
    assert_eq!(r.status, Status::Landed, "{:?}", r.message);
    assert_eq!(status, GuidanceStatus::Saturated);
    assert!(miss > 2.0, "{miss}");
}

/// The shipped comparison campaign: both laws on the same 1,000 dispersed cases (500 a
/// target), run by the CLI; the report compares them side by side.
#[test]
fn the_comparison_campaign_flies_both_laws_on_the_same_cases() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/campaigns/guidance-comparison.toml"
    );
    // Every law flies every case with the same draws: case k and case k + 1,000 differ in
    // their id and their law only.
    let spec = reentry::campaign::spec::load_spec(std::path::Path::new(path)).unwrap();
    let exp = reentry::campaign::expand::Expansion::new(&spec);
    assert_eq!(exp.total_cases(), 2 * exp.cases_per_law());
    for k in [0, 1, 499, 999] {
        let (a, b) = (exp.case(k), exp.case(k + exp.cases_per_law()));
        assert_eq!(a.inputs.guidance_law.as_str(), "predictor-corrector");
        assert_eq!(b.inputs.guidance_law.as_str(), "terminal-point");
        let same = reentry::campaign::row::CaseInputs {
            case_id: a.inputs.case_id,
            guidance_law: a.inputs.guidance_law,
            ..b.inputs
        };
        assert_eq!(same, a.inputs, "case {k}");
    }

    let (out, json) = run_and_report("guidance-comparison.toml", "comparison");
    let groups = json["guidance"].as_array().unwrap();
    assert_eq!(groups.len(), 4, "{json}");
    // Measured: predictor-corrector median 0.56 and 0.60 km, p99 1.1 and 1.2 km;
    // terminal-point median 1.05 and 1.19 km, p99 2.3 km, max 2.4 and 2.6 km; every case of both within
    // 5 km. The terminal-point law predicts nothing; the predictor-corrector 700–1,200 times a case.
    for g in groups {
        assert_eq!(g["landed"], 500, "{g}");
        assert_eq!(g["within_pct"]["5 km"], 100.0, "{g}");
        let median = g["miss_median_km"].as_f64().unwrap();
        let predictions = g["predictions_mean"].as_f64().unwrap();
        match g["guidance_law"].as_str().unwrap() {
            "terminal-point" => {
                assert!(median < 1.5, "{g}");
                assert_eq!(predictions, 0.0, "{g}");
            }
            _ => {
                assert!(median < 1.0, "{g}");
                assert!(predictions > 100.0, "{g}");
            }
        }
    }
    // The references the terminal-point cases flew, one per target, 256 velocities each.
    let batches =
        reentry::store::parquet::read_parquet(&out.join("guidance-reference.parquet")).unwrap();
    let rows: usize = batches.iter().map(|b| b.num_rows()).sum();
    assert_eq!(rows, 2 * reentry::guidance::terminal_point::REFERENCE_ROWS);
    // And the laws' figure.
    let (figs, _) = plot(&out);
    assert!(figs.join("laws.png").is_file());
}

/// `guidance_status` describes the outcome: on a table of entries at other headings and
/// latitudes, ranges from direct to long skips and guidance cycles from 1 s to 50 s (where
/// the law's last correction comes long before the end), a case is `converged` exactly when
/// it lands on target. The truth flies the onboard models here, so what the end-of-guidance
/// prediction leaves out (the descent under the open mains, a few hundred metres) is all that
/// separates the prediction from the splashdown: within the 2 km tolerance, ±1 km.
#[test]
fn converged_means_on_target_whatever_the_cycle_heading_or_range() {
    use reentry::guidance::canopy::CONVERGED_M;
    let tol_km = CONVERGED_M / 1e3;
    let (mut converged, mut not) = (0, 0);
    for (gamma, heading, lat, down, cycle) in [
        (-6.13, 37.0, 20.0, 3_000.0, 1.0),
        (-6.5, 200.0, -35.0, 2_000.0, 1.0),
        (-6.13, 120.0, 50.0, 5_000.0, 1.0),
        (-5.5, 90.0, 10.0, 8_000.0, 1.0),
        (-6.13, 37.0, 20.0, 3_000.0, 10.0),
        (-6.5, 37.0, 20.0, 2_000.0, 30.0),
        (-5.5, 37.0, 20.0, 2_000.0, 40.0),
        (-6.5, 300.0, -10.0, 5_000.0, 50.0),
        (-5.5, 37.0, 20.0, 5_000.0, 30.0),
        (-6.5, 37.0, 20.0, 8_000.0, 50.0),
    ] {
        let mut c = case();
        c.entry.gamma_rad = f64::to_radians(gamma);
        c.entry.heading_rad = f64::to_radians(heading);
        c.entry.latitude_rad = f64::to_radians(lat);
        let t = Target::along_track(
            c.entry.latitude_rad,
            c.entry.longitude_rad,
            c.entry.heading_rad,
            down * 1e3,
            0.0,
        );
        let gs = GuidanceSettings {
            cycle_s: cycle,
            ..GuidanceSettings::default()
        };
        let (r, status, _) = fly_from(standard_table(), t, c, gs);
        let row = format!("γ {gamma}°, ψ {heading}°, φ {lat}°, {down} km, cycle {cycle} s");
        if r.status != Status::Landed {
            assert_ne!(status, GuidanceStatus::Converged, "{row}: {:?}", r.status);
            continue;
        }
        let miss = haversine_km(
            r.splash_latitude_deg.unwrap(),
            r.splash_longitude_deg.unwrap(),
            &t,
        );
        println!("{row}: {status}, {miss:.3} km");
        if status == GuidanceStatus::Converged {
            converged += 1;
            assert!(miss < tol_km + 1.0, "{row}: converged {miss} km off");
        } else {
            not += 1;
            assert!(miss > tol_km - 1.0, "{row}: {status} but {miss} km off");
        }
    }
    // The table holds both kinds (else it would test nothing).
    assert!(
        converged >= 3 && not >= 3,
        "{converged} converged, {not} not"
    );
}

/// A case that starts below the drogue deploy speed opens its drogues at once: guidance has
/// nothing to steer and stays inactive, and the case flies to the water as an unguided one
/// does (it used to stall at t = 1 s, where guidance was due to run in the drogue phase).
#[test]
fn a_guided_case_starting_subsonic_lands_with_guidance_inactive() {
    let mut c = case();
    c.entry.altitude_m = 15_000.0;
    c.entry.velocity_m_s = 250.0;
    c.entry.gamma_rad = f64::to_radians(-6.0);
    c.entry.heading_rad = f64::to_radians(60.0);
    let t = Target::along_track(0.0, 0.0, c.entry.heading_rad, 10e3, 0.0);
    for law in ["predictor-corrector", "terminal-point"] {
        let g = Guided {
            law: if law == "terminal-point" {
                Law::TerminalPoint(None)
            } else {
                Law::PredictorCorrector
            },
            settings: GuidanceSettings::default(),
            limits: ActuatorLimits::default(),
            target: t,
            onboard: c.vehicle,
        };
        let (r, o) = fly_guided(
            &c,
            &KernelSettings::default(),
            standard_table(),
            &mut (),
            &g,
        );
        let open = simulate(&c, &KernelSettings::default(), standard_table());
        assert_eq!(r.status, Status::Landed, "{law}: {:?}", r.message);
        assert_eq!(r.drogue_time_s, Some(0.0), "{law}");
        assert!(r.steps < 1_000, "{law}: {} steps", r.steps);
        if law == "predictor-corrector" {
            assert_eq!(o.guidance_status, GuidanceStatus::Inactive);
            assert_eq!(o.guidance_predictions, 0);
        }
        // Nothing steered: the splashdown is the unguided one.
        let d = (r.splash_longitude_deg.unwrap() - open.splash_longitude_deg.unwrap()).abs();
        assert!(d < 1e-9, "{law}: {d}°");
    }
}

/// As [`fly_from`], with the truth vehicle `c.vehicle` and the flight computer's `onboard`.
fn fly_onboard<D: DensityModel>(
    truth: &D,
    t: Target,
    c: EntryCase,
    onboard: EntryVehicle,
) -> (CaseResult, GuidanceStatus, f64, u32) {
    let g = Guided {
        law: Law::PredictorCorrector,
        settings: GuidanceSettings::default(),
        limits: ActuatorLimits::default(),
        target: t,
        onboard,
    };
    let (r, o) = fly_guided(&c, &KernelSettings::default(), truth, &mut (), &g);
    let miss = match (r.splash_latitude_deg, r.splash_longitude_deg) {
        (Some(la), Some(lo)) => haversine_km(la, lo, &t),
        _ => f64::INFINITY,
    };
    (r, o.guidance_status, miss, o.bank_reversals)
}

/// The shipped capsule (truncated sphere, α −20°) entering at (`lat`°, `lon`°) on `heading`°
/// (from east toward north) at the paper's γ −6.13°, to a target `down_km` along its track.
fn geometry(lat: f64, lon: f64, heading: f64, down_km: f64) -> (EntryCase, Target) {
    let mut c = case();
    c.entry.latitude_rad = lat.to_radians();
    c.entry.longitude_rad = lon.to_radians();
    c.entry.heading_rad = heading.to_radians();
    let t = Target::along_track(
        c.entry.latitude_rad,
        c.entry.longitude_rad,
        c.entry.heading_rad,
        down_km * 1e3,
        0.0,
    );
    (c, t)
}

/// With a perfect onboard model the predictor-corrector lands within 1 km, `converged`, with
/// at most 8 reversals, whatever the heading, latitude and range, direct and skip: every
/// heading from east through north, west and south every 45°, latitudes ±65°, ±30° and 0,
/// 3,000 and 8,000 km; a polar entry across the pole, and one across the antimeridian.
/// The two geometries past the vehicle's reach (8,000 km north-west from 65° S and south-west
/// from 65° N: toward the equator against the Earth's rotation; 7,000 km lands within 1 km
/// there) must say so: `saturated`.
#[test]
fn the_predictor_corrector_holds_across_the_geometry() {
    use rayon::prelude::*;
    let mut rows = Vec::new();
    for lat in [-65.0, -30.0, 0.0, 30.0, 65.0] {
        for k in 0..8 {
            for down in [3_000.0, 8_000.0] {
                rows.push((lat, 40.0, 45.0 * k as f64, down));
            }
        }
    }
    // Over the pole (north from 70° N), and eastward across the antimeridian.
    rows.push((70.0, 10.0, 90.0, 5_000.0));
    rows.push((-20.0, 175.0, 10.0, 3_000.0));
    let unreachable = |lat: f64, heading: f64, down: f64| {
        down == 8_000.0 && ((lat == -65.0 && heading == 135.0) || (lat == 65.0 && heading == 225.0))
    };
    let results: Vec<_> = rows
        .par_iter()
        .map(|&(lat, lon, heading, down)| {
            let (c, t) = geometry(lat, lon, heading, down);
            let onboard = c.vehicle;
            (
                (lat, lon, heading, down),
                fly_onboard(standard_table(), t, c, onboard),
            )
        })
        .collect();
    let mut worst = 0.0f64;
    for ((lat, lon, heading, down), (r, status, miss, reversals)) in results {
        let row = format!("({lat}°, {lon}°) heading {heading}° to {down} km");
        if unreachable(lat, heading, down) {
            assert_eq!(status, GuidanceStatus::Saturated, "{row}: {miss} km");
            continue;
        }
        assert_eq!(r.status, Status::Landed, "{row}: {:?}", r.message);
        assert_eq!(status, GuidanceStatus::Converged, "{row}: {miss} km");
        assert!(miss <= 1.0, "{row}: missed by {miss} km");
        assert!(reversals <= 8, "{row}: {reversals} reversals");
        worst = worst.max(miss);
    }
    println!("worst miss {worst:.3} km");
}

/// The lift the law does not know: the true L/D 17.5 % below (or above) the onboard value.
/// The L/D estimate from sensed lift over drag brings the capsule within 2 km (it missed by
/// 4.9–13.6 km without it), at other headings and latitudes too.
#[test]
fn an_l_over_d_error_is_estimated_and_absorbed() {
    for (lat, heading, down) in [
        (0.0, 0.0, 3_000.0),
        (30.0, 90.0, 2_500.0),
        (-40.0, 200.0, 4_000.0),
    ] {
        for error in [-0.175, 0.175] {
            let (mut c, t) = geometry(lat, 20.0, heading, down);
            let onboard = c.vehicle;
            c.vehicle.c_l *= 1.0 + error;
            let (_, status, miss, _) = fly_onboard(standard_table(), t, c, onboard);
            let row = format!(
                "L/D {:+}% from {lat}° heading {heading}° to {down} km",
                error * 100.0
            );
            assert!(miss <= 2.0, "{row}: missed by {miss} km ({status})");
        }
    }
}

/// Without lift to steer with (L/D 0 at α 0°, and 0.05), the law can only say so.
#[test]
fn without_lift_the_law_saturates_and_never_converges() {
    for c_l in [0.0, 0.05 * 1.55] {
        let (mut c, t) = geometry(10.0, 0.0, 30.0, 3_000.0);
        c.vehicle.c_l = c_l;
        c.vehicle.c_d = 1.55;
        let onboard = c.vehicle;
        let (_, status, miss, _) = fly_onboard(standard_table(), t, c, onboard);
        assert!(
            matches!(
                status,
                GuidanceStatus::Saturated | GuidanceStatus::NoSolution
            ),
            "C_L {c_l}: {status}, {miss} km"
        );
    }
}

/// One 3σ-class factor at a time on an Apollo-like capsule (L/D 0.30) to 2,000 nmi: density
/// ±30 %, C_D ±10 %, C_L ±15 %, entry γ ±0.2°, each alone at its extremes: within 2 km.
#[test]
fn one_stress_factor_at_a_time_is_absorbed() {
    let apollo = EntryVehicle {
        mass_kg: 5_560.0,
        reference_area_m2: 12.02,
        c_d: 1.29,
        c_l: 0.387,
        nose_radius_m: 4.69,
        ..case().vehicle
    };
    let entry = |dgamma: f64| EntryInterface {
        gamma_rad: (-6.3f64 + dgamma).to_radians(),
        heading_rad: 40f64.to_radians(),
        latitude_rad: 25f64.to_radians(),
        ..EntryInterface::default()
    };
    let t = Target::along_track(25f64.to_radians(), 0.0, 40f64.to_radians(), 3_704e3, 0.0);
    let mut worst = 0.0f64;
    for (what, sign) in [
        ("density", -1.0),
        ("density", 1.0),
        ("C_D", -1.0),
        ("C_D", 1.0),
        ("C_L", -1.0),
        ("C_L", 1.0),
        ("gamma", -1.0),
        ("gamma", 1.0),
    ] {
        let mut truth = apollo;
        let mut air = 1.0;
        let mut dgamma = 0.0;
        match what {
            "density" => air = 1.0 + 0.3 * sign,
            "C_D" => truth.c_d *= 1.0 + 0.1 * sign,
            "C_L" => truth.c_l *= 1.0 + 0.15 * sign,
            _ => dgamma = 0.2 * sign,
        }
        let c = EntryCase {
            vehicle: truth,
            entry: entry(dgamma),
            bank_rad: 0.0,
        };
        let (r, status, miss, _) = fly_onboard(&Denser(air), t, c, apollo);
        assert!(
            miss <= 2.0,
            "{what} {sign:+}: missed by {miss} km ({status})"
        );
        assert!(r.g_max_entry < 9.0, "{what} {sign:+}: {} g", r.g_max_entry);
        worst = worst.max(miss);
    }
    println!("worst {worst:.3} km");
}

/// The shipped footprint dispersions to the 8,000 km skip target flown east, north-east and
/// north (`campaigns/guided-footprint-headings.toml`): each heading's median within 1 km, its
/// 99th percentile within 5 km, 99 % of its cases within 5 km. Before the lateral logic
/// steered on the target where it will be at arrival, due north missed by 107 km (median).
#[test]
fn the_skip_footprint_holds_at_every_heading() {
    use reentry::store::columns::Table;
    let (out, _) = run_and_report("guided-footprint-headings.toml", "headings");
    let mut by_heading: [Vec<f64>; 3] = Default::default();
    for part in std::fs::read_dir(out.join("cases")).unwrap() {
        let t = Table::read(&part.unwrap().path()).unwrap();
        let headings = t.f64s("entry_heading_deg").unwrap();
        let misses = t.f64s("miss_km").unwrap();
        for (h, m) in headings.into_iter().zip(misses) {
            // The design heading is 0, 45 or 90° (the drawn dispersion is 0.1° sd).
            let k = (h.unwrap() / 45.0).round() as usize;
            by_heading[k].push(m.unwrap_or(f64::INFINITY));
        }
    }
    for (k, mut m) in by_heading.into_iter().enumerate() {
        m.sort_by(f64::total_cmp);
        let n = m.len();
        assert_eq!(n, 150, "heading {}°", 45 * k);
        let median = m[n / 2];
        let p99 = m[(0.99 * (n - 1) as f64).round() as usize];
        let within = m.iter().filter(|x| **x <= 5.0).count() as f64 / n as f64;
        println!(
            "heading {}°: median {median:.3} km, p99 {p99:.3} km, {:.1} % within 5 km",
            45 * k,
            100.0 * within
        );
        assert!(median <= 1.0, "heading {}°: median {median} km", 45 * k);
        assert!(p99 <= 5.0, "heading {}°: p99 {p99} km", 45 * k);
        assert!(within >= 0.99, "heading {}°: {within}", 45 * k);
    }
}

/// The 3σ-class stress set (`campaigns/guidance-stress-3sigma.toml`: density ±30 %, C_D
/// ±10 %, C_L ±15 %, γ ±0.2°, mass ±2 %) on an Apollo-like capsule to 2,000 nmi: median within
/// 1.5 km, p99 within 5 km, 99 % within 5 km, none over the g limit.
#[test]
fn the_three_sigma_stress_set_is_flown_within_its_bounds() {
    let (_, json) = run_and_report("guidance-stress-3sigma.toml", "stress");
    let v = &json["vehicles"][0];
    assert_eq!(v["over_g_limit"], 0, "{v}");
    let g = &json["guidance"][0];
    println!("{g}");
    assert_eq!(g["landed"], 300, "{g}");
    assert!(g["miss_median_km"].as_f64().unwrap() <= 1.5, "{g}");
    assert!(g["miss_p99_km"].as_f64().unwrap() <= 5.0, "{g}");
    assert!(g["within_pct"]["5 km"].as_f64().unwrap() >= 99.0, "{g}");
}

/// The path limits: a heat-rate limit and a dynamic-pressure limit the vehicle can meet (the
/// unguided full-lift-up entry peaks at 135 W/cm²) are held on the flown trajectory (its time
/// history, the truth), the target is still reached, and the row says which limit bound.
#[test]
fn heat_rate_and_dynamic_pressure_limits_are_held() {
    use reentry::kernel::TrajectoryRecorder;
    use reentry::physics::heating::J_M2_PER_J_CM2;
    let (mut c, t) = geometry(20.0, 0.0, 30.0, 3_000.0);
    c.entry.gamma_rad = (-6.5f64).to_radians();
    for (heat_w_cm2, q_pa) in [(145.0, f64::INFINITY), (f64::INFINITY, 20_000.0)] {
        let g = Guided {
            law: Law::PredictorCorrector,
            settings: GuidanceSettings {
                heat_rate_limit_w_m2: heat_w_cm2 * J_M2_PER_J_CM2,
                dynamic_pressure_limit_pa: q_pa,
                ..GuidanceSettings::default()
            },
            limits: ActuatorLimits::default(),
            target: t,
            onboard: c.vehicle,
        };
        let mut rec = TrajectoryRecorder::new(0.5);
        let (r, o) = fly_guided(
            &c,
            &KernelSettings::default(),
            standard_table(),
            &mut rec,
            &g,
        );
        let samples = rec.into_samples();
        let peak_heat = samples
            .iter()
            .map(|s| s.heat_rate_w_cm2)
            .fold(0.0, f64::max);
        let peak_q = samples
            .iter()
            .map(|s| s.dynamic_pressure_pa)
            .fold(0.0, f64::max);
        let miss = haversine_km(
            r.splash_latitude_deg.unwrap(),
            r.splash_longitude_deg.unwrap(),
            &t,
        );
        println!("limits {heat_w_cm2} W/cm², {q_pa} Pa: peaks {peak_heat:.1} W/cm², {peak_q:.0} Pa, miss {miss:.3} km, {o:?}");
        // Within 1 % of the limit: the limiter works on 2 s predictor steps.
        assert!(peak_heat <= 1.01 * heat_w_cm2, "{peak_heat} W/cm²");
        assert!(peak_q <= 1.01 * q_pa, "{peak_q} Pa");
        assert!(miss <= 1.0, "missed by {miss} km");
        if heat_w_cm2.is_finite() {
            assert!(
                o.limited_heat_rate_s > 0.0 && o.limited_dynamic_pressure_s == 0.0,
                "{o:?}"
            );
        } else {
            assert!(
                o.limited_dynamic_pressure_s > 0.0 && o.limited_heat_rate_s == 0.0,
                "{o:?}"
            );
        }
    }
    // Unconstrained, the same case goes over both.
    let (r, _) = fly_guided(
        &c,
        &KernelSettings::default(),
        standard_table(),
        &mut (),
        &Guided {
            law: Law::PredictorCorrector,
            settings: GuidanceSettings::default(),
            limits: ActuatorLimits::default(),
            target: t,
            onboard: c.vehicle,
        },
    );
    assert!(r.peak_heat_rate_w_cm2 > 145.0, "{}", r.peak_heat_rate_w_cm2);
}

/// The reach map recipe (`campaigns/reach-truncated-sphere.toml`, here on a coarse grid): a
/// target is reachable where its case converges. A 1,000 km target is too near for a lunar
/// return to shed its energy in (the law saturates at full lift down), and 800 km across at
/// 3,000 km too far aside for L/D 0.33; 3,000 and 6,000 km down the track are reached at every
/// heading.
#[test]
fn a_reach_map_says_which_targets_the_vehicle_reaches() {
    use reentry::store::columns::Table;
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("campaigns/reach-truncated-sphere.toml"),
    )
    .unwrap()
    .replace(
        "target_downrange_km = { start = 1000.0, stop = 12000.0, count = 12 }",
        "target_downrange_km = [1000.0, 3000.0, 6000.0]",
    )
    .replace(
        "target_crossrange_km = { start = -800.0, stop = 800.0, count = 9 }",
        "target_crossrange_km = [0.0, 800.0]",
    );
    assert!(text.contains("[1000.0, 3000.0, 6000.0]") && text.contains("[0.0, 800.0]"));
    let dir = crate::common::scratch("guidance", "reach");
    let spec = dir.join("reach.toml");
    std::fs::write(&spec, text).unwrap();
    let out = dir.join("out");
    crate::common::run_ok([
        "run".as_ref(),
        "--quiet".as_ref(),
        "--output".as_ref(),
        out.as_os_str(),
        spec.as_os_str(),
    ]);
    let mut n = 0;
    for part in std::fs::read_dir(out.join("cases")).unwrap() {
        let t = Table::read(&part.unwrap().path()).unwrap();
        let down = t.f64s("target_downrange_km").unwrap();
        let cross = t.f64s("target_crossrange_km").unwrap();
        let heading = t.f64s("entry_heading_deg").unwrap();
        let status = t.strings("guidance_status").unwrap();
        let miss = t.f64s("miss_km").unwrap();
        for i in 0..down.len() {
            n += 1;
            let (d, c, h, s) = (
                down[i].unwrap(),
                cross[i].unwrap(),
                heading[i].unwrap(),
                &status[i],
            );
            let row = format!(
                "heading {h}°, {d} km down, {c} km across: {s}, {:?} km",
                miss[i]
            );
            let reached = s == "converged";
            if reached {
                assert!(miss[i].unwrap() <= 2.0, "{row}");
            }
            if d == 1_000.0 || (d == 3_000.0 && c == 800.0) {
                assert!(!reached, "{row}");
            }
            if d >= 3_000.0 && c == 0.0 {
                assert!(reached, "{row}");
            }
        }
    }
    assert_eq!(n, 24);
}
