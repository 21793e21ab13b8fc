//! Render progress on stderr: a live bar on a terminal, a few plain lines otherwise (logs, CI).

use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::Mutex;

/// Counts finished lines (rows or columns) and reports them. Shared by the render workers.
pub struct Progress {
    bar: Option<ProgressBar>,
    total: u32,
    /// What a line is called: "rows" or "columns".
    unit: &'static str,
    done: AtomicU32,
    /// The last quarter said in plain lines: a worker that counted a line and was then held up
    /// (on a busy machine) must not print its older figure after a newer one.
    said: Mutex<u64>,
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
        }
    }

    /// One more line is finished.
    pub fn line_done(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        match &self.bar {
            Some(bar) => bar.inc(1),
            None => {
                // Plain lines at each quarter: enough to see it move, few enough for a log.
                let quarter = |lines: u32| lines as u64 * 4 / self.total.max(1) as u64;
                let mut said = self.said.lock().unwrap_or_else(|e| e.into_inner());
                if quarter(done) > *said {
                    *said = quarter(done);
                    eprintln!(
                        "rendering: {}% ({done}/{} {})",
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
