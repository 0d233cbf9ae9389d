//! Progress of a long run, counted by the engine and handed to an [`Observer`] (the command
//! line's bar or log lines, a notebook's progress bar); the library itself prints nothing.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// A run's progress after a batch: cases done and failed out of `total` in this run (cases
/// already stored excluded), and the time left (None: not known yet).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Report {
    pub done: u64,
    pub total: u64,
    pub failed: u64,
    pub elapsed_s: f64,
    pub eta_s: Option<f64>,
}

/// Watches a run: told after each batch how far it is, and of what it repaired on the way. (A
/// run is stopped through its [`Cancel`].)
pub trait Observer: Send + Sync {
    /// The run starts flying: `total` cases to do (those already stored excluded).
    fn start(&self, _total: u64) {}
    fn update(&self, report: &Report);
    /// Something the run repaired and went on past (a damaged batch moved aside and redone).
    fn warning(&self, _message: &str) {}
    /// The run has ended, finished or not.
    fn finish(&self) {}
}

/// A request to stop, shared by whoever may make it (Ctrl-C in Python, a broken progress
/// display) and the engines that fly many cases, which look at it between cases and between
/// terminal-point references while they build them: a cancelled run stops within about one case's
/// flight (or one reference), keeping what it had finished and handed over.
#[derive(Clone, Debug, Default)]
pub struct Cancel(Arc<AtomicBool>);

impl Cancel {
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

pub struct Progress {
    total: u64,
    /// Costs by class of case (a campaign's guidance laws), for an ETA that holds when the
    /// classes cost differently and finish in no fixed order (a guided case costs 10–100×
    /// an unguided or Apollo one).
    costs: Option<Costs>,
    observer: Option<Arc<dyn Observer>>,
    done: AtomicU64,
    failed: AtomicU64,
    start: Instant,
    /// Serialises the observer's updates, so that they arrive in order of `done`.
    report: Mutex<()>,
}

/// Per class: the cases to do at the start, and the cases flown since and their time (ns),
/// counted as each case lands.
struct Costs {
    left: Vec<u64>,
    done: Vec<AtomicU64>,
    ns: Vec<AtomicU64>,
}

impl Costs {
    fn new(left: &[u64]) -> Self {
        Self {
            left: left.to_vec(),
            done: left.iter().map(|_| AtomicU64::new(0)).collect(),
            ns: left.iter().map(|_| AtomicU64::new(0)).collect(),
        }
    }

    /// (cases left, cases done, CPU seconds done) per class.
    fn classes(&self) -> impl Iterator<Item = (u64, u64, f64)> + '_ {
        (0..self.left.len()).map(|k| {
            let done = self.done[k].load(Ordering::Relaxed);
            let ns = self.ns[k].load(Ordering::Relaxed);
            (self.left[k].saturating_sub(done), done, ns as f64 * 1e-9)
        })
    }
}

/// The time left after `elapsed_s` for classes of (cases left, cases done, CPU seconds
/// done): the CPU time of the cases left (each class's at its mean cost so far) at the rate
/// CPU time has been done so far. Unknown (None) while a class with cases left has none
/// done: its cost can be anything.
fn eta_s(classes: impl Iterator<Item = (u64, u64, f64)>, elapsed_s: f64) -> Option<f64> {
    let mut done_cpu = 0.0;
    let mut left_cpu = 0.0;
    for (left, done, cpu) in classes {
        if left > 0 && done == 0 {
            return None;
        }
        done_cpu += cpu;
        if done > 0 {
            left_cpu += left as f64 * cpu / done as f64;
        }
    }
    (done_cpu > 0.0).then(|| elapsed_s * left_cpu / done_cpu)
}

impl Progress {
    /// `total` cases to do in this run (already finished ones excluded), reported to
    /// `observer` (None: counted only).
    pub fn new(total: u64, observer: Option<Arc<dyn Observer>>) -> Self {
        if let Some(o) = &observer {
            o.start(total);
        }
        Self {
            total,
            costs: None,
            observer,
            done: AtomicU64::new(0),
            failed: AtomicU64::new(0),
            start: Instant::now(),
            report: Mutex::new(()),
        }
    }

    /// The ETA weighted by cost: `left[k]` cases of class `k` to do, each reported by
    /// [`Progress::case_flown`] as it lands.
    pub(crate) fn with_costs(mut self, left: &[u64]) -> Self {
        self.costs = Some(Costs::new(left));
        self
    }

    /// A case of class `class` flown in `took` (two relaxed atomic adds).
    pub(crate) fn case_flown(&self, class: usize, took: Duration) {
        if let Some(c) = &self.costs {
            if let (Some(d), Some(n)) = (c.done.get(class), c.ns.get(class)) {
                d.fetch_add(1, Ordering::Relaxed);
                n.fetch_add(took.as_nanos() as u64, Ordering::Relaxed);
            }
        }
    }

    /// Records a finished batch of `n` cases of which `failed` failed, and tells the observer.
    pub fn add(&self, n: u64, failed: u64) {
        let Some(o) = &self.observer else {
            self.done.fetch_add(n, Ordering::Relaxed);
            self.failed.fetch_add(failed, Ordering::Relaxed);
            return;
        };
        let _order = self.report.lock().unwrap_or_else(|e| e.into_inner());
        let done = self.done.fetch_add(n, Ordering::Relaxed) + n;
        let f = self.failed.fetch_add(failed, Ordering::Relaxed) + failed;
        o.update(&self.report_at(done, f));
    }

    /// The report for `done` cases of which `failed` failed, now.
    fn report_at(&self, done: u64, failed: u64) -> Report {
        let elapsed_s = self.start.elapsed().as_secs_f64();
        let eta_s = match &self.costs {
            Some(c) => eta_s(c.classes(), elapsed_s),
            // Without costs, by cases: the cases left at the rate cases have been done.
            None => (done > 0)
                .then(|| elapsed_s * (self.total - done.min(self.total)) as f64 / done as f64),
        };
        Report {
            done,
            total: self.total,
            failed,
            elapsed_s,
            eta_s,
        }
    }

    /// Tells the observer of something repaired on the way.
    pub fn warning(&self, message: &str) {
        if let Some(o) = &self.observer {
            o.warning(message);
        }
    }

    pub fn finish(&self) {
        if let Some(o) = &self.observer {
            o.finish();
        }
    }

    pub fn elapsed(&self) -> Duration {
        self.start.elapsed()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two laws, one ten times the other's cost: the time left is each law's cases left at
    /// its own cost, at the rate work has been done (hand-computed).
    #[test]
    fn the_eta_weighs_each_class_by_its_own_cost() {
        let mut c = vec![(90, 10, 1.0), (10, 10, 10.0)];
        // Left: 90 × 0.1 s + 10 × 1 s = 19 s of CPU; 11 s done in 5.5 s of wall (2 threads).
        assert!((eta_s(c.iter().copied(), 5.5).unwrap() - 9.5).abs() < 1e-12);
        // Counting cases alone would say 100 left at 20 cases per 5.5 s: 27.5 s.
        c[1].0 = 0;
        assert!((eta_s(c.iter().copied(), 5.5).unwrap() - 4.5).abs() < 1e-12);
        // A class with cases left and none done: unknown, not a guess.
        c.push((5, 0, 0.0));
        assert_eq!(eta_s(c.iter().copied(), 5.5), None);
        // All done: nothing left.
        assert_eq!(
            eta_s([(0, 10, 1.0), (0, 3, 2.0)].into_iter(), 7.0),
            Some(0.0)
        );
    }

    /// Cases reported one by one land on their class.
    #[test]
    fn cases_are_counted_as_they_land() {
        let p = Progress::new(30, None).with_costs(&[20, 10]);
        for _ in 0..4 {
            p.case_flown(0, Duration::from_millis(1));
        }
        p.case_flown(1, Duration::from_millis(10));
        // Out of range (no such law): ignored, not a panic.
        p.case_flown(7, Duration::from_millis(10));
        let got: Vec<_> = p.costs.as_ref().unwrap().classes().collect();
        assert_eq!(got, vec![(16, 4, 0.004), (9, 1, 0.01)]);
    }
}
