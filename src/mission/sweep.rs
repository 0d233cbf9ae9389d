//! The correction-burn sweep of Fig. 7 and the ΔV that gives a chosen γ at the entry
//! interface.
//!
//! Every case restarts from the same state — the spacecraft descending through the
//! correction burn's trigger altitude (100,000 km by default), "the most recent point" of
//! Section VI.A — burns its ΔV on the auxiliary engines and coasts to the entry interface,
//! where γ, V and ψ are read through the hand-over. The cases run in parallel (rayon). The
//! target ΔV is the root of γ(ΔV) − γ_target inside the sweep's first bracketing pair of
//! neighbouring cases, found by Illinois regula falsi ([`locate_zero`]) to 1e-6 m/s.
//!
//! A case that misses the Earth has no γ; for the root-finding it is given the continuous
//! extension γ̃ = (h_p − h_EI) / R_E (rad, positive) from its vacuum perigee h_p: γ at the entry
//! interface goes to 0 as the perigee rises to the interface, so γ̃ joins it there, and a
//! bracket may have a missing case at one end.

use rayon::prelude::*;

use super::flight::{fly, CisPhase, Environment, FlightStatus, StopAt};
use super::handover::entry_interface;
use super::spec::{MissionSpec, SweepSpec};
use super::{correction_at, fly_entry};
use crate::dynamics::cislunar::{position, velocity, CislunarState};
use crate::integrate::events::locate_zero;
use crate::kernel::{CaseResult, EntryInterface, TrajectoryRecorder};
use crate::physics::constants::EARTH_RADIUS_M;

/// One case of the sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepCase {
    pub dv_m_s: f64,
    pub status: FlightStatus,
    /// Mission time at the entry interface, s.
    pub entry_time_s: Option<f64>,
    pub entry: Option<EntryInterface>,
    /// Closest approach to the Earth when the case misses it, m above the surface.
    pub miss_perigee_altitude_m: Option<f64>,
    /// The entry kernel's results, when the sweep flies the entries.
    pub result: Option<CaseResult>,
}

/// The root of γ(ΔV) = γ_target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TargetRoot {
    pub dv_m_s: f64,
    pub gamma_rad: f64,
    pub evaluations: usize,
}

/// The sweep's cases and, when targeting, the root.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepOutcome {
    pub cases: Vec<SweepCase>,
    pub target: Option<TargetRoot>,
}

/// Flies one correction ΔV from the ignition state to the entry interface.
pub(crate) fn fly_correction(
    spec: &MissionSpec,
    env: &Environment<'_>,
    t_ign: f64,
    y_ign: &CislunarState,
    dv: f64,
) -> SweepCase {
    let end = fly(
        env,
        t_ign,
        *y_ign,
        CisPhase::Coast,
        &[correction_at(spec, t_ign, dv)],
        StopAt::EntryInterface,
        0.0,
        &mut (),
    );
    let entry = (end.status == FlightStatus::EntryInterface).then(|| {
        entry_interface(
            &position(&end.y),
            &velocity(&end.y),
            spec.epoch.plus_seconds(end.t),
            spec.earth_orientation,
        )
    });
    SweepCase {
        dv_m_s: dv,
        status: end.status,
        entry_time_s: entry.map(|_| end.t),
        entry,
        miss_perigee_altitude_m: (end.status == FlightStatus::MissedEarth)
            .then(|| position(&end.y).norm() - EARTH_RADIUS_M),
        result: None,
    }
}

/// The sweep's ΔV values, evenly spaced from min to max.
pub(crate) fn sweep_values(s: &SweepSpec) -> Vec<f64> {
    (0..s.count)
        .map(|k| s.dv_min_m_s + (s.dv_max_m_s - s.dv_min_m_s) * k as f64 / (s.count - 1) as f64)
        .collect()
}

/// Runs the sweep in parallel.
pub(crate) fn run_sweep(
    spec: &MissionSpec,
    env: &Environment<'_>,
    t_ign: f64,
    y_ign: &CislunarState,
    s: &SweepSpec,
) -> SweepOutcome {
    let cases = sweep_values(s)
        .into_par_iter()
        .map(|dv| {
            let mut c = fly_correction(spec, env, t_ign, y_ign, dv);
            if s.fly_entry {
                if let Some(ei) = &c.entry {
                    let (r, _) = fly_entry(spec, ei, &mut TrajectoryRecorder::new(f64::INFINITY));
                    c.result = Some(r);
                }
            }
            c
        })
        .collect();
    SweepOutcome {
        cases,
        target: None,
    }
}

/// γ at the entry interface, or for a case that misses the Earth the continuous extension
/// (h_p − h_EI) / R_E (see the module docs), rad.
pub(crate) fn extended_gamma(spec: &MissionSpec, c: &SweepCase) -> Option<f64> {
    match (c.entry, c.miss_perigee_altitude_m) {
        (Some(e), _) => Some(e.gamma_rad),
        (None, Some(hp)) => Some((hp - spec.entry_altitude_m) / EARTH_RADIUS_M),
        _ => None,
    }
}

/// The correction ΔV for the spec's target γ, bracketed by neighbouring sweep cases.
pub(crate) fn target_gamma(
    spec: &MissionSpec,
    env: &Environment<'_>,
    t_ign: f64,
    y_ign: &CislunarState,
    cases: &[SweepCase],
) -> Result<TargetRoot, super::MissionError> {
    let target = spec.target_gamma_rad;
    let g = |c: &SweepCase| extended_gamma(spec, c).map(|x| x - target);
    let bracket = cases.windows(2).find_map(|w| match (g(&w[0]), g(&w[1])) {
        (Some(a), Some(b)) if a.signum() != b.signum() || a == 0.0 => {
            Some((w[0].dv_m_s, w[1].dv_m_s, a, b))
        }
        _ => None,
    });
    let Some((a, b, ga, gb)) = bracket else {
        let reached: Vec<String> = cases
            .iter()
            .filter_map(|c| {
                c.entry
                    .map(|e| format!("{:.1} m/s → {:.3}°", c.dv_m_s, e.gamma_rad.to_degrees()))
            })
            .collect();
        return Err(super::MissionError::NoBracket {
            target_deg: target.to_degrees(),
            reached: if reached.is_empty() {
                "none".to_string()
            } else {
                reached.join(", ")
            },
        });
    };
    if ga == 0.0 {
        return Ok(TargetRoot {
            dv_m_s: a,
            gamma_rad: target,
            evaluations: 0,
        });
    }
    let mut evaluations = 0usize;
    let mut lost = false;
    let dv = locate_zero(
        |dv| {
            evaluations += 1;
            match g(&fly_correction(spec, env, t_ign, y_ign, dv)) {
                Some(x) => x,
                None => {
                    lost = true;
                    ga
                }
            }
        },
        a,
        b,
        ga,
        gb,
        1e-6,
    );
    if lost {
        return Err(super::MissionError::Discontinuous { a, b });
    }
    let c = fly_correction(spec, env, t_ign, y_ign, dv);
    let gamma = c.entry.map(|e| e.gamma_rad).unwrap_or(f64::NAN);
    Ok(TargetRoot {
        dv_m_s: dv,
        gamma_rad: gamma,
        evaluations: evaluations + 1,
    })
}
