//! The case loop: step, look for events on the step's dense output, refine peaks, change
//! phase at events, until splashdown or another ending.

use std::borrow::Cow;

use super::case::{Descent, EntryCase, KernelSettings};
use super::descent;
use super::peak::PeakTracker;
use super::result::{CaseResult, Status};
use super::trajectory::{Phase, TrajectorySample, TrajectorySink};
use crate::dynamics::entry::{
    AeroConfig, Canopy, EntryDynamics, EntryState, Planet, GAMMA, H, HEAT, LAT, LON, N, PSI, V,
};
use crate::integrate::events::locate_zero;
use crate::integrate::{DormandPrince54, IntegratorChoice, Propagator, Rk4, State, Stats, Step};
use crate::physics::density::DensityModel;
use crate::physics::heating::{tps_mass_fraction_pct, J_M2_PER_J_CM2};

/// Events are located to this precision in time, s (the requirement is 1 ms).
const EVENT_TIME_TOL_S: f64 = 1e-7;
/// Step budget of the fixed-step method (the adaptive one has its own setting).
const RK4_MAX_STEPS: u64 = 10_000_000;

/// Flies one case and returns its results.
pub fn simulate<D: DensityModel>(
    case: &EntryCase,
    settings: &KernelSettings,
    air: &D,
) -> CaseResult {
    simulate_recorded(case, settings, air, &mut ())
}

/// Flies one case, offering samples of its time history to `sink`.
pub fn simulate_recorded<D: DensityModel, S: TrajectorySink>(
    case: &EntryCase,
    settings: &KernelSettings,
    air: &D,
    sink: &mut S,
) -> CaseResult {
    match settings.integrator {
        IntegratorChoice::Adaptive(a) => {
            let prop = DormandPrince54::new(a, abs_tolerance(a.rtol, Phase::Entry));
            fly(prop, case, settings, air, sink)
        }
        IntegratorChoice::Rk4 { dt_s } => {
            fly(Rk4::new(dt_s, RK4_MAX_STEPS), case, settings, air, sink)
        }
    }
}

/// Per-component absolute tolerance: rtol times the size at which each component's error
/// starts to matter. Under the canopies the speed is tens of m/s and the flight turns vertical:
/// γ and ψ barely move the splash point and 1e-3 m/s of speed is far below what the loads
/// need, so the scales there give (at the default rtol) 1 mm/s, 3 mrad, 1 cm, 6 mm of
/// position and 1e-2 J/cm² of heat load.
fn abs_tolerance(rtol: f64, phase: Phase) -> State<N> {
    // V (m/s), γ, ψ (rad), h (m), θ, φ (rad), Q (J/m²)
    let scale = match phase {
        Phase::Entry => [1.0e3, 1.0, 1.0, 1.0e4, 1.0, 1.0, 1.0e6],
        Phase::Drogue | Phase::Main => [3.0e4, 1.0e4, 1.0e9, 3.0e4, 3.0e-3, 3.0e-3, 3.0e8],
    };
    State::<N>::from(scale) * rtol
}

#[derive(Clone, Copy, PartialEq)]
enum Event {
    Deploy,
    Splash,
    SkipOut,
}

fn fly<P: Propagator<N>, D: DensityModel, S: TrajectorySink>(
    mut prop: P,
    case: &EntryCase,
    settings: &KernelSettings,
    air: &D,
    sink: &mut S,
) -> CaseResult {
    let v = &case.vehicle;
    let e = &case.entry;
    let capsule_cd_area = v.c_d * v.reference_area_m2;
    let mut dyn_ = EntryDynamics {
        planet: Planet::earth(settings.rotating_earth),
        density: air,
        mass_kg: v.mass_kg,
        aero: AeroConfig {
            cd_area_m2: capsule_cd_area,
            cl_area_m2: v.c_l * v.reference_area_m2,
            cos_bank: case.bank_rad.cos(),
            sin_bank: case.bank_rad.sin(),
            canopy: None,
        },
        heat_coeff: settings.heating_k / v.nose_radius_m.sqrt(),
    };
    let mut y = EntryState::from([
        e.velocity_m_s,
        e.gamma_rad,
        e.heading_rad,
        e.altitude_m,
        e.longitude_rad,
        e.latitude_rad,
        0.0,
    ]);
    let mut t = 0.0;
    let mut phase = Phase::Entry;
    let mut prev: Option<Step<N>> = None;
    let mut g_entry = PeakTracker::default();
    // Loads under the canopies; g_max is the larger of this and g_max_entry (one tracker per
    // phase, so the entry's peak is not searched twice).
    let mut g_canopy = PeakTracker::default();
    let mut heat = PeakTracker::default();
    let mut r = CaseResult {
        status: Status::Failed,
        message: None,
        g_max_entry: 0.0,
        g_max: 0.0,
        survivable: false,
        peak_heat_rate_w_cm2: 0.0,
        heat_load_j_cm2: 0.0,
        tps_fraction_pct: 0.0,
        g_max_entry_time_s: 0.0,
        peak_heat_rate_time_s: 0.0,
        drogue_time_s: None,
        drogue_altitude_m: None,
        main_time_s: None,
        main_altitude_m: None,
        splash_time_s: None,
        splash_latitude_deg: None,
        splash_longitude_deg: None,
        splash_speed_m_s: None,
        downrange_km: None,
        final_time_s: 0.0,
        steps: 0,
        rhs_evals: 0,
    };
    if sink.wants_samples() {
        sink.record(sample(&dyn_, phase, t, &y));
    }
    // Work of the quasi-steady descent, when it is used.
    let mut extra = Stats::default();
    // Observables at the current point (carried from the end of the last step).
    let mut here = dyn_.observe(t, &y);

    loop {
        // A deploy condition already met when a phase starts (e.g. a case that begins
        // subsonic) fires at once rather than never.
        if let Some(m) = deploy_mach(phase, case) {
            if here.mach <= m {
                phase = deploy(phase, t, &y, case, capsule_cd_area, &mut dyn_, &mut r);
                here = dyn_.observe(t, &y);
                prop.restart();
                prop.set_abs_tolerance(abs_tolerance(rtol_of(settings), phase));
                prev = None;
                for p in [&mut g_entry, &mut g_canopy, &mut heat] {
                    p.begin_phase();
                }
                continue;
            }
        }
        if t >= settings.max_time_s {
            if y[H] > e.altitude_m {
                r.status = Status::SkipOut;
                r.message = Some("still above the entry interface at the time limit".into());
            } else {
                r.status = Status::TimeLimit;
                r.message = Some("flight-time limit reached inside the atmosphere".into());
            }
            break;
        }
        let step = match prop.step(&dyn_, t, &y, settings.max_time_s) {
            Ok(s) => s,
            Err(err) => {
                r.status = Status::Failed;
                r.message = Some(Cow::Owned(format!(
                    "integration failed in the {} phase: {err}",
                    phase.as_str()
                )));
                break;
            }
        };
        let y1 = step.y1;
        let (t0, t1) = (step.t0, step.t1());

        // Earliest event inside the step.
        let mut event: Option<(f64, Event)> = None;
        let mut consider = |te: f64, ev: Event| {
            if event.is_none_or(|(tb, _)| te < tb) {
                event = Some((te, ev));
            }
        };
        if y[H] > 0.0 && y1[H] <= 0.0 {
            let te = locate_zero(
                |t| step.eval_component(t, H),
                t0,
                t1,
                y[H],
                y1[H],
                EVENT_TIME_TOL_S,
            );
            consider(te, Event::Splash);
        }
        let skip = settings.skip_out_altitude_m;
        if y[H] < skip && y1[H] >= skip {
            let g = |t: f64| step.eval_component(t, H) - skip;
            let te = locate_zero(g, t0, t1, y[H] - skip, y1[H] - skip, EVENT_TIME_TOL_S);
            consider(te, Event::SkipOut);
        }
        let at_t1 = dyn_.observe(t1, &y1);
        if let Some(m) = deploy_mach(phase, case) {
            let (g0, g1) = (here.mach - m, at_t1.mach - m);
            if g0 > 0.0 && g1 <= 0.0 {
                let g = |t: f64| dyn_.mach(&step.eval(t)) - m;
                consider(
                    locate_zero(g, t0, t1, g0, g1, EVENT_TIME_TOL_S),
                    Event::Deploy,
                );
            }
        }
        let (t_end, y_end, at_end) = match event {
            Some((te, _)) => {
                let ye = step.eval(te);
                (te, ye, dyn_.observe(te, &ye))
            }
            None => (t1, y1, at_t1),
        };

        // Peaks over the part of the step actually flown in this phase.
        let kinks = air.kinks_m();
        let load = |t: f64, s: &EntryState| dyn_.load_factor(t, s);
        let (l0, l1) = (here.load_factor, at_end.load_factor);
        if phase == Phase::Entry {
            g_entry.observe(prev.as_ref(), &step, t_end, (l0, l1), kinks, load);
        } else {
            g_canopy.observe(prev.as_ref(), &step, t_end, (l0, l1), kinks, load);
        }
        let qdot = |_t: f64, s: &EntryState| dyn_.heat_rate(s);
        heat.observe(
            prev.as_ref(),
            &step,
            t_end,
            (here.heat_rate, at_end.heat_rate),
            kinks,
            qdot,
        );
        here = at_end;

        prev = Some(step);
        t = t_end;
        y = y_end;
        if sink.wants_samples() {
            sink.record(sample(&dyn_, phase, t, &y));
        }

        match event {
            None => {
                if phase == Phase::Main
                    && settings.descent == Descent::QuasiSteady
                    && descent::ready(&dyn_, t, &y)
                {
                    let rtol = rtol_of(settings);
                    let wants = sink.wants_samples();
                    let done = descent::descend(&dyn_, t, &y, rtol, |ts, ys| {
                        if wants {
                            sink.record(sample(&dyn_, phase, ts, ys));
                        }
                    });
                    match done {
                        Ok(s) => {
                            extra = s.stats;
                            t = s.time_s;
                            y = s.state;
                            land(&mut r, t, &y, e, dyn_.planet.radius_m);
                        }
                        Err(err) => {
                            r.status = Status::Failed;
                            r.message =
                                Some(Cow::Owned(format!("quasi-steady descent failed: {err}")));
                        }
                    }
                    break;
                }
            }
            Some((_, Event::Splash)) => {
                land(&mut r, t, &y, e, dyn_.planet.radius_m);
                break;
            }
            Some((_, Event::SkipOut)) => {
                r.status = Status::SkipOut;
                r.message = Some("climbed through the skip-out altitude".into());
                break;
            }
            Some((_, Event::Deploy)) => {
                phase = deploy(phase, t, &y, case, capsule_cd_area, &mut dyn_, &mut r);
                here = dyn_.observe(t, &y);
                prop.restart();
                prop.set_abs_tolerance(abs_tolerance(rtol_of(settings), phase));
                prev = None;
                for p in [&mut g_entry, &mut g_canopy, &mut heat] {
                    p.begin_phase();
                }
                if sink.wants_samples() {
                    sink.record(sample(&dyn_, phase, t, &y));
                }
            }
        }
    }

    let stats = prop.stats();
    r.steps = stats.accepted + extra.accepted;
    r.rhs_evals = stats.rhs_evals + extra.rhs_evals;
    r.final_time_s = t;
    r.g_max_entry = g_entry.value;
    r.g_max_entry_time_s = g_entry.time_s;
    r.g_max = g_entry.value.max(g_canopy.value);
    r.peak_heat_rate_w_cm2 = heat.value / J_M2_PER_J_CM2;
    r.peak_heat_rate_time_s = heat.time_s;
    r.heat_load_j_cm2 = y[HEAT] / J_M2_PER_J_CM2;
    r.tps_fraction_pct = tps_mass_fraction_pct(r.heat_load_j_cm2);
    r.survivable = r.status == Status::Landed && r.g_max_entry < settings.g_limit;
    sanitize(&mut r);
    r
}

/// Records splashdown at `(t, y)`.
fn land(
    r: &mut CaseResult,
    t: f64,
    y: &EntryState,
    e: &super::case::EntryInterface,
    radius_m: f64,
) {
    r.status = Status::Landed;
    r.splash_time_s = Some(t);
    r.splash_latitude_deg = Some(y[LAT].to_degrees());
    r.splash_longitude_deg = Some(wrap_deg(y[LON].to_degrees()));
    r.splash_speed_m_s = Some(y[V]);
    r.downrange_km =
        Some(great_circle_rad(e.latitude_rad, e.longitude_rad, y[LAT], y[LON]) * radius_m / 1e3);
}

/// The relative tolerance of the case's adaptive pieces. RK4 has none of its own (it ignores
/// absolute tolerances too), so the quasi-steady descent flown after it uses a tight one.
fn rtol_of(settings: &KernelSettings) -> f64 {
    match settings.integrator {
        IntegratorChoice::Adaptive(a) => a.rtol,
        IntegratorChoice::Rk4 { .. } => 1e-9,
    }
}

/// The Mach number that ends `phase`, if a canopy deploys at its end.
fn deploy_mach(phase: Phase, case: &EntryCase) -> Option<f64> {
    match phase {
        Phase::Entry => Some(case.vehicle.drogue.deploy_mach),
        Phase::Drogue => Some(case.vehicle.main.deploy_mach),
        Phase::Main => None,
    }
}

/// Opens the next canopy at `(t, y)`: lift is gone once the drogues are out (Section V.E);
/// the capsule's own drag stays.
fn deploy<D: DensityModel>(
    phase: Phase,
    t: f64,
    y: &EntryState,
    case: &EntryCase,
    capsule_cd_area: f64,
    dyn_: &mut EntryDynamics<'_, D>,
    r: &mut CaseResult,
) -> Phase {
    let v = &case.vehicle;
    match phase {
        Phase::Entry => {
            r.drogue_time_s = Some(t);
            r.drogue_altitude_m = Some(y[H]);
            dyn_.aero.cl_area_m2 = 0.0;
            dyn_.aero.cd_area_m2 = capsule_cd_area;
            dyn_.aero.canopy = Some(Canopy {
                deploy_time_s: t,
                cd_area_m2: v.drogue.cd_area_m2,
                fill_time_s: v.drogue.fill_time_s,
            });
            Phase::Drogue
        }
        Phase::Drogue | Phase::Main => {
            r.main_time_s = Some(t);
            r.main_altitude_m = Some(y[H]);
            dyn_.aero.cd_area_m2 = if v.release_drogues_at_main {
                capsule_cd_area
            } else {
                capsule_cd_area + v.drogue.cd_area_m2
            };
            dyn_.aero.canopy = Some(Canopy {
                deploy_time_s: t,
                cd_area_m2: v.main.cd_area_m2,
                fill_time_s: v.main.fill_time_s,
            });
            Phase::Main
        }
    }
}

fn sample<D: DensityModel>(
    dyn_: &EntryDynamics<'_, D>,
    phase: Phase,
    t: f64,
    y: &EntryState,
) -> TrajectorySample {
    TrajectorySample {
        time_s: t,
        phase,
        altitude_m: y[H],
        velocity_m_s: y[V],
        gamma_deg: y[GAMMA].to_degrees(),
        heading_deg: y[PSI].to_degrees(),
        latitude_deg: y[LAT].to_degrees(),
        longitude_deg: wrap_deg(y[LON].to_degrees()),
        mach: dyn_.mach(y),
        load_factor_g: dyn_.load_factor(t, y),
        heat_rate_w_cm2: dyn_.heat_rate(y) / J_M2_PER_J_CM2,
        heat_load_j_cm2: y[HEAT] / J_M2_PER_J_CM2,
    }
}

/// Longitude in (−180°, 180°].
pub(crate) fn wrap_deg(lon: f64) -> f64 {
    let w = (lon + 180.0).rem_euclid(360.0) - 180.0;
    if w == -180.0 {
        180.0
    } else {
        w
    }
}

/// Central angle between two points on a sphere (haversine, well-conditioned for short arcs).
pub(crate) fn great_circle_rad(lat1: f64, lon1: f64, lat2: f64, lon2: f64) -> f64 {
    let s_lat = ((lat2 - lat1) / 2.0).sin();
    let s_lon = ((lon2 - lon1) / 2.0).sin();
    let a = s_lat * s_lat + lat1.cos() * lat2.cos() * s_lon * s_lon;
    2.0 * a.sqrt().min(1.0).asin()
}

/// A result never carries NaN: a failure can leave non-finite values behind, which become 0
/// with the failure already in `status` and `message`.
fn sanitize(r: &mut CaseResult) {
    let mut bad = false;
    for x in [
        &mut r.g_max_entry,
        &mut r.g_max,
        &mut r.peak_heat_rate_w_cm2,
        &mut r.heat_load_j_cm2,
        &mut r.tps_fraction_pct,
        &mut r.g_max_entry_time_s,
        &mut r.peak_heat_rate_time_s,
        &mut r.final_time_s,
    ] {
        if !x.is_finite() {
            *x = 0.0;
            bad = true;
        }
    }
    if bad {
        r.survivable = false;
        if r.status != Status::Failed {
            r.status = Status::Failed;
            r.message = Some("non-finite result".into());
        }
    }
    for x in [
        &mut r.drogue_time_s,
        &mut r.drogue_altitude_m,
        &mut r.main_time_s,
        &mut r.main_altitude_m,
        &mut r.splash_time_s,
        &mut r.splash_latitude_deg,
        &mut r.splash_longitude_deg,
        &mut r.splash_speed_m_s,
        &mut r.downrange_km,
    ] {
        if x.is_some_and(|v| !v.is_finite()) {
            *x = None;
        }
    }
}
