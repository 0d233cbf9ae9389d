//! Progress of a long run: an indicatif bar on a terminal, plain periodic log lines otherwise
//! (a batch scheduler's log file cannot show a bar).

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Seconds between two log lines when stderr is not a terminal.
const LOG_INTERVAL: Duration = Duration::from_secs(10);

/// Watches a run in place of the bar and log lines (e.g. a notebook's progress bar): told
/// after each batch the cases done and failed out of `total`. (A run is stopped through its
/// [`Cancel`].)
pub trait Observer: Send + Sync {
    fn update(&self, done: u64, total: u64, failed: u64);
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
    /// The latest ETA from `costs`, s (NaN: not known yet), for the bar and the log lines.
    eta_s: Arc<Mutex<Option<f64>>>,
    observer: Option<Arc<dyn Observer>>,
    done: AtomicU64,
    failed: AtomicU64,
    start: Instant,
    bar: Option<ProgressBar>,
    last_log: Mutex<Instant>,
    quiet: bool,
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
    /// `total` cases to do in this run (already finished ones excluded).
    pub fn new(total: u64, quiet: bool) -> Self {
        Self::observed(total, quiet, None)
    }

    /// As [`Progress::new`], reporting to `observer` (if any) instead of stderr.
    pub fn observed(total: u64, quiet: bool, observer: Option<Arc<dyn Observer>>) -> Self {
        let draw = !quiet && observer.is_none();
        let eta_s: Arc<Mutex<Option<f64>>> = Arc::default();
        let bar_eta = eta_s.clone();
        let bar = (draw && std::io::stderr().is_terminal()).then(|| {
            let b = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
            b.set_style(
                ProgressStyle::with_template(
                    "{bar:40.cyan/blue} {pos}/{len} cases  {rate}  ETA {cost_eta}  {msg}",
                )
                .expect("valid template")
                // The cost-weighted ETA once there is one, else indicatif's (by cases).
                .with_key(
                    "cost_eta",
                    move |s: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                        let eta = bar_eta.lock().ok().and_then(|e| *e);
                        // Nothing done yet: unknown, not indicatif's 0 s.
                        let by_cases = || match s.pos() {
                            0 => f64::NAN,
                            _ => s.eta().as_secs_f64(),
                        };
                        let _ = write!(w, "{}", fmt_duration(eta.unwrap_or_else(by_cases)));
                    },
                )
                // indicatif's own {per_sec} prints "12,295.9902/s"; a whole number reads better.
                .with_key(
                    "rate",
                    |s: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                        let _ = write!(w, "{:.0} cases/s", s.per_sec());
                    },
                ),
            );
            b.set_message("failed 0");
            b
        });
        Self {
            total,
            costs: None,
            eta_s,
            quiet: quiet || observer.is_some(),
            observer,
            done: AtomicU64::new(0),
            failed: AtomicU64::new(0),
            start: Instant::now(),
            bar,
            last_log: Mutex::new(Instant::now()),
        }
    }

    /// The ETA weighted by cost: `left[k]` cases of class `k` to do, each reported by
    /// [`Progress::case_flown`] as it lands.
    pub fn with_costs(mut self, left: &[u64]) -> Self {
        self.costs = Some(Costs::new(left));
        if let Ok(mut e) = self.eta_s.lock() {
            // Unknown until cases have landed.
            *e = Some(f64::NAN);
        }
        self
    }

    /// A case of class `class` flown in `took` (two relaxed atomic adds).
    pub fn case_flown(&self, class: usize, took: Duration) {
        if let Some(c) = &self.costs {
            if let (Some(d), Some(n)) = (c.done.get(class), c.ns.get(class)) {
                d.fetch_add(1, Ordering::Relaxed);
                n.fetch_add(took.as_nanos() as u64, Ordering::Relaxed);
            }
        }
    }

    /// Records a finished batch of `n` cases of which `failed` failed.
    pub fn add(&self, n: u64, failed: u64) {
        if let Some(c) = &self.costs {
            let eta = eta_s(c.classes(), self.start.elapsed().as_secs_f64());
            if let Ok(mut e) = self.eta_s.lock() {
                *e = Some(eta.unwrap_or(f64::NAN));
            }
        }
        let done = self.done.fetch_add(n, Ordering::Relaxed) + n;
        let f = self.failed.fetch_add(failed, Ordering::Relaxed) + failed;
        if let Some(o) = &self.observer {
            o.update(done, self.total, f);
            return;
        }
        if let Some(b) = &self.bar {
            b.inc(n);
            if failed > 0 {
                b.set_message(format!("failed {f}"));
            }
            return;
        }
        if self.quiet {
            return;
        }
        let mut last = self.last_log.lock().expect("progress lock");
        if last.elapsed() >= LOG_INTERVAL || done == self.total {
            *last = Instant::now();
            let el = self.start.elapsed().as_secs_f64();
            let rate = done as f64 / el.max(1e-9);
            let by_cases = (self.total - done) as f64 / rate.max(1e-9);
            let eta = self.eta_s.lock().ok().and_then(|e| *e).unwrap_or(by_cases);
            eprintln!(
                "progress: {done}/{} cases ({:.1} %), {rate:.0} cases/s, ETA {}, failed {f}",
                self.total,
                100.0 * done as f64 / self.total.max(1) as f64,
                fmt_duration(eta)
            );
        }
    }

    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }

    pub fn elapsed(&self) -> Duration {
        self.start.elapsed()
    }
}

/// `1h02m03s`, `4m05s`, `6.1s`.
pub fn fmt_duration(s: f64) -> String {
    if !s.is_finite() {
        return "?".into();
    }
    let t = s.round() as u64;
    if t >= 3600 {
        format!("{}h{:02}m{:02}s", t / 3600, (t / 60) % 60, t % 60)
    } else if t >= 60 {
        format!("{}m{:02}s", t / 60, t % 60)
    } else {
        format!("{s:.1}s")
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
        let p = Progress::new(30, true).with_costs(&[20, 10]);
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
