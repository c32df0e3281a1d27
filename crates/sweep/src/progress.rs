//! Progress of a sweep: an indicatif bar on a terminal, a plain line every few seconds otherwise
//! (CI logs, where indicatif hides itself), nothing with `--quiet`. Call sites never branch.
//!
//! The estimate of the time left is the elapsed time scaled by the runs left over the runs done.
//! It is fair because the runs execute in [`spread`] order, so that those done are a
//! representative sample of the plan (in plan order the early runs may all jump and end early).

use std::io::IsTerminal;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

/// Interval of the plain progress line: `WIPER_JUMP_PROGRESS_EVERY` seconds, or 5.
fn plain_every() -> Duration {
    std::env::var("WIPER_JUMP_PROGRESS_EVERY")
        .ok()
        .and_then(|v| v.trim().parse::<f64>().ok())
        .filter(|s| *s >= 0.01 && *s <= 86_400.0)
        .map_or(Duration::from_secs(5), Duration::from_secs_f64)
}

#[derive(Default)]
struct Tally {
    done: AtomicU64,
    jumped: AtomicU64,
    failed: AtomicU64,
}

/// Shared progress of one sweep.
pub struct Progress {
    total: u64,
    counts: Arc<Tally>,
    bar: Option<ProgressBar>,
    stop: Arc<AtomicBool>,
    ticker: Option<std::thread::JoinHandle<()>>,
    start: Instant,
    label: String,
}

impl Progress {
    /// A progress display for `total` runs.
    pub fn new(total: u64, label: &str, quiet: bool) -> Progress {
        let counts = Arc::new(Tally::default());
        let stop = Arc::new(AtomicBool::new(false));
        let mut bar = None;
        let mut ticker = None;
        if !quiet && std::io::stderr().is_terminal() {
            let b = ProgressBar::new(total);
            b.set_style(
                ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} {rate} ETA {left} {msg}")
                    .expect("valid template")
                    .with_key("rate", |s: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                        let _ = write!(w, "{}", rate(s.pos(), s.elapsed().as_secs_f64()));
                    })
                    .with_key("left", |s: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                        let total = s.len().unwrap_or(0);
                        let _ = write!(w, "{}", left(s.pos(), total, s.elapsed().as_secs_f64()));
                    })
                    .progress_chars("=> "),
            );
            b.set_prefix(label.to_string());
            bar = Some(b);
        } else if !quiet {
            let (c, s, label) = (counts.clone(), stop.clone(), label.to_string());
            let (start, every) = (Instant::now(), plain_every());
            ticker = Some(std::thread::spawn(move || {
                let mut last = Instant::now();
                while !s.load(Ordering::Relaxed) {
                    std::thread::sleep(Duration::from_millis(10).min(every));
                    if last.elapsed() >= every {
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

    /// A line beside the display (none when quiet).
    pub fn say(&self, msg: &str) {
        match (&self.bar, &self.ticker) {
            (Some(b), _) => b.println(msg),
            (None, Some(_)) => eprintln!("{msg}"),
            (None, None) => {}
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

fn line(label: &str, total: u64, c: &Tally, start: Instant) -> String {
    let done = c.done.load(Ordering::Relaxed);
    let secs = start.elapsed().as_secs_f64();
    let eta = if done < total { format!(", ETA {}", left(done, total, secs)) } else { String::new() };
    format!(
        "{label}: {done}/{total} ({:.0}%), {}{eta}, jumped {}, failed {}",
        if total > 0 { 100.0 * done as f64 / total as f64 } else { 100.0 },
        rate(done, secs),
        c.jumped.load(Ordering::Relaxed),
        c.failed.load(Ordering::Relaxed)
    )
}

/// Runs per second, to three significant digits at most.
fn rate(done: u64, secs: f64) -> String {
    let r = if secs > 0.0 { done as f64 / secs } else { 0.0 };
    match r {
        r if r >= 100.0 => format!("{r:.0} runs/s"),
        r if r >= 10.0 => format!("{r:.1} runs/s"),
        r => format!("{r:.2} runs/s"),
    }
}

/// The time left: `secs` so far scaled by the runs left over those done.
fn left(done: u64, total: u64, secs: f64) -> String {
    if done == 0 {
        return "?".into();
    }
    duration(secs * total.saturating_sub(done) as f64 / done as f64)
}

/// A duration for people: `4.2 s`, `45 s`, `3 min 05 s`, `2 h 07 min`.
pub fn duration(secs: f64) -> String {
    if secs < 9.95 {
        return format!("{:.1} s", secs.max(0.0));
    }
    let s = secs.round() as u64;
    match s {
        s if s < 60 => format!("{s} s"),
        s if s < 3600 => format!("{} min {:02} s", s / 60, s % 60),
        s => format!("{} h {:02} min", s / 3600, s % 3600 / 60),
    }
}

/// The order in which to run `todo`: a golden-ratio stride through it, so that every stretch
/// of the order, from the first runs on, samples the whole plan evenly (every outer value of a
/// grid early, not one corner first). A permutation; results do not depend on the order.
pub fn spread(todo: &[usize]) -> Vec<usize> {
    let m = todo.len();
    if m < 3 {
        return todo.to_vec();
    }
    let golden = (1.0 + 5f64.sqrt()) / 2.0;
    let mut stride = ((m as f64) / golden).round() as usize;
    while gcd(stride, m) != 1 {
        stride += 1;
    }
    (0..m).map(|k| todo[(k as u128 * stride as u128 % m as u128) as usize]).collect()
}

fn gcd(a: usize, b: usize) -> usize {
    if b == 0 { a } else { gcd(b, a % b) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_is_a_permutation_that_samples_every_part_of_the_plan_early() {
        for m in [0, 1, 2, 3, 10, 533, 1000, 65_536] {
            let todo: Vec<usize> = (0..m).map(|i| 3 * i + 1).collect();
            let mut order = spread(&todo);
            // The first 10% sample every tenth of the plan, each within 3 runs or 20% of its share.
            if m >= 100 {
                let mut per_tenth = [0usize; 10];
                for &i in &order[..m / 10] {
                    per_tenth[(i - 1) / 3 * 10 / m] += 1;
                }
                let (share, slack) = (m / 100, (m / 500).max(3));
                assert!(per_tenth.iter().all(|&c| c.abs_diff(share) <= slack), "{m}: {per_tenth:?}");
            }
            order.sort_unstable();
            assert_eq!(order, todo, "{m}");
        }
    }

    #[test]
    fn rates_and_times_read_as_people_write_them() {
        assert_eq!(rate(371_057, 10_000.0), "37.1 runs/s");
        assert_eq!(rate(1234, 1.0), "1234 runs/s");
        assert_eq!(rate(3, 4.0), "0.75 runs/s");
        assert_eq!(left(0, 10, 5.0), "?");
        assert_eq!(left(10, 40, 20.0), "1 min 00 s");
        assert_eq!(duration(7627.0), "2 h 07 min");
        assert_eq!(duration(44.6), "45 s");
        assert_eq!(duration(4.24), "4.2 s");
    }
}
