//! The real binary: run to its end, its one-line refusals, a demo log it streams, children
//! waited for with a deadline, and a test run alone in a child process of its test binary.

use super::files::{logs_in, s};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Output};
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

pub const BIN: &str = env!("CARGO_BIN_EXE_cablescope");

/// Held while a child is started or a pseudo-terminal made: a pty's descriptors are not
/// close-on-exec when made, so a child started meanwhile by a test running alongside would
/// keep the master open (and a device would never look unplugged).
pub fn spawn_lock() -> MutexGuard<'static, ()> {
    static SPAWN: Mutex<()> = Mutex::new(());
    SPAWN.lock().unwrap_or_else(|e| e.into_inner())
}

/// The settings folder of every program the tests start (`XDG_CONFIG_HOME`), one per test
/// process: what `stream` remembers never reaches the tester's own `~/.config`.
pub fn test_config_home() -> PathBuf {
    std::env::temp_dir().join(format!("cablescope-test-config-{}", std::process::id()))
}

/// `command` with [`test_config_home`] as its settings folder, unless it sets its own.
pub fn isolated(command: &mut Command) -> &mut Command {
    if !command
        .get_envs()
        .any(|(k, _)| k == std::ffi::OsStr::new("XDG_CONFIG_HOME"))
    {
        command.env("XDG_CONFIG_HOME", test_config_home());
    }
    command
}

/// Starts `command` under [`spawn_lock`].
pub fn spawn(command: &mut Command) -> Child {
    let _guard = spawn_lock();
    isolated(command).spawn().expect("the command starts")
}

/// Runs `command` to its end (started under [`spawn_lock`]).
pub fn output(command: &mut Command) -> Output {
    let child = {
        let _guard = spawn_lock();
        isolated(command)
            .stdin(std::process::Stdio::null())
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("the command starts")
    };
    child.wait_with_output().expect("the command ends")
}

/// Runs the real `cablescope` binary: (exit status, stdout, stderr).
pub fn run_cli(args: &[&str]) -> (i32, String, String) {
    let out = output(Command::new(BIN).args(args));
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The one `cablescope:` line of a refusal.
pub fn one_line(err: &str) -> &str {
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "one line expected: {err:?}");
    assert!(lines[0].starts_with("cablescope: "), "{err:?}");
    lines[0]
}

/// A short demo stream of `profile` (`samples` rows at 200 a second) logged into `dir`; its
/// CSV path.
pub fn demo_log(dir: &Path, profile: &str, samples: u32) -> PathBuf {
    let (code, _, err) = run_cli(&[
        "stream",
        "--demo",
        "--rate",
        "200",
        "--profile",
        profile,
        "--samples",
        &samples.to_string(),
        "--log-dir",
        s(dir),
    ]);
    assert_eq!(code, 0, "{err}");
    let mut csv = logs_in(dir);
    assert_eq!(csv.len(), 1, "{csv:?}");
    csv.pop().unwrap()
}

/// A child process, killed and reaped when dropped (when its test ends, also by a panic).
pub struct Reaped(pub Child);

impl Drop for Reaped {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Polls `done` every `poll` until it holds (true) or `limit` has passed (false).
pub fn wait_until(limit: Duration, poll: Duration, mut done: impl FnMut() -> bool) -> bool {
    let until = Instant::now() + limit;
    loop {
        if done() {
            return true;
        }
        if Instant::now() > until {
            return false;
        }
        std::thread::sleep(poll);
    }
}

/// Waits for `child` up to `limit`, polling every `poll`: its status, or None when it was
/// still running (it is then killed and reaped).
pub fn wait_child(child: &mut Child, limit: Duration, poll: Duration) -> Option<ExitStatus> {
    let mut status = None;
    wait_until(limit, poll, || {
        status = child.try_wait().unwrap();
        status.is_some()
    });
    if status.is_none() {
        let _ = child.kill();
        let _ = child.wait();
    }
    status
}

/// For a test that changes what its whole process shares (the working folder, descriptors 1
/// and 2, the process's CPU time): runs test `name` (its path in the test binary, `--exact`)
/// alone in a child process of this test binary. True in that child, where the caller then
/// runs its body; in the test binary's own process the child is run and must pass (its
/// output is shown when it does not), and the answer is false.
pub fn in_own_process(name: &str) -> bool {
    const ALONE: &str = "CABLESCOPE_TEST_ALONE";
    if std::env::var(ALONE).is_ok_and(|v| v == name) {
        return true;
    }
    let out = output(
        Command::new(std::env::current_exe().unwrap())
            .args([name, "--exact", "--test-threads", "1", "--nocapture"])
            .env(ALONE, name),
    );
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "{name} in its own process:\n{text}");
    assert!(
        text.contains("1 passed"),
        "{name} ran in its own process:\n{text}"
    );
    false
}

/// `cablescope estimate --profile single-3 --input INPUT --output OUTPUT`: a single-3 batch.
pub fn batch(input: &Path, output: &Path) -> (i32, String, String) {
    run_cli(&[
        "estimate",
        "--profile",
        "single-3",
        "--input",
        s(input),
        "--output",
        s(output),
    ])
}

/// `cablescope calibrate --profile PROFILE --input INPUT --output OUTPUT` and `extra`.
pub fn calibrate_cli(
    profile: &str,
    input: &Path,
    output: &Path,
    extra: &[&str],
) -> (i32, String, String) {
    let mut args = vec![
        "calibrate",
        "--profile",
        profile,
        "--input",
        s(input),
        "--output",
        s(output),
    ];
    args.extend_from_slice(extra);
    run_cli(&args)
}
