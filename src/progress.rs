//! Render progress on stderr: a live bar on a terminal, a few plain lines otherwise (logs, CI).

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::Mutex;

/// Counts finished lines (rows or columns) and reports them. Shared by the render workers.
pub struct Progress {
    bar: Option<ProgressBar>,
    /// Lines to count; 0 says nothing ([`Self::hidden`]).
    total: u32,
    /// What a line is called: "rows" or "columns".
    unit: &'static str,
    done: AtomicU32,
    /// The last quarter said in plain lines: a worker that counted a line and was then held up
    /// (on a busy machine) must not print its older figure after a newer one.
    said: Mutex<u64>,
    /// When counting started, if plain lines also give the time taken and the estimate to
    /// finish ([`Self::frames`]).
    timed: Option<std::time::Instant>,
}

impl Progress {
    /// Progress over `total` lines called `unit` ("rows", "columns"); a bar if stderr is a
    /// terminal.
    pub fn new(total: u32, unit: &'static str) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::new(total as u64);
            if let Ok(style) = ProgressStyle::with_template(&format!(
                "{{spinner}} rendering [{{bar:40}}] {{pos}}/{{len}} {unit}, {{elapsed}} elapsed, ~{{eta}} left"
            )) {
                bar.set_style(style.progress_chars("=> "));
            }
            bar
        });
        Self {
            bar,
            total,
            unit,
            done: AtomicU32::new(0),
            said: Mutex::new(0),
            timed: None,
        }
    }

    /// Progress over the `total` frames of an animation: as [`Self::new`], and a plain line
    /// also says the time so far and about how long the rest will take, at the mean time a
    /// frame has taken.
    pub fn frames(total: u32) -> Self {
        Self {
            timed: Some(std::time::Instant::now()),
            ..Self::new(total, "frames")
        }
    }

    /// Progress that says nothing: for the frames of an animation, whose progress is counted
    /// a frame at a time rather than a line.
    pub fn hidden() -> Self {
        Self {
            bar: None,
            total: 0,
            unit: "",
            done: AtomicU32::new(0),
            said: Mutex::new(0),
            timed: None,
        }
    }

    /// One more line is finished.
    pub fn line_done(&self) {
        if self.total == 0 && self.bar.is_none() {
            return;
        }
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        match &self.bar {
            Some(bar) => bar.inc(1),
            None => {
                // Plain lines at each quarter: enough to see it move, few enough for a log.
                let quarter = |lines: u32| lines as u64 * 4 / self.total.max(1) as u64;
                let mut said = self.said.lock().unwrap_or_else(|e| e.into_inner());
                if quarter(done) > *said {
                    *said = quarter(done);
                    let times = self.timed.map_or(String::new(), |start| {
                        let spent = start.elapsed().as_secs_f64();
                        let left = spent / done as f64 * (self.total - done.min(self.total)) as f64;
                        format!(", {spent:.1} s so far, about {left:.1} s to go")
                    });
                    eprintln!(
                        "rendering: {}% ({done}/{} {}){times}",
                        done as u64 * 100 / self.total.max(1) as u64,
                        self.total,
                        self.unit
                    );
                }
            }
        }
    }

    /// Removes the bar (the summary line follows on stdout).
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}
