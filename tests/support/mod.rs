//! The one helper module of the test binaries (`tests/it`, `tests/e2e`): the app driver, the
//! command-line runner, temporary folders, the seeded generator, the estimator's and the
//! calibration's synthetic data, plot logs, the tracking allocator and the tmux harness.
//! The items most tests use are re-exported here.
#![allow(dead_code, unused_imports)]

pub mod alloc;
pub mod app;
pub mod calibrate;
pub mod cli;
pub mod estimate;
pub mod files;
pub mod plot;
pub mod rng;
pub mod tmux;

/// The check of a random case (`Rng`'s cases, in the hostile-input tests): unless `cond`
/// holds, the enclosing function returns `Err` with the message, which names the input.
#[macro_export]
macro_rules! ensure {
    ($cond:expr, $($message:tt)+) => {
        if !$cond {
            return Err(format!($($message)+));
        }
    };
}

pub use app::*;
pub use calibrate::*;
pub use cli::*;
pub use estimate::*;
pub use files::*;
pub use rng::Rng;

/// insta's settings for the snapshots in `tests/snapshots/`, named as each was first (the
/// old test file's name, `__`, the snapshot's), whichever module asserts them.
pub fn snapshots() -> insta::Settings {
    let mut settings = insta::Settings::clone_current();
    settings.set_snapshot_path("../snapshots");
    settings.set_prepend_module_to_snapshot(false);
    settings
}

/// A test whose precondition is missing here (`reason`): under CI (`CI` set to anything but
/// empty or `false`; CI runs `.ci/run` with `CI=true`, as root) it fails; elsewhere it says so
/// on the terminal (past the test harness's capture), and the caller returns.
pub fn cannot_run_here(reason: &str) {
    let test = std::thread::current()
        .name()
        .unwrap_or("a test")
        .to_string();
    let ci = std::env::var("CI").unwrap_or_default();
    assert!(
        ci.is_empty() || ci == "false",
        "{test} cannot run: {reason}; CI runs as root and must run it"
    );
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "NOT RUN {test}: {reason}");
}
