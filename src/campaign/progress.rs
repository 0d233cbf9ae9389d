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
    observer: Option<Arc<dyn Observer>>,
    done: AtomicU64,
    failed: AtomicU64,
    start: Instant,
    bar: Option<ProgressBar>,
    last_log: Mutex<Instant>,
    quiet: bool,
}

impl Progress {
    /// `total` cases to do in this run (already finished ones excluded).
    pub fn new(total: u64, quiet: bool) -> Self {
        Self::observed(total, quiet, None)
    }

    /// As [`Progress::new`], reporting to `observer` (if any) instead of stderr.
    pub fn observed(total: u64, quiet: bool, observer: Option<Arc<dyn Observer>>) -> Self {
        let draw = !quiet && observer.is_none();
        let bar = (draw && std::io::stderr().is_terminal()).then(|| {
            let b = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
            b.set_style(
                ProgressStyle::with_template(
                    "{bar:40.cyan/blue} {pos}/{len} cases  {rate}  ETA {eta}  {msg}",
                )
                .expect("valid template")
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
            quiet: quiet || observer.is_some(),
            observer,
            done: AtomicU64::new(0),
            failed: AtomicU64::new(0),
            start: Instant::now(),
            bar,
            last_log: Mutex::new(Instant::now()),
        }
    }

    /// Records a finished batch of `n` cases of which `failed` failed.
    pub fn add(&self, n: u64, failed: u64) {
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
            let eta = (self.total - done) as f64 / rate.max(1e-9);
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
