//! What the benchmarks share.

/// The image side from environment variable `var` (a positive integer), 1000 otherwise: the
/// benchmarks' switch for quick runs.
#[allow(dead_code)] // Not every benchmark takes a size.
pub fn side_from_env(var: &str) -> u32 {
    std::env::var(var)
        .ok()
        .and_then(|s| s.parse().ok())
        .filter(|&n| n > 0)
        .unwrap_or(1000)
}

/// The seconds POV-Ray 3.7 reports for one of its phases ("Parse", "Bounding", "Trace") in its
/// log on standard error, e.g. `  Trace Time:   0 hours  0 minutes  1 seconds (1.234 seconds)`.
#[allow(dead_code)] // Not every benchmark runs POV-Ray.
pub fn pov_seconds(log: &str, phase: &str) -> Option<f64> {
    let label = format!("{phase} Time:");
    log.lines()
        .find(|l| l.trim_start().starts_with(&label))?
        .rsplit_once('(')?
        .1
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}
