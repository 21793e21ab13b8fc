//! Decides at build time whether the window tests can run: they drive the real window under a
//! private X server and need `Xvfb` and `xdotool` on `PATH`. Without them the tests are built
//! with `cfg(no_xvfb)`, which marks them `#[ignore]` with the reason, so `cargo test` reports them
//! as ignored rather than passed. Under `CI=true` the cfg is never set: a missing tool fails the
//! tests there. `WHITTED_NO_XVFB=1` builds as if the tools were missing (to check the skip).

use std::env;
use std::path::{Path, PathBuf};

const TOOLS: [&str; 2] = ["Xvfb", "xdotool"];

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    for var in ["PATH", "CI", "WHITTED_NO_XVFB"] {
        println!("cargo::rerun-if-env-changed={var}");
    }
    println!("cargo::rustc-check-cfg=cfg(no_xvfb)");

    let hidden = env::var("WHITTED_NO_XVFB").is_ok_and(|v| v == "1");
    let found: Vec<PathBuf> = if hidden {
        Vec::new()
    } else {
        TOOLS.iter().filter_map(|tool| on_path(tool)).collect()
    };
    // A tool removed later runs the script again; one installed later needs a new PATH or a
    // `touch build.rs` (the ignore reason says so).
    for path in &found {
        println!("cargo::rerun-if-changed={}", path.display());
    }
    let ci = env::var("CI").is_ok_and(|v| v == "true");
    if found.len() < TOOLS.len() && !ci {
        println!("cargo::rustc-cfg=no_xvfb");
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
