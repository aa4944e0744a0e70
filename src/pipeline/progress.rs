//! Progress on stderr: indicatif bars on a terminal (an overall bar, ETA, and a line per running
//! instance with its step and evaluations per second), plain lines otherwise (CI logs).

use super::record::{InstanceStatus, RecordEntry};
use super::stage::{Progress, ProgressSink};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// How progress is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// indicatif bars (stderr is a terminal).
    Bars,
    /// One line per event.
    Plain,
    /// Nothing.
    Quiet,
}

impl Mode {
    /// Bars on a terminal, plain lines otherwise.
    pub fn auto() -> Mode {
        use std::io::IsTerminal;
        if std::io::stderr().is_terminal() {
            Mode::Bars
        } else {
            Mode::Plain
        }
    }
}

type Running = (Option<ProgressBar>, Instant, Instant);

/// The progress display of one run.
pub struct Reporter {
    mode: Mode,
    total: usize,
    done: AtomicUsize,
    multi: Option<MultiProgress>,
    overall: Option<ProgressBar>,
    /// Per running instance: its spinner (bars mode), start and last plain progress line.
    running: Mutex<HashMap<String, Running>>,
}

impl Reporter {
    /// A display for `total` instances.
    pub fn new(mode: Mode, total: usize) -> Reporter {
        let (multi, overall) = if mode == Mode::Bars {
            let multi = MultiProgress::with_draw_target(ProgressDrawTarget::stderr());
            let bar = multi.add(ProgressBar::new(total as u64));
            bar.set_style(
                ProgressStyle::with_template(
                    "{bar:30.cyan/blue} {pos}/{len} instances  {elapsed_precise} (ETA {eta})",
                )
                .expect("template"),
            );
            (Some(multi), Some(bar))
        } else {
            (None, None)
        };
        Reporter {
            mode,
            total,
            done: AtomicUsize::new(0),
            multi,
            overall,
            running: Mutex::new(HashMap::new()),
        }
    }

    fn line(&self, msg: &str) {
        match (&self.mode, &self.multi) {
            (Mode::Bars, Some(m)) => {
                let _ = m.println(msg);
            }
            (Mode::Plain, _) => eprintln!("{msg}"),
            _ => {}
        }
    }

    /// A warning (shown in every mode but quiet).
    pub fn warn(&self, msg: &str) {
        self.line(&format!("swimopt: warning: {msg}"));
    }

    /// An instance starts computing.
    pub fn started(&self, id: &str) {
        let now = Instant::now();
        let bar = self.multi.as_ref().map(|m| {
            let b = m.add(ProgressBar::new_spinner());
            b.set_style(ProgressStyle::with_template("  {spinner} {msg}").expect("template"));
            b.set_message(id.to_string());
            b.enable_steady_tick(Duration::from_millis(200));
            b
        });
        if self.mode == Mode::Plain {
            eprintln!("swimopt: running  {id}");
        }
        self.running
            .lock()
            .expect("progress lock")
            .insert(id.to_string(), (bar, now, now));
    }

    /// An instance is done (whatever happened).
    pub fn finished(&self, e: &RecordEntry) {
        let k = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        if let Some((Some(bar), _, _)) = self.running.lock().expect("progress lock").remove(&e.id) {
            bar.finish_and_clear();
        }
        if let Some(b) = &self.overall {
            b.set_position(k as u64);
        }
        let what = match e.status {
            InstanceStatus::Executed => "executed",
            InstanceStatus::Fresh => "fresh   ",
            InstanceStatus::Failed => "FAILED  ",
            InstanceStatus::Skipped => "skipped ",
            InstanceStatus::Cancelled => "cancelled",
        };
        let mut msg = format!("swimopt: [{k}/{}] {what} {}", self.total, e.id);
        match e.status {
            InstanceStatus::Executed => {
                let why: Vec<String> = e.reasons.iter().map(|r| r.to_string()).collect();
                msg.push_str(&format!(" in {:.2} s ({})", e.wall_s, why.join("; ")));
            }
            InstanceStatus::Failed => {
                msg.push_str(&format!(": {}", e.error.as_deref().unwrap_or("?")));
            }
            _ => {}
        }
        if self.mode == Mode::Bars && e.status == InstanceStatus::Fresh {
            return; // fresh instances only move the bar
        }
        self.line(&msg);
    }

    /// Clear the bars.
    pub fn finish(&self) {
        if let Some(b) = &self.overall {
            b.finish_and_clear();
        }
    }
}

impl ProgressSink for Reporter {
    fn progress(&self, id: &str, p: Progress, evaluations: u64) {
        let mut running = self.running.lock().expect("progress lock");
        let Some((bar, start, last)) = running.get_mut(id) else {
            return;
        };
        let secs = start.elapsed().as_secs_f64().max(1e-9);
        let msg = format!(
            "{id}: {} {}/{}, {evaluations} evals ({:.0}/s)",
            p.unit,
            p.step,
            p.total,
            evaluations as f64 / secs
        );
        match bar {
            Some(b) => b.set_message(msg),
            None if self.mode == Mode::Plain && last.elapsed() >= Duration::from_secs(10) => {
                *last = Instant::now();
                eprintln!("swimopt:          {msg}");
            }
            None => {}
        }
    }
}
