//! Decides at build time whether the tests that need outside tools can run: the window tests
//! drive the real window under a private X server and need `Xvfb` and `xdotool` on `PATH`; the
//! render farm tests (`tests/farm.rs`) run `scripts/farm-parallel.sh`, which needs GNU
//! `parallel`. Without its tools a group is built with its cfg (`no_xvfb`, `no_parallel`),
//! which marks its tests `#[ignore]` with the reason, so `cargo test` reports them as ignored
//! rather than passed. Under `CI=true` the cfgs are never set: a missing tool fails the tests
//! there. `WHITTED_NO_XVFB=1` and `WHITTED_NO_PARALLEL=1` build as if a group's tools were
//! missing (to check the skip).

use std::env;
use std::path::{Path, PathBuf};

/// Each group of tests: its cfg, the variable that hides its tools, and the tools.
const GROUPS: [(&str, &str, &[&str]); 2] = [
    ("no_xvfb", "WHITTED_NO_XVFB", &["Xvfb", "xdotool"]),
    ("no_parallel", "WHITTED_NO_PARALLEL", &["parallel"]),
];

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    for var in ["PATH", "CI"] {
        println!("cargo::rerun-if-env-changed={var}");
    }
    let ci = env::var("CI").is_ok_and(|v| v == "true");
    for (cfg, hide, tools) in GROUPS {
        println!("cargo::rerun-if-env-changed={hide}");
        println!("cargo::rustc-check-cfg=cfg({cfg})");
        let hidden = env::var(hide).is_ok_and(|v| v == "1");
        let found: Vec<PathBuf> = if hidden {
            Vec::new()
        } else {
            tools.iter().filter_map(|tool| on_path(tool)).collect()
        };
        // A tool removed later runs the script again; one installed later needs a new PATH or
        // a `touch build.rs` (the ignore reason says so).
        for path in &found {
            println!("cargo::rerun-if-changed={}", path.display());
        }
        if found.len() < tools.len() && !ci {
            println!("cargo::rustc-cfg={cfg}");
        }
    }
}

/// The first executable file called `tool` in a `PATH` directory.
fn on_path(tool: &str) -> Option<PathBuf> {
    let path = env::var_os("PATH")?;
    env::split_paths(&path)
        .map(|dir| dir.join(tool))
        .find(|p| is_executable(p))
}

#[cfg(unix)]
fn is_executable(path: &Path) -> bool {
    use std::os::unix::fs::PermissionsExt;
    path.metadata()
        .is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
}

#[cfg(not(unix))]
fn is_executable(path: &Path) -> bool {
    path.is_file()
}
