//! Running the binary within bounds, for the hostile-input suite: a run is killed past its time
//! limit and cannot map more than its memory limit (`RLIMIT_AS`), so that a regression fails
//! the test instead of filling the machine; its wall time and peak resident memory (`wait4`'s
//! `ru_maxrss`) are measured and printed, as the issue asks of every case.

use std::io::Write;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::process::{Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// The bounds of one case.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    pub time: Duration,
    /// Address space, MiB: virtual memory, which counts thread stacks and the allocator's
    /// reservations too, so set it well above the resident figure expected.
    pub memory_mib: u64,
}

impl Default for Limits {
    /// A few seconds and a few hundred MB of resident memory, as the suite promises.
    fn default() -> Self {
        Self {
            time: Duration::from_secs(20),
            memory_mib: 1536,
        }
    }
}

/// What a bounded run did.
#[derive(Debug)]
pub struct Run {
    pub status: ExitStatus,
    pub stdout: String,
    pub stderr: String,
    pub wall: Duration,
    /// Peak resident set, MiB.
    pub peak_mib: f64,
    /// Whether the time limit killed it.
    pub timed_out: bool,
}

impl Run {
    pub fn success(&self) -> bool {
        self.status.success()
    }

    /// Asserts the run failed (not by a signal) with one line on stderr containing `want`,
    /// and returns the line.
    pub fn refused(&self, want: &str) -> &str {
        assert!(!self.timed_out, "timed out after {:?}", self.wall);
        assert!(
            self.status.code().is_some_and(|c| c != 0),
            "{:?}: {}",
            self.status,
            self.stderr
        );
        let err = self.stderr.trim_end();
        assert_eq!(err.lines().count(), 1, "one line: {err}");
        assert!(err.contains(want), "want {want:?} in: {err}");
        err
    }

    /// Asserts the run succeeded within its bounds.
    pub fn ok(&self) -> &Self {
        assert!(!self.timed_out, "timed out after {:?}", self.wall);
        assert!(
            self.status.success(),
            "{:?} (signal {:?}): {}",
            self.status,
            self.status.signal(),
            self.stderr
        );
        self
    }
}

/// Runs whitted on `args` in `dir` (the working directory, if given) with `stdin` fed to it,
/// within `limits`, and prints `case`'s figures.
pub fn run(case: &str, args: &[&str], stdin: Option<&[u8]>, limits: Limits) -> Run {
    run_in(case, args, None, stdin, limits)
}

/// [`run`] with a working directory.
pub fn run_in(
    case: &str,
    args: &[&str],
    dir: Option<&std::path::Path>,
    stdin: Option<&[u8]>,
    limits: Limits,
) -> Run {
    let mut command = Command::new(env!("CARGO_BIN_EXE_whitted"));
    command
        .args(args)
        .env_remove("WHITTED_MAX_INPUT_MIB")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    if let Some(dir) = dir {
        command.current_dir(dir);
    }
    let bytes = limits.memory_mib << 20;
    // SAFETY: setrlimit is async-signal-safe and touches no memory of the parent; the closure
    // allocates nothing.
    unsafe {
        command.pre_exec(move || {
            let limit = libc::rlimit {
                rlim_cur: bytes,
                rlim_max: bytes,
            };
            if libc::setrlimit(libc::RLIMIT_AS, &limit) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let started = Instant::now();
    let mut child = command.spawn().expect("run whitted");
    let pid = child.id() as libc::pid_t;
    let mut pipe = child.stdin.take().expect("stdin");
    let input = stdin.unwrap_or_default().to_vec();
    // Fed from a thread: whitted may stop reading, and then the write fails, which is fine.
    let feeder = std::thread::spawn(move || {
        let _ = pipe.write_all(&input);
    });
    let out = child.stdout.take().expect("stdout");
    let err = child.stderr.take().expect("stderr");
    let out = std::thread::spawn(move || read_all(out));
    let err = std::thread::spawn(move || read_all(err));
    // The watchdog: kills the child past the time limit. `done` tells it the child was reaped,
    // so that it never signals a pid that may have been reused.
    let (done_tx, done_rx) = std::sync::mpsc::channel::<()>();
    let time = limits.time;
    let watchdog = std::thread::spawn(move || {
        if done_rx.recv_timeout(time).is_err() {
            // SAFETY: plain system call; the child is not reaped before `done` is sent.
            unsafe { libc::kill(pid, libc::SIGKILL) };
            true
        } else {
            false
        }
    });
    let mut status: libc::c_int = 0;
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: `status` and `usage` are valid for writes; `pid` is our unreaped child.
    let reaped = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    let wall = started.elapsed();
    let _ = done_tx.send(());
    let timed_out = watchdog.join().unwrap();
    assert_eq!(reaped, pid, "wait4: {}", std::io::Error::last_os_error());
    // Keep std's Child from waiting again: it was reaped above.
    std::mem::forget(child);
    feeder.join().unwrap();
    let run = Run {
        status: ExitStatus::from_raw(status),
        stdout: out.join().unwrap(),
        stderr: err.join().unwrap(),
        wall,
        peak_mib: usage.ru_maxrss as f64 / 1024.0,
        timed_out,
    };
    println!(
        "hostile case {case}: {:.2} s, peak {:.0} MiB, {}",
        run.wall.as_secs_f64(),
        run.peak_mib,
        if run.timed_out {
            "killed at the time limit".to_string()
        } else {
            format!("{}", run.status)
        }
    );
    run
}

/// All of `r`, as text.
fn read_all(mut r: impl std::io::Read) -> String {
    let mut s = Vec::new();
    let _ = r.read_to_end(&mut s);
    String::from_utf8_lossy(&s).into_owned()
}
