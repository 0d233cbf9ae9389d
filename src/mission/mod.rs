//! The whole mission, from a polar lunar orbit to splashdown (Section IV.A, VI.A):
//!
//! 1. **Patched conics** ([`conics`]): the escape ΔV of Eq. 2 and the burn time of Eq. 3.
//! 2. **Escape burn**: a finite OMS burn along the Moon-relative velocity, centred after
//!    `revolutions_before_burn` revolutions of the 100 km polar orbit, at the argument of
//!    latitude found by a search ([`search_escape_phase`]): the one whose vacuum perigee is
//!    nearest the target altitude.
//! 3. **Coast** in the Earth–Moon field ([`flight`]) down to 100,000 km altitude (Fig. 6).
//! 4. **Correction burn** on the auxiliary engines, its ΔV found by root-finding for the target
//!    γ at the entry interface, bracketed by the sweep of Fig. 7 ([`sweep`]).
//! 5. **Hand-over** at 120 km ([`handover`]) and the entry kernel to splashdown, with the
//!    service module jettisoned (entry mass = crew module).

pub mod conics;
pub mod error;
pub mod flight;
pub mod handover;
pub mod spec;
pub mod sweep;

use std::time::Instant;

pub use error::MissionError;

use nalgebra::Vector3;
use rayon::prelude::*;

use crate::campaign::spec::TargetSpec;
use crate::dynamics::cislunar::{position, state, velocity, CislunarState, Thrust, MASS};
use crate::dynamics::entry::Planet;
use crate::guidance::{fly_guided, GuidanceLaw, Guided, Law, Outcome, ReferenceInputs, Target};
use crate::integrate::AdaptiveSettings;
use crate::kernel::{
    simulate_recorded, CaseResult, EntryCase, EntryInterface, EntryVehicle, KernelSettings,
    TrajectoryRecorder, TrajectorySample,
};
use crate::physics::atmosphere::standard_table;
use crate::physics::constants::EARTH_RADIUS_M;
use crate::physics::ephemeris::{parse_horizons, HermiteTable, MeeusMoon, MoonEphemeris};

/// Largest Horizons table read, bytes: a record is about 250 bytes, so this holds the
/// ephemeris node cap (`spec::MAX_EPHEMERIS_NODES`) with room to spare.
const MAX_HORIZONS_BYTES: u64 = 512 << 20;
use crate::physics::gravity::{EarthMoonGravity, MOON_RADIUS_M};
use crate::physics::time::Epoch;
use crate::physics::vehicle::builtin;

use conics::{eq3_burn_time_s, LunarOrbitFrame, PatchedConic, PatchedConicInputs};
use flight::{
    fly, BurnKind, BurnPlan, CisPhase, CisSample, Environment, FlightEnd, FlightStatus, StopAt,
    Trigger,
};
use spec::{CorrectionDv, EphemerisSource, EscapeDv, EscapePhase, MissionSpec};
use sweep::{SweepCase, SweepOutcome};

/// The Moon's table for a spec: the analytic series tabulated over the mission window, or the
/// Horizons file (which must cover the window).
pub fn moon_table(spec: &MissionSpec) -> Result<HermiteTable, MissionError> {
    let t0 = spec.epoch.tdb_seconds();
    let t1 = t0 + spec.max_time_s;
    match &spec.ephemeris {
        EphemerisSource::Analytic => {
            Ok(
                HermiteTable::sample(&MeeusMoon, t0 - 86_400.0, t1 + 86_400.0, spec.table_step_s)
                    .with_interpolation(spec.interpolation),
            )
        }
        EphemerisSource::Horizons(path) => {
            let text =
                crate::campaign::spec::read_data_file(path, MAX_HORIZONS_BYTES).map_err(|why| {
                    MissionError::EphemerisFile {
                        path: path.clone(),
                        why,
                    }
                })?;
            let table = parse_horizons(&text, &path.display().to_string())
                .map_err(|source| MissionError::EphemerisFormat {
                    path: path.clone(),
                    source,
                })?
                .with_interpolation(spec.interpolation);
            let (a, b) = table.span();
            if !(table.covers(t0) && table.covers(t1)) {
                let jd = |s: f64| s / 86_400.0 + 2_451_545.0;
                return Err(MissionError::EphemerisCoverage {
                    path: path.clone(),
                    from: jd(a),
                    to: jd(b),
                    need_from: jd(t0),
                    need_to: jd(t1),
                });
            }
            Ok(table)
        }
    }
}

/// The flight environment of a spec with its Moon table.
pub fn environment<'a>(spec: &MissionSpec, moon: &'a HermiteTable) -> Environment<'a> {
    Environment {
        gravity: EarthMoonGravity {
            earth_j2: spec.earth_j2,
            moon_mu: spec.moon_mu,
            third_body: spec.third_body,
            ..EarthMoonGravity::default()
        },
        moon,
        epoch_tdb_s: spec.epoch.tdb_seconds(),
        integrator: AdaptiveSettings {
            rtol: spec.rtol,
            h_max_s: spec.max_step_s,
            h_min_s: 1e-9,
            max_steps: spec::MAX_FLIGHT_STEPS as u64,
        },
        entry_radius_m: EARTH_RADIUS_M + spec.entry_altitude_m,
        max_time_s: spec.max_time_s,
    }
}

/// The patched conics of a spec (with the mean Earth–Moon distance, and with the Moon's
/// distance at the epoch).
pub(crate) fn patched_conics(
    spec: &MissionSpec,
    env: &Environment<'_>,
) -> (PatchedConic, PatchedConic) {
    let inputs = PatchedConicInputs {
        moon_mu: spec.moon_mu,
        lunar_orbit_altitude_m: spec.lunar_orbit_altitude_m,
        entry_altitude_m: spec.entry_altitude_m,
        ..PatchedConicInputs::default()
    };
    let at_epoch = PatchedConicInputs {
        earth_moon_distance_m: env.moon_state(0.0).0.norm(),
        ..inputs
    };
    (inputs.solve(), at_epoch.solve())
}

/// The escape setup for argument of latitude `u` of the burn's midpoint: the initial state at
/// the epoch (on the orbit at `u`, so that after the whole revolutions it is back there) and
/// the escape burn, ignited half its ideal duration before the midpoint.
pub(crate) fn escape_setup(
    spec: &MissionSpec,
    env: &Environment<'_>,
    conic: &PatchedConic,
    u: f64,
    dv_m_s: f64,
) -> (CislunarState, BurnPlan) {
    let (rm, vm) = env.moon_state(0.0);
    let frame = LunarOrbitFrame::new(&rm, &vm);
    let r0 = MOON_RADIUS_M + spec.lunar_orbit_altitude_m;
    let (r, v) = frame.state(r0, spec.moon_mu, u);
    let y0 = state(&(rm + r), &(vm + v), spec.stack_mass_kg);
    let thrust = Thrust {
        force_n: spec.escape_engine.thrust_n,
        isp_s: spec.escape_engine.isp_s,
        steering: crate::dynamics::cislunar::Steering::Inertial(Vector3::x()),
    };
    let duration = thrust.duration_for_dv(spec.stack_mass_kg, dv_m_s);
    let t_mid = spec.revolutions_before_burn * conic.lunar_orbit_period_s;
    let plan = BurnPlan {
        kind: BurnKind::Escape,
        trigger: Trigger::Time((t_mid - 0.5 * duration).max(0.0)),
        engine: spec.escape_engine,
        pointing: spec.escape_pointing,
        dv_m_s,
    };
    (y0, plan)
}

/// One point of the escape-phase search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PhasePoint {
    pub phase_rad: f64,
    /// Vacuum perigee altitude, m (None: no perigee outside the Moon's sphere of influence).
    pub perigee_altitude_m: Option<f64>,
    pub status: FlightStatus,
}

/// Vacuum perigee altitude for escape phase `u`.
pub(crate) fn perigee_for_phase(
    spec: &MissionSpec,
    env: &Environment<'_>,
    conic: &PatchedConic,
    u: f64,
    dv: f64,
) -> PhasePoint {
    let (y0, plan) = escape_setup(spec, env, conic, u, dv);
    let end = fly(
        env,
        0.0,
        y0,
        CisPhase::LunarOrbit,
        &[plan],
        StopAt::Perigee,
        0.0,
        &mut (),
    );
    PhasePoint {
        phase_rad: u,
        perigee_altitude_m: (end.status == FlightStatus::Perigee)
            .then(|| position(&end.y).norm() - EARTH_RADIUS_M),
        status: end.status,
    }
}

/// The escape phase: a scan of the argument of latitude, then the root of
/// perigee(u) − target nearest the scan's lowest perigee (by regula falsi), or — when no
/// phase reaches the target — the phase of the lowest perigee (golden section).
pub fn search_escape_phase(
    spec: &MissionSpec,
    env: &Environment<'_>,
    conic: &PatchedConic,
    dv: f64,
) -> (f64, Vec<PhasePoint>) {
    let n = (std::f64::consts::TAU / spec.search_step_rad)
        .round()
        .max(8.0) as usize;
    let scan: Vec<PhasePoint> = (0..n)
        .into_par_iter()
        .map(|k| {
            let u = std::f64::consts::TAU * k as f64 / n as f64;
            perigee_for_phase(spec, env, conic, u, dv)
        })
        .collect();
    let target = spec.target_perigee_altitude_m;
    let f = |u: f64| {
        perigee_for_phase(spec, env, conic, u, dv)
            .perigee_altitude_m
            .map(|h| h - target)
    };
    let best = scan
        .iter()
        .enumerate()
        .filter_map(|(i, p)| p.perigee_altitude_m.map(|h| (i, h)))
        .min_by(|a, b| a.1.total_cmp(&b.1));
    let Some((ib, _)) = best else {
        return (scan[0].phase_rad, scan);
    };
    // Sign changes of perigee − target between neighbours (cyclic), nearest the minimum first.
    let mut brackets: Vec<(usize, usize)> = Vec::new();
    for i in 0..n {
        let j = (i + 1) % n;
        if let (Some(a), Some(b)) = (scan[i].perigee_altitude_m, scan[j].perigee_altitude_m) {
            if (a - target).signum() != (b - target).signum() {
                brackets.push((i, j));
            }
        }
    }
    let cyc = |i: usize| {
        let d = (i as isize - ib as isize).unsigned_abs();
        d.min(n - d)
    };
    brackets.sort_by_key(|&(i, j)| cyc(i).min(cyc(j)));
    let step = std::f64::consts::TAU / n as f64;
    for (i, _) in brackets {
        let a = scan[i].phase_rad;
        let b = a + step;
        let (Some(fa), Some(fb)) = (f(a), f(b)) else {
            continue;
        };
        let mut failed = false;
        let root = crate::integrate::events::locate_zero(
            |u| {
                f(u).unwrap_or_else(|| {
                    failed = true;
                    fa
                })
            },
            a,
            b,
            fa,
            fb,
            1e-9,
        );
        if !failed {
            return (root.rem_euclid(std::f64::consts::TAU), scan);
        }
    }
    // No root: the lowest perigee.
    let a = scan[ib].phase_rad - step;
    let b = scan[ib].phase_rad + step;
    let (u, _) =
        crate::integrate::events::maximize(|u| f(u).map_or(f64::NEG_INFINITY, |h| -h), a, b, 1e-7);
    (u.rem_euclid(std::f64::consts::TAU), scan)
}

/// Everything the mission produced.
#[derive(Clone, Debug)]
pub struct MissionOutcome {
    pub conic: PatchedConic,
    pub conic_at_epoch: PatchedConic,
    pub eq3_burn_time_s: f64,
    pub escape_dv_m_s: f64,
    pub escape_phase_rad: f64,
    pub escape_scan: Vec<PhasePoint>,
    /// Vacuum perigee altitude after the escape burn alone, m.
    pub escape_perigee_altitude_m: Option<f64>,
    pub correction_dv_m_s: Option<f64>,
    /// The correction burn's ignition (time, state), for restarts.
    pub correction_ignition: Option<(f64, CislunarState)>,
    pub sweep: Option<SweepOutcome>,
    pub flight: FlightEnd,
    pub samples: Vec<CisSample>,
    pub entry_epoch: Option<Epoch>,
    pub entry: Option<EntryInterface>,
    /// Inertial speed at the entry interface, m/s.
    pub entry_inertial_speed_m_s: Option<f64>,
    pub entry_result: Option<CaseResult>,
    /// The guided entry's miss against its target (`None`: unguided).
    pub entry_guidance: Option<Outcome>,
    pub entry_samples: Vec<TrajectorySample>,
    pub status: String,
    pub message: Option<String>,
    pub moon_source: String,
    pub wall_s: f64,
}

/// The entry vehicle of a spec.
pub fn entry_vehicle(spec: &MissionSpec) -> EntryVehicle {
    let mut v = builtin(&spec.entry_vehicle).expect("the spec names a built-in vehicle");
    v.mass_kg = spec.entry_mass_kg;
    EntryVehicle::at_alpha(&v, spec.alpha_rad)
}

/// Flies the entry kernel from an entry interface, under the spec's guidance if it has one
/// (an along-track target is laid out from this entry interface and its heading). The
/// guidance outcome is `None` for an unguided entry.
pub fn fly_entry(
    spec: &MissionSpec,
    ei: &EntryInterface,
    recorder: &mut TrajectoryRecorder,
) -> (CaseResult, Option<Outcome>) {
    let case = EntryCase {
        vehicle: entry_vehicle(spec),
        entry: *ei,
        bank_rad: spec.bank_rad,
    };
    let kernel = KernelSettings::default();
    let g = &spec.guidance;
    let target = match g.target {
        Some(_) if !g.guided() => None,
        Some(TargetSpec::AlongTrack {
            downrange_km,
            crossrange_km,
        }) => Some(Target::along_track(
            ei.latitude_rad,
            ei.longitude_rad,
            ei.heading_rad,
            downrange_km.unwrap_or(0.0) * 1e3,
            crossrange_km * 1e3,
        )),
        Some(TargetSpec::Geographic {
            latitude_deg,
            longitude_deg,
        }) => Some(Target {
            latitude_rad: latitude_deg.to_radians(),
            longitude_rad: longitude_deg.to_radians(),
        }),
        None => None,
    };
    match target {
        None => (
            simulate_recorded(&case, &kernel, standard_table(), recorder),
            None,
        ),
        Some(target) => {
            let reference = (g.law.first() == GuidanceLaw::TerminalPoint).then(|| {
                ReferenceInputs::for_target(
                    &case.vehicle,
                    ei,
                    case.bank_rad,
                    &target,
                    &g.settings,
                    Planet::earth(kernel.rotating_earth),
                    standard_table(),
                )
                .build()
            });
            let guided = Guided {
                law: Law::of(g.law.first(), reference.as_ref()),
                settings: g.settings,
                limits: g.limits,
                target,
                onboard: case.vehicle,
            };
            let (r, outcome) = fly_guided(&case, &kernel, standard_table(), recorder, &guided);
            (r, Some(outcome))
        }
    }
}

/// The correction burn plan with ΔV `dv` ignited at `t_ign`.
pub(crate) fn correction_at(spec: &MissionSpec, t_ign: f64, dv: f64) -> BurnPlan {
    BurnPlan {
        kind: BurnKind::Correction,
        trigger: Trigger::Time(t_ign),
        engine: spec.correction_engine,
        pointing: spec.correction_pointing,
        dv_m_s: dv,
    }
}

/// Flies the mission of `spec`. `progress` gets one line per stage.
pub fn run_mission(
    spec: &MissionSpec,
    progress: &mut dyn FnMut(&str),
) -> Result<MissionOutcome, MissionError> {
    let started = Instant::now();
    let table = moon_table(spec)?;
    let env = environment(spec, &table);
    let (conic, conic_at_epoch) = patched_conics(spec, &env);
    let escape_dv = match spec.escape_dv {
        EscapeDv::PatchedConic => conic.dv_m_s,
        EscapeDv::Fixed(x) => x,
    };
    let eq3 = eq3_burn_time_s(escape_dv, spec.stack_mass_kg, spec.escape_engine.thrust_n);
    progress(&format!(
        "patched conics: ΔV {:.1} m/s (Eq. 2), burn {:.1} s (Eq. 3); escape ΔV flown {:.1} m/s",
        conic.dv_m_s, eq3, escape_dv
    ));

    let (phase, scan) = match spec.escape_phase {
        EscapePhase::Fixed(u) => (u, Vec::new()),
        EscapePhase::Search => search_escape_phase(spec, &env, &conic, escape_dv),
    };
    let perigee = perigee_for_phase(spec, &env, &conic, phase, escape_dv).perigee_altitude_m;
    progress(&format!(
        "escape phase {:.3}° (argument of latitude of the burn's midpoint): vacuum perigee {}",
        phase.to_degrees(),
        perigee.map_or("none".to_string(), |h| format!("{:.1} km", h / 1e3))
    ));

    // Up to the correction burn's trigger (ΔV 0 here: the trigger's state is what matters).
    let (y0, escape) = escape_setup(spec, &env, &conic, phase, escape_dv);
    let trigger = BurnPlan {
        kind: BurnKind::Correction,
        trigger: Trigger::AltitudeBelow(spec.correction_start_altitude_m),
        engine: spec.correction_engine,
        pointing: spec.correction_pointing,
        dv_m_s: 0.0,
    };
    let mut samples: Vec<CisSample> = Vec::new();
    let coast = fly(
        &env,
        0.0,
        y0,
        CisPhase::LunarOrbit,
        &[escape, trigger],
        StopAt::EntryInterface,
        spec.sample_interval_s,
        &mut samples,
    );
    let ignition = coast.ignitions.get(1).copied();

    let mut sweep_outcome = None;
    let mut correction_dv = None;
    let mut flight = coast.clone();
    if let Some((t_ign, y_ign)) = ignition {
        samples.retain(|s| s.t <= t_ign);
        if let Some(sw) = &spec.sweep {
            let s = sweep::run_sweep(spec, &env, t_ign, &y_ign, sw);
            progress(&format!(
                "correction sweep: {} cases, ΔV {:.1}–{:.1} m/s",
                s.cases.len(),
                sw.dv_min_m_s,
                sw.dv_max_m_s
            ));
            sweep_outcome = Some(s);
        }
        let dv = match spec.correction_dv {
            CorrectionDv::Fixed(x) => x,
            CorrectionDv::Target => {
                let s = sweep_outcome
                    .as_mut()
                    .expect("the spec requires a sweep for targeting");
                let root = sweep::target_gamma(spec, &env, t_ign, &y_ign, &s.cases)?;
                s.target = Some(root);
                root.dv_m_s
            }
        };
        correction_dv = Some(dv);
        let mut tail: Vec<CisSample> = Vec::new();
        let end = fly(
            &env,
            t_ign,
            y_ign,
            CisPhase::Coast,
            &[correction_at(spec, t_ign, dv)],
            StopAt::EntryInterface,
            spec.sample_interval_s,
            &mut tail,
        );
        samples.extend(
            tail.into_iter()
                .filter(|s| s.t > t_ign || s.phase != CisPhase::Coast),
        );
        let mut burns = coast.burns.clone();
        burns.retain(|b| b.kind == BurnKind::Escape);
        burns.extend(end.burns.iter().copied());
        let mut ignitions = coast.ignitions.clone();
        ignitions.truncate(1);
        ignitions.extend(end.ignitions.iter().copied());
        flight = FlightEnd {
            burns,
            ignitions,
            fig6_mark: coast.fig6_mark.or(end.fig6_mark),
            steps: coast.steps + end.steps,
            ..end
        };
    }

    let mut outcome = MissionOutcome {
        conic,
        conic_at_epoch,
        eq3_burn_time_s: eq3,
        escape_dv_m_s: escape_dv,
        escape_phase_rad: phase,
        escape_scan: scan,
        escape_perigee_altitude_m: perigee,
        correction_dv_m_s: correction_dv,
        correction_ignition: ignition,
        sweep: sweep_outcome,
        flight: flight.clone(),
        samples,
        entry_epoch: None,
        entry: None,
        entry_inertial_speed_m_s: None,
        entry_result: None,
        entry_guidance: None,
        entry_samples: Vec::new(),
        status: flight.status.as_str().to_string(),
        message: flight.message.clone(),
        moon_source: table.describe(),
        wall_s: 0.0,
    };
    if ignition.is_none() && flight.status == FlightStatus::EntryInterface {
        outcome.message = Some(format!(
            "reached the entry interface without descending through the correction burn's {} km",
            spec.correction_start_altitude_m / 1e3
        ));
    }
    if flight.status == FlightStatus::EntryInterface {
        fly_the_entry(spec, &flight, &mut outcome, progress);
    }
    outcome.wall_s = started.elapsed().as_secs_f64();
    Ok(outcome)
}

/// The entry from the interface `flight` reached, flown on the entry kernel: its hand-over
/// state and results into `outcome`.
fn fly_the_entry(
    spec: &MissionSpec,
    flight: &FlightEnd,
    outcome: &mut MissionOutcome,
    progress: &mut dyn FnMut(&str),
) {
    let epoch = spec.epoch.plus_seconds(flight.t);
    let ei = handover::entry_interface(
        &position(&flight.y),
        &velocity(&flight.y),
        epoch,
        spec.earth_orientation,
    );
    progress(&format!(
        "entry interface {}: V {:.1} m/s, γ {:.3}°, ψ {:.2}°, lat {:.3}°, lon {:.3}°; stack {:.1} kg → crew module {:.2} kg",
        epoch.to_calendar_string(),
        ei.velocity_m_s,
        ei.gamma_rad.to_degrees(),
        ei.heading_rad.to_degrees(),
        ei.latitude_rad.to_degrees(),
        ei.longitude_rad.to_degrees(),
        flight.y[MASS],
        spec.entry_mass_kg
    ));
    let mut rec = TrajectoryRecorder::new(spec.entry_interval_s);
    let (r, guidance) = fly_entry(spec, &ei, &mut rec);
    outcome.entry_guidance = guidance;
    outcome.status = r.status.as_str().to_string();
    outcome.message = r.message.as_ref().map(|m| m.to_string());
    outcome.entry_epoch = Some(epoch);
    outcome.entry = Some(ei);
    outcome.entry_inertial_speed_m_s = Some(velocity(&flight.y).norm());
    outcome.entry_result = Some(r);
    outcome.entry_samples = rec.into_samples();
}

/// A sweep case's γ at the entry interface in degrees (None: did not reach it).
pub fn case_gamma_deg(c: &SweepCase) -> Option<f64> {
    c.entry.map(|e| e.gamma_rad.to_degrees())
}
