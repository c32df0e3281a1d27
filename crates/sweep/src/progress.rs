//! Progress of a sweep: an indicatif bar on a terminal, a plain line every few seconds otherwise
//! (CI logs, where indicatif hides itself), nothing with `--quiet`. Call sites never branch.

use std::io::IsTerminal;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

/// Interval of the plain progress line.
const PLAIN_EVERY: Duration = Duration::from_secs(5);

#[derive(Default)]
struct Counts {
    done: AtomicU64,
    jumped: AtomicU64,
    failed: AtomicU64,
}

/// Shared progress of one sweep.
pub struct Progress {
    total: u64,
    counts: Arc<Counts>,
    bar: Option<ProgressBar>,
    stop: Arc<AtomicBool>,
    ticker: Option<std::thread::JoinHandle<()>>,
    start: Instant,
    label: String,
}

impl Progress {
    /// A progress display for `total` runs.
    pub fn new(total: u64, label: &str, quiet: bool) -> Progress {
        let counts = Arc::new(Counts::default());
        let stop = Arc::new(AtomicBool::new(false));
        let mut bar = None;
        let mut ticker = None;
        if !quiet && std::io::stderr().is_terminal() {
            let b = ProgressBar::new(total);
            b.set_style(
                ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} {per_sec} ETA {eta} {msg}")
                    .expect("valid template")
                    .progress_chars("=> "),
            );
            b.set_prefix(label.to_string());
            bar = Some(b);
        } else if !quiet {
            let (c, s, label) = (counts.clone(), stop.clone(), label.to_string());
            let start = Instant::now();
            ticker = Some(std::thread::spawn(move || {
                let mut last = Instant::now();
                while !s.load(Ordering::Relaxed) {
                    std::thread::sleep(Duration::from_millis(100));
                    if last.elapsed() >= PLAIN_EVERY {
                        last = Instant::now();
                        eprintln!("{}", line(&label, total, &c, start));
                    }
                }
            }));
        }
        Progress { total, counts, bar, stop, ticker, start: Instant::now(), label: label.to_string() }
    }

    /// Records one finished run.
    pub fn inc(&self, jumped: bool, failed: bool) {
        self.counts.done.fetch_add(1, Ordering::Relaxed);
        if jumped {
            self.counts.jumped.fetch_add(1, Ordering::Relaxed);
        }
        if failed {
            self.counts.failed.fetch_add(1, Ordering::Relaxed);
        }
        if let Some(b) = &self.bar {
            b.inc(1);
            b.set_message(format!(
                "jumped {} failed {}",
                self.counts.jumped.load(Ordering::Relaxed),
                self.counts.failed.load(Ordering::Relaxed)
            ));
        }
    }

    /// Ends the display, printing a final plain line when not on a terminal.
    pub fn finish(mut self, quiet: bool) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.ticker.take() {
            let _ = t.join();
        }
        if let Some(b) = &self.bar {
            b.finish();
        } else if !quiet {
            eprintln!("{}", line(&self.label, self.total, &self.counts, self.start));
        }
    }
}

fn line(label: &str, total: u64, c: &Counts, start: Instant) -> String {
    let done = c.done.load(Ordering::Relaxed);
    let secs = start.elapsed().as_secs_f64();
    format!(
        "{label}: {done}/{total} ({:.0}%), {:.1} runs/s, jumped {}, failed {}",
        if total > 0 { 100.0 * done as f64 / total as f64 } else { 100.0 },
        if secs > 0.0 { done as f64 / secs } else { 0.0 },
        c.jumped.load(Ordering::Relaxed),
        c.failed.load(Ordering::Relaxed)
    )
}
