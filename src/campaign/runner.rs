//! Flying a campaign's batches: each batch's cases in parallel, handed whole to a
//! [`BatchSink`] (the store writes, journals and checkpoints them; a test or a Python binding
//! may keep them in memory). The campaign layer knows nothing of files.
//!
//! Work is parallel over batches and, inside a batch, over cases (rayon's work stealing keeps
//! both cores busy for a one-batch campaign and for a million-case one alike). A batch's rows
//! live only until the sink returns, so memory does not grow with the campaign.

use std::ops::Range;
use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;

use super::expand::{ExpandedCase, Expansion};
use super::progress::{Cancel, Observer, Progress};
use super::row::{CaseRow, DENSITY_PROFILE_STEP_KM};
use super::spec::CampaignSpec;
use crate::guidance::{fly_guided, GuidanceLaw, GuidanceSettings, Guided, Law};
use crate::kernel::control::ActuatorLimits;
use crate::kernel::{
    simulate, simulate_recorded, KernelSettings, TrajectoryRecorder, TrajectorySample,
};
use crate::physics::atmosphere::standard_table;
use crate::physics::density::DispersedAtmosphere;

/// The time history of one kept case.
pub struct History {
    pub case_id: u64,
    pub vehicle_index: u16,
    pub samples: Vec<TrajectorySample>,
}

/// One flown batch, as handed to the sink.
pub struct FlownBatch<'a> {
    pub batch: u64,
    /// In case-id order.
    pub rows: &'a [CaseRow],
    /// The kept time histories, in case-id order.
    pub histories: &'a [History],
}

/// Receives each flown batch, from worker threads, in no particular order. An error stops the
/// run (batches already handed over stay handed over).
pub trait BatchSink: Sync {
    type Error: Send;
    fn batch(&self, flown: FlownBatch<'_>) -> Result<(), Self::Error>;
}

impl<S: BatchSink + ?Sized> BatchSink for &S {
    type Error = S::Error;
    fn batch(&self, flown: FlownBatch<'_>) -> Result<(), S::Error> {
        (**self).batch(flown)
    }
}

/// Why flying the batches stopped.
#[derive(Debug, thiserror::Error)]
pub enum RunError<E> {
    #[error("starting the worker threads: {0}")]
    Threads(#[from] rayon::ThreadPoolBuildError),
    /// The sink refused a batch.
    #[error(transparent)]
    Sink(E),
    /// The run was cancelled ([`Watch::cancel`]); `done` cases were flown and handed over.
    #[error("interrupted after {done} of {total} cases (the flown batches are kept)")]
    Interrupted { done: u64, total: u64 },
}

/// What flying the batches took.
#[derive(Clone, Copy, Debug)]
pub struct Flown {
    pub cases: u64,
    pub failed: u64,
    pub wall_s: f64,
}

/// How to show a run's progress.
#[derive(Clone, Default)]
pub struct Watch {
    /// Told of progress and warnings (None: the run is silent).
    pub observer: Option<std::sync::Arc<dyn Observer>>,
    /// Stops the run between cases once cancelled: a batch not flown whole is not handed over.
    pub cancel: Cancel,
}

impl std::fmt::Debug for Watch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Watch")
            .field("observer", &self.observer.is_some())
            .field("cancel", &self.cancel.is_cancelled())
            .finish()
    }
}

/// Flies `batches` (batch number, its case ids) on `threads` worker threads (None: all
/// cores), handing each to `sink`, its progress shown (and the run cancelled) as `watch` says.
pub fn fly_batches<S: BatchSink>(
    spec: &CampaignSpec,
    exp: &Expansion<'_>,
    batches: &[(u64, Range<u64>)],
    threads: Option<usize>,
    watch: &Watch,
    sink: &S,
) -> Result<Flown, RunError<S::Error>> {
    let todo: u64 = batches.iter().map(|(_, r)| r.end - r.start).sum();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()?;
    // The laws cost very differently (a predictor-corrector case 10x an Apollo one), and the
    // threads take the batches in no fixed order: the ETA weighs each law's cases left by
    // its own mean cost (each case counted as it lands, not when its batch is written: a
    // batch of guided cases is many seconds of work in flight), and is unknown ("?") until
    // each law has some cases done.
    let per_law = exp.cases_per_law().max(1);
    let laws = spec.guidance.law.len().max(1);
    let mut left = vec![0u64; laws];
    for (_, r) in batches {
        for (l, n) in left.iter_mut().enumerate() {
            let (lo, hi) = (l as u64 * per_law, (l as u64 + 1) * per_law);
            *n += r.end.min(hi).saturating_sub(r.start.max(lo));
        }
    }
    let progress = Progress::new(todo, watch.observer.clone()).with_costs(&left);
    let computed = AtomicU64::new(0);
    let failed = AtomicU64::new(0);
    let result: Result<(), RunError<S::Error>> = pool.install(|| {
        batches.par_iter().try_for_each(|(b, range)| {
            let interrupted = || RunError::Interrupted {
                done: computed.load(Ordering::Relaxed),
                total: todo,
            };
            if watch.cancel.is_cancelled() {
                return Err(interrupted());
            }
            let (rows, histories) =
                fly_batch(exp, spec, range.clone(), &watch.cancel, Some(&progress))
                    .ok_or_else(interrupted)?;
            sink.batch(FlownBatch {
                batch: *b,
                rows: &rows,
                histories: &histories,
            })
            .map_err(RunError::Sink)?;
            let f = rows
                .iter()
                .filter(|r| r.result.status == crate::kernel::Status::Failed)
                .count() as u64;
            computed.fetch_add(rows.len() as u64, Ordering::Relaxed);
            failed.fetch_add(f, Ordering::Relaxed);
            progress.add(rows.len() as u64, f);
            Ok(())
        })
    });
    progress.finish();
    result?;
    Ok(Flown {
        cases: computed.load(Ordering::Relaxed),
        failed: failed.load(Ordering::Relaxed),
        wall_s: progress.elapsed().as_secs_f64(),
    })
}

/// Flies the cases `range` in parallel: their rows, and the histories the spec keeps (None:
/// `cancel` was set before every case had flown). Each case's law and time go to `progress`
/// as it lands, for the ETA.
pub(crate) fn fly_batch(
    exp: &Expansion<'_>,
    spec: &CampaignSpec,
    range: Range<u64>,
    cancel: &Cancel,
    progress: Option<&Progress>,
) -> Option<(Vec<CaseRow>, Vec<History>)> {
    let t = spec.output.trajectories.as_ref();
    let every = t.map_or(0, |t| t.every);
    let interval = t.map_or(1.0, |t| t.interval_s);
    // Rows go into their vector by an indexed collect (a skipped case is a None, taken out
    // in one pass: 1 % of a batch's time, where a short-circuiting collect cost 2 %), the
    // few recorded histories into another. A cancel is looked at before each case: once it
    // is set, the cases left are skipped.
    // Each case is timed for the ETA (two clock reads: tens of ns against tens of µs).
    let per_law = exp.cases_per_law().max(1);
    let (rows, histories): (Vec<Option<CaseRow>>, Vec<Option<Vec<TrajectorySample>>>) = range
        .into_par_iter()
        .map(|case_id| {
            if cancel.is_cancelled() {
                return (None, None);
            }
            let t0 = std::time::Instant::now();
            let (row, h) = fly_case(
                exp,
                spec,
                case_id,
                every > 0 && case_id % every == 0,
                interval,
            );
            if let Some(p) = progress {
                p.case_flown((case_id / per_law) as usize, t0.elapsed());
            }
            (Some(row), h)
        })
        .unzip();
    let rows: Vec<CaseRow> = rows.into_iter().collect::<Option<_>>()?;
    let histories = rows
        .iter()
        .zip(histories)
        .filter_map(|(row, s)| {
            s.map(|samples| History {
                case_id: row.input.case_id,
                vehicle_index: row.input.vehicle_index,
                samples,
            })
        })
        .collect();
    Some((rows, histories))
}

/// Expands and flies one case (recording its time history when asked).
pub fn fly_case(
    exp: &Expansion<'_>,
    spec: &CampaignSpec,
    case_id: u64,
    record: bool,
    interval_s: f64,
) -> (CaseRow, Option<Vec<TrajectorySample>>) {
    let x = exp.case(case_id);
    let law = match x.inputs.guidance_law {
        GuidanceLaw::TerminalPoint => Law::TerminalPoint(exp.references().of(&x)),
        GuidanceLaw::Apollo => Law::Apollo,
        _ => Law::PredictorCorrector,
    };
    let mut rec = record.then(|| TrajectoryRecorder::new(interval_s));
    let row = fly_expanded(
        x,
        &spec.kernel,
        &spec.guidance.settings,
        &spec.guidance.limits,
        law,
        rec.as_mut(),
    );
    (row, rec.map(TrajectoryRecorder::into_samples))
}

/// Flies one expanded case in its dispersed atmosphere, under `law` when it has a target
/// (`law` is ignored for an unguided case), into `rec` when given: the one way a case is
/// flown, for campaigns and for cases given row by row.
pub fn fly_expanded(
    x: ExpandedCase,
    kernel: &KernelSettings,
    settings: &GuidanceSettings,
    limits: &ActuatorLimits,
    law: Law<'_>,
    rec: Option<&mut TrajectoryRecorder>,
) -> CaseRow {
    let air = DispersedAtmosphere::new(
        standard_table(),
        x.density_scale,
        x.density_profile.as_ref().map(|p| &p[..]),
        DENSITY_PROFILE_STEP_KM * 1e3,
    );
    let (result, guidance) = match x.target {
        None => {
            let r = match rec {
                Some(rec) => simulate_recorded(&x.case, kernel, &air, rec),
                None => simulate(&x.case, kernel, &air),
            };
            (r, None)
        }
        Some(target) => {
            let g = Guided {
                law,
                settings: *settings,
                limits: *limits,
                target,
                onboard: x.onboard_vehicle,
            };
            let (r, outcome) = match rec {
                Some(rec) => fly_guided(&x.case, kernel, &air, rec, &g),
                None => fly_guided(&x.case, kernel, &air, &mut (), &g),
            };
            (r, Some(outcome))
        }
    };
    CaseRow {
        input: x.inputs,
        result,
        guidance,
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;
    use std::sync::Mutex;

    use super::*;
    use crate::campaign::references::References;
    use crate::campaign::spec::parse_spec;

    fn spec(text: &str) -> CampaignSpec {
        parse_spec(text, Path::new("cancel.toml")).expect("a valid spec")
    }

    const GRID: &str = r#"
        name = "cancel"
        seed = 1
        vehicles = ["truncated-sphere"]
        [design]
        kind = "grid"
        [factors]
        alpha_deg = -20.0
        gamma_deg = { start = -7.0, stop = -6.0, count = 400 }
        [output]
        batch_size = 50
    "#;

    /// Keeps (batch, rows) of what it is handed, and cancels the run at the first batch.
    struct CancelAtFirst {
        cancel: Cancel,
        got: Mutex<Vec<(u64, usize)>>,
    }

    impl BatchSink for CancelAtFirst {
        type Error = ();
        fn batch(&self, flown: FlownBatch<'_>) -> Result<(), ()> {
            self.got
                .lock()
                .unwrap()
                .push((flown.batch, flown.rows.len()));
            self.cancel.cancel();
            Ok(())
        }
    }

    #[test]
    fn a_cancelled_run_stops_after_the_batches_handed_over() {
        let spec = spec(GRID);
        let exp = Expansion::new(&spec);
        let batches: Vec<(u64, Range<u64>)> = (0..8).map(|b| (b, b * 50..(b + 1) * 50)).collect();
        let watch = Watch::default();
        let sink = CancelAtFirst {
            cancel: watch.cancel.clone(),
            got: Mutex::new(Vec::new()),
        };
        // One thread: batch 0 flies whole and is handed over, then the cancel stops the run.
        match fly_batches(&spec, &exp, &batches, Some(1), &watch, &sink) {
            Err(RunError::Interrupted { done, total }) => assert_eq!((done, total), (50, 400)),
            other => panic!("not interrupted: {:?}", other.map(|f| f.cases).err()),
        }
        assert_eq!(*sink.got.lock().unwrap(), vec![(0, 50)]);
    }

    #[test]
    fn a_cancelled_batch_is_not_flown_in_part() {
        let spec = spec(GRID);
        let exp = Expansion::new(&spec);
        let cancel = Cancel::default();
        let (rows, _) = fly_batch(&exp, &spec, 0..50, &cancel, None).expect("not cancelled");
        let ids: Vec<u64> = rows.iter().map(|r| r.input.case_id).collect();
        assert_eq!(ids, (0..50).collect::<Vec<_>>());
        cancel.cancel();
        assert!(fly_batch(&exp, &spec, 0..50, &cancel, None).is_none());
    }

    #[test]
    fn a_cancel_stops_the_terminal_point_references() {
        let spec = spec(
            r#"
            name = "cancel-terminal-point"
            seed = 1
            vehicles = ["truncated-sphere"]
            [design]
            kind = "grid"
            [factors]
            alpha_deg = -20.0
            gamma_deg = -6.13
            target_downrange_km = [2000.0, 2500.0, 3000.0]
            [guidance]
            law = "terminal-point"
            "#,
        );
        let exp = Expansion::new(&spec);
        let cancel = Cancel::default();
        cancel.cancel();
        assert!(References::build(&spec, &exp, &cancel).is_none());
        assert!(exp.references_unless(&cancel).is_none());
        // Nothing was kept: built afresh, one reference per target.
        let built = exp
            .references_unless(&Cancel::default())
            .expect("not cancelled");
        assert_eq!(built.tables.len(), 3);
    }
}
