//! What `reentry run` shows while it works: an indicatif bar on a terminal, plain periodic log
//! lines otherwise (a batch scheduler's log file cannot show a bar), and the run's warnings.

use std::io::IsTerminal;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use reentry::campaign::progress::{Observer, Report};

/// Seconds between two log lines when stderr is not a terminal.
const LOG_INTERVAL: Duration = Duration::from_secs(10);

/// The command line's observer of a run: a bar or log lines unless `quiet`, warnings always.
pub struct Shown {
    /// Made when the run starts flying (not before: it would draw over the lines printed
    /// until then), on a terminal only.
    bar: Mutex<Option<ProgressBar>>,
    draw_bar: bool,
    /// The latest ETA, s (NaN: unknown), for the bar's template key.
    eta_s: Arc<Mutex<f64>>,
    last_log: Mutex<Option<Instant>>,
    quiet: bool,
}

impl Shown {
    pub fn new(quiet: bool) -> Self {
        Self {
            bar: Mutex::new(None),
            draw_bar: !quiet && std::io::stderr().is_terminal(),
            eta_s: Arc::new(Mutex::new(f64::NAN)),
            last_log: Mutex::new(None),
            quiet,
        }
    }

    fn make_bar(&self, total: u64) -> ProgressBar {
        let bar_eta = self.eta_s.clone();
        let b = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
        b.set_style(
            ProgressStyle::with_template(
                "{bar:40.cyan/blue} {pos}/{len} cases  {rate}  ETA {cost_eta}  {msg}",
            )
            .expect("valid template")
            // The engine's ETA (cost-weighted when the laws cost differently); unknown ("?")
            // until it has one, not indicatif's 0 s.
            .with_key(
                "cost_eta",
                move |_: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                    let eta = bar_eta.lock().map_or(f64::NAN, |e| *e);
                    let _ = write!(w, "{}", fmt_duration(eta));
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
    }

    fn bar(&self) -> std::sync::MutexGuard<'_, Option<ProgressBar>> {
        self.bar.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl Observer for Shown {
    fn start(&self, total: u64) {
        if self.draw_bar {
            *self.bar() = Some(self.make_bar(total));
        }
        // The first log line after LOG_INTERVAL (a short run logs only its last).
        *self.last_log.lock().unwrap_or_else(|e| e.into_inner()) = Some(Instant::now());
    }

    fn update(&self, r: &Report) {
        if let Ok(mut e) = self.eta_s.lock() {
            *e = r.eta_s.unwrap_or(f64::NAN);
        }
        if let Some(b) = self.bar().as_ref() {
            b.set_position(r.done);
            if r.failed > 0 {
                b.set_message(format!("failed {}", r.failed));
            }
            return;
        }
        if self.quiet {
            return;
        }
        let mut last = self.last_log.lock().unwrap_or_else(|e| e.into_inner());
        let due = last.is_none_or(|t| t.elapsed() >= LOG_INTERVAL);
        if due || r.done == r.total {
            *last = Some(Instant::now());
            eprintln!(
                "progress: {}/{} cases ({:.1} %), {:.0} cases/s, ETA {}, failed {}",
                r.done,
                r.total,
                100.0 * r.done as f64 / r.total.max(1) as f64,
                r.done as f64 / r.elapsed_s.max(1e-9),
                fmt_duration(r.eta_s.unwrap_or(f64::NAN)),
                r.failed
            );
        }
    }

    fn warning(&self, message: &str) {
        match self.bar().as_ref() {
            Some(b) => b.suspend(|| eprintln!("warning: {message}")),
            None => eprintln!("warning: {message}"),
        }
    }

    fn finish(&self) {
        if let Some(b) = self.bar().take() {
            b.finish_and_clear();
        }
    }
}

/// `1h02m03s`, `4m05s`, `6.1s`; "?" when not finite.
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
