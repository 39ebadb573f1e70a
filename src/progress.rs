//! A progress bar for long runs, drawn on one line of a terminal and redrawn at most every
//! [`REDRAW`] once the run has lasted [`DELAY`] (short runs print nothing). It writes only to
//! the sink it is given — `beamfmu simulate` gives it stderr when stderr is a terminal — so
//! CSV output on stdout or in files is never touched.

use std::io::{IsTerminal, Stderr, Write};
use std::time::{Duration, Instant};

/// Time before the first drawing.
pub const DELAY: Duration = Duration::from_millis(500);
/// Least time between two drawings.
pub const REDRAW: Duration = Duration::from_millis(100);
/// Width of the bar in characters.
const WIDTH: usize = 30;

/// A throttled progress bar over `total` steps.
pub struct Progress<W: Write> {
    out: W,
    total: usize,
    started: Instant,
    last: Option<Instant>,
}

impl Progress<Stderr> {
    /// A bar on stderr when stderr is a terminal, `None` otherwise (redirected, in CI, …).
    pub fn on_terminal(total: usize) -> Option<Self> {
        let err = std::io::stderr();
        err.is_terminal().then(|| Progress::new(err, total))
    }
}

impl<W: Write> Progress<W> {
    /// A bar over `total` steps writing to `out`, starting now.
    pub fn new(out: W, total: usize) -> Self {
        Progress {
            out,
            total,
            started: Instant::now(),
            last: None,
        }
    }

    /// Reports `done` steps of the total, at simulated time `time`; draws if the run has
    /// lasted [`DELAY`] and the last drawing is [`REDRAW`] old.
    pub fn update(&mut self, done: usize, time: f64) {
        let now = Instant::now();
        let elapsed = now - self.started;
        let due = match self.last {
            None => elapsed >= DELAY,
            Some(t) => now - t >= REDRAW,
        };
        if due {
            self.last = Some(now);
            let text = line(done, self.total, time, elapsed);
            // a progress bar that cannot be drawn is not worth failing the run
            let _ = write!(self.out, "\r{text}\x1b[K");
            let _ = self.out.flush();
        }
    }

    /// Clears the bar's line (if it was drawn).
    pub fn finish(&mut self) {
        if self.last.is_some() {
            let _ = write!(self.out, "\r\x1b[K");
            let _ = self.out.flush();
        }
    }
}

/// The bar's text: `[#####>     ]  45%  t = 0.009 s  1.2 s elapsed, ~1.5 s left`.
pub fn line(done: usize, total: usize, time: f64, elapsed: Duration) -> String {
    let fraction = if total == 0 {
        1.0
    } else {
        (done as f64 / total as f64).clamp(0.0, 1.0)
    };
    let filled = (fraction * WIDTH as f64).floor() as usize;
    let mut bar = "#".repeat(filled);
    if filled < WIDTH {
        bar.push('>');
        bar.push_str(&" ".repeat(WIDTH - filled - 1));
    }
    let spent = elapsed.as_secs_f64();
    let left = if fraction > 0.0 {
        format!(", ~{:.1} s left", spent * (1.0 - fraction) / fraction)
    } else {
        String::new()
    };
    format!(
        "[{bar}] {:3.0}%  t = {time:.6} s  {spent:.1} s elapsed{left}",
        100.0 * fraction
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_shows_fraction_time_and_remaining_estimate() {
        let l = line(25, 100, 0.005, Duration::from_secs(2));
        assert!(l.starts_with(&format!("[{}>{}]", "#".repeat(7), " ".repeat(22))));
        // a quarter done in 2 s: 6 s left
        assert!(l.contains(" 25%") && l.contains("t = 0.005000 s"), "{l}");
        assert!(l.contains("2.0 s elapsed, ~6.0 s left"), "{l}");
        assert!(line(100, 100, 1.0, Duration::from_secs(1))
            .starts_with(&format!("[{}]", "#".repeat(WIDTH))));
    }

    #[test]
    fn nothing_is_drawn_before_the_delay_and_the_bar_is_throttled() {
        let mut p = Progress::new(Vec::new(), 1000);
        for k in 0..1000 {
            p.update(k, k as f64);
        }
        // a fast run: under DELAY, nothing drawn, nothing to clear
        p.finish();
        assert!(p.out.is_empty());
        p.started -= DELAY;
        p.update(1, 0.0);
        p.update(2, 0.0); // within REDRAW of the first drawing: skipped
        let text = String::from_utf8(p.out.clone()).unwrap();
        assert_eq!(text.matches('\r').count(), 1, "{text:?}");
        p.finish();
        assert!(String::from_utf8(p.out).unwrap().ends_with("\r\x1b[K"));
    }
}
