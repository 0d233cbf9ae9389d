//! `reentry mission`: the whole mission from the lunar orbit to splashdown, its Parquet tables
//! and figures.

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;

use super::{usage, EXIT_OK};
use reentry::mission::flight::BurnKind;
use reentry::mission::spec::load_mission_spec;
use reentry::mission::{case_gamma_deg, run_mission};
use reentry::output::plot::plot_mission;
use reentry::store::mission::{prepare, write_mission};

/// The mission ran to its end but did not land (missed the Earth, hit the Moon, skipped out, …).
pub const EXIT_NOT_LANDED: i32 = reentry::exit::NOT_ALL_SUCCEEDED;

#[derive(Args, Debug)]
pub struct MissionArgs {
    /// Mission spec (TOML), e.g. campaigns/lunar-return.toml.
    spec: PathBuf,
    /// Output directory (default: outputs/NAME/).
    #[arg(long)]
    output: Option<PathBuf>,
    /// Do not draw the figures into DIR/figures/.
    #[arg(long)]
    no_plots: bool,
    /// Figure format.
    #[arg(long, value_enum, default_value_t = super::FormatArg::Png)]
    format: super::FormatArg,
    /// No progress lines on stderr.
    #[arg(long)]
    quiet: bool,
    /// Discard the outputs of another mission spec in the output directory (and its figures).
    #[arg(long)]
    fresh: bool,
}

pub fn run(a: MissionArgs) -> anyhow::Result<i32> {
    let started = Instant::now();
    let spec = load_mission_spec(&a.spec).map_err(|e| usage(e.to_string()))?;
    let dir = a
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from("outputs").join(&spec.name));
    let quiet = a.quiet;
    // Refuse another spec's directory before flying; hold the lock to the end.
    prepare(&dir, &spec, a.fresh)?;
    let _lock =
        reentry::store::lock::OutputLock::acquire(&dir, reentry::campaign::shard::Shard::WHOLE)?;
    let o = run_mission(&spec, &mut |s| {
        if !quiet {
            eprintln!("{s}");
        }
    })?;
    let files = write_mission(&dir, &spec, &o)?;
    let figures = if a.no_plots {
        Vec::new()
    } else {
        plot_mission(&dir, &dir.join("figures"), a.format.into())?
            .into_iter()
            .map(|w| w.path)
            .collect()
    };

    let burn = |k: BurnKind| o.flight.burns.iter().find(|b| b.kind == k);
    println!("reentry mission: {} -> {}", spec.name, dir.display());
    println!(
        "epoch                 {} UTC; Moon: {}",
        spec.epoch.to_calendar_string(),
        o.moon_source
    );
    println!(
        "patched conics        ΔV {:.1} m/s (Eq. 2, mean Earth–Moon distance; {:.1} m/s at the epoch's {:.0} km), burn {:.1} s (Eq. 3)",
        o.conic.dv_m_s,
        o.conic_at_epoch.dv_m_s,
        spec_distance_km(&o),
        o.eq3_burn_time_s
    );
    if let Some(b) = burn(BurnKind::Escape) {
        println!(
            "escape burn           ΔV {:.1} m/s at argument of latitude {:.2}°, {:.1} s, {:.1} kg → {:.1} kg; vacuum perigee {}",
            o.escape_dv_m_s,
            o.escape_phase_rad.to_degrees(),
            b.t_end - b.t_start,
            b.y_start[6],
            b.y_end[6],
            o.escape_perigee_altitude_m.map_or("none".into(), |h| format!("{:.1} km", h / 1e3))
        );
    }
    if let Some((t, _)) = o.flight.fig6_mark {
        println!(
            "100,000 km altitude   t = {:.3} h after the epoch (Fig. 6 ends here)",
            t / 3600.0
        );
    }
    if let (Some(dv), Some(b)) = (o.correction_dv_m_s, burn(BurnKind::Correction)) {
        println!(
            "correction burn       ΔV {:.3} m/s ({}), {:.1} s on the auxiliary engines from t = {:.3} h",
            dv,
            if o.sweep.as_ref().and_then(|s| s.target).is_some() {
                format!("root of γ = {:.3}°", spec.target_gamma_rad.to_degrees())
            } else {
                "as given".into()
            },
            b.t_end - b.t_start,
            b.t_start / 3600.0
        );
    }
    if let Some(s) = &o.sweep {
        let reached = s.cases.iter().filter(|c| c.entry.is_some()).count();
        let gs: Vec<f64> = s.cases.iter().filter_map(case_gamma_deg).collect();
        println!(
            "sweep                 {} cases, {} reach the entry interface (γ {:.2}° to {:.2}°)",
            s.cases.len(),
            reached,
            gs.iter().cloned().fold(f64::INFINITY, f64::min),
            gs.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        );
    }
    print_entry(&spec, &o);
    println!(
        "status                {}{}",
        o.status,
        o.message
            .as_ref()
            .map(|m| format!(" ({m})"))
            .unwrap_or_default()
    );
    for f in files.iter().chain(figures.iter()) {
        println!("wrote                 {}", f.display());
    }
    println!(
        "wall                  {:.2} s (flight {:.2} s)",
        started.elapsed().as_secs_f64(),
        o.wall_s
    );
    Ok(if o.status == reentry::kernel::Status::Landed.as_str() {
        EXIT_OK
    } else {
        EXIT_NOT_LANDED
    })
}

/// The entry interface, the entry flight and its guidance, as `run` prints them.
fn print_entry(spec: &reentry::mission::spec::MissionSpec, o: &reentry::mission::MissionOutcome) {
    match (&o.entry, o.entry_epoch) {
        (Some(e), Some(ep)) => println!(
            "entry interface       {} UTC (t = {:.3} h): h {:.1} km, V {:.1} m/s, γ {:.3}°, ψ {:.2}°, lat {:.3}°, lon {:.3}°",
            ep.to_calendar_string(),
            o.flight.t / 3600.0,
            e.altitude_m / 1e3,
            e.velocity_m_s,
            e.gamma_rad.to_degrees(),
            e.heading_rad.to_degrees(),
            e.latitude_rad.to_degrees(),
            e.longitude_rad.to_degrees()
        ),
        _ => println!(
            "entry interface       not reached: {}{}",
            o.flight.status.as_str(),
            o.flight.message.as_ref().map(|m| format!(" ({m})")).unwrap_or_default()
        ),
    }
    if let Some(r) = &o.entry_result {
        println!(
            "entry                 {} {:.2} kg at α {:.2}°: g_max {:.3} g, q̇_max {:.2} W/cm², Q {:.1} J/cm², TPS {:.3} %",
            spec.entry_vehicle,
            spec.entry_mass_kg,
            spec.alpha_rad.to_degrees(),
            r.g_max_entry,
            r.peak_heat_rate_w_cm2,
            r.heat_load_j_cm2,
            r.tps_fraction_pct
        );
        if let (Some(la), Some(lo)) = (r.splash_latitude_deg, r.splash_longitude_deg) {
            println!(
                "splashdown            lat {:.3}°, lon {:.3}° ({:.2}° {}, {:.2}° {}), {:.1} km downrange",
                la,
                lo,
                la.abs(),
                if la >= 0.0 { "N" } else { "S" },
                lo.abs(),
                if lo >= 0.0 { "E" } else { "W" },
                r.downrange_km.unwrap_or(f64::NAN)
            );
        }
    }
    if let Some(g) = &o.entry_guidance {
        println!(
            "guidance              {} ({}), target lat {:.4}°, lon {:.4}°",
            spec.guidance.law.first(),
            g.guidance_status,
            g.target_latitude_deg,
            g.target_longitude_deg
        );
        let km = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.3}"));
        println!(
            "miss                  {} km (downrange {}, crossrange {}); {} bank reversals, {} predictions",
            km(g.miss_km),
            km(g.miss_downrange_km),
            km(g.miss_crossrange_km),
            g.bank_reversals,
            g.guidance_predictions
        );
    }
}

fn spec_distance_km(o: &reentry::mission::MissionOutcome) -> f64 {
    // R_EM from v_M = √(μ_E / R_EM) of the epoch's conic.
    reentry::physics::constants::EARTH_MU_M3_S2 / o.conic_at_epoch.moon_speed_m_s.powi(2) / 1e3
}
