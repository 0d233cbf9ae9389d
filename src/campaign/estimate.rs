//! What a campaign will cost, measured before it runs (`reentry validate`): a few of its own
//! cases, spread over its case ids (so over its vehicles, laws and design), flown one after
//! the other on this machine, and the terminal-point references timed as they are built. Guided cases
//! cost a thousand times an unguided one, so a table of cases per second would mislead; the
//! campaign's own cases do not.

use std::time::{Duration, Instant};

use super::expand::Expansion;
use super::references::reference_of_case;
use super::runner::fly_expanded;
use super::spec::CampaignSpec;
use crate::guidance::{GuidanceLaw, Law};

/// Cases flown at most, and the time after which no more are started.
const MAX_SAMPLES: u64 = 24;
const BUDGET: Duration = Duration::from_millis(1500);
/// Design points expanded at most to count the distinct references exactly.
const MAX_POINTS_COUNTED: u64 = 200_000;

/// The measured cost of a campaign, in CPU seconds of one thread.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Cases flown to measure, and their mean cost, s.
    pub sampled: u64,
    pub per_case_s: f64,
    /// The terminal-point references: how many the campaign builds (an upper bound when `exact` is
    /// false), and the mean cost of one, s (0 without that law).
    pub references: u64,
    pub references_exact: bool,
    pub per_reference_s: f64,
    /// All the campaign's cases and references on one thread, s.
    pub total_s: f64,
}

impl Estimate {
    /// The wall time on `threads` threads, s (the runner scales near-linearly).
    pub fn wall_s(&self, threads: usize) -> f64 {
        self.total_s / threads.max(1) as f64
    }
}

/// Flies a sample of `spec`'s cases and times them.
pub fn estimate(spec: &CampaignSpec) -> Estimate {
    let exp = Expansion::new(spec);
    let total = exp.total_cases();
    let laws = spec.guidance.law.as_slice().len().max(1) as u64;
    let per_law = exp.cases_per_law();
    // Round by round, one case of each law (laws cost very differently), each law's cases
    // spread evenly over its ids (its vehicles and design); every law is sampled at least
    // once whatever the budget.
    let rounds = per_law.min(MAX_SAMPLES.div_ceil(laws));
    let ids = (0..rounds).flat_map(|k| {
        (0..laws).map(move |l| {
            let within = if rounds > 1 {
                k * (per_law - 1) / (rounds - 1)
            } else {
                0
            };
            l * per_law + within
        })
    });
    let started = Instant::now();
    let (mut flown, mut flight_s) = (0u64, 0.0);
    let (mut built, mut reference_s) = (0u64, 0.0);
    for id in ids {
        if flown >= laws && started.elapsed() > BUDGET {
            break;
        }
        let x = exp.case(id);
        let reference = (x.inputs.guidance_law == GuidanceLaw::TerminalPoint && x.target.is_some())
            .then(|| {
                let t0 = Instant::now();
                let r = reference_of_case(spec, &x);
                reference_s += t0.elapsed().as_secs_f64();
                built += 1;
                r
            });
        let law = match &reference {
            Some(r) => Law::TerminalPoint(r.as_ref().ok()),
            None => Law::of(x.inputs.guidance_law, None),
        };
        let t0 = Instant::now();
        let row = fly_expanded(
            x,
            &spec.kernel,
            &spec.guidance.settings,
            &spec.guidance.limits,
            law,
            None,
        );
        std::hint::black_box(&row);
        flight_s += t0.elapsed().as_secs_f64();
        flown += 1;
    }
    let per_case_s = flight_s / flown.max(1) as f64;
    let per_reference_s = if built > 0 {
        reference_s / built as f64
    } else {
        0.0
    };
    let (references, references_exact) = if built == 0 {
        (0, true)
    } else if exp.cases_per_law() <= MAX_POINTS_COUNTED {
        (exp.references_needed(), true)
    } else {
        (exp.cases_per_law(), false)
    };
    Estimate {
        sampled: flown,
        per_case_s,
        references,
        references_exact,
        per_reference_s,
        total_s: per_case_s * total as f64 + per_reference_s * references as f64,
    }
}
