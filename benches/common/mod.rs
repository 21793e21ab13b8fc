//! What the benchmarks share.

/// The image side from environment variable `var` (a positive integer), 1000 otherwise: the
/// benchmarks' switch for quick runs.
pub fn side_from_env(var: &str) -> u32 {
    std::env::var(var)
        .ok()
        .and_then(|s| s.parse().ok())
        .filter(|&n| n > 0)
        .unwrap_or(1000)
}
