//! Issue 9: one error style (one `cablescope:` line, exit 2, clap's errors included), global
//! options before or after the subcommand, negative numbers as option values; a property test
//! over command lines of every subcommand, spawned (the app and the live commands included;
//! `hostile_cli.rs` runs over 1000 more in-process).

use crate::ensure;
use crate::support;
use crate::support::rng::Rng;
use crate::support::{TempDir, one_line, run_cli, wait_child};
use std::process::{Command, Stdio};
use std::time::Duration;

#[test]
fn clap_errors_are_one_line_with_exit_status_2() {
    for args in [
        &["estimate", "--bogus"][..],
        &["simulate"][..],
        &["nonsense"][..],
        &["fake-device", "--lines", "many"][..],
        &["stream", "--demo", "--port", "/dev/null"][..],
        &["replay"][..],
        &["simulate", "--tensions"][..],
    ] {
        let (code, out, err) = run_cli(args);
        assert_eq!(code, 2, "{args:?}");
        assert_eq!(out, "", "{args:?}");
        one_line(&err);
    }
    let (code, _, err) = run_cli(&["estimate", "--bogus"]);
    assert_eq!(code, 2);
    assert!(err.contains("--bogus"), "{err}");
}

#[test]
fn help_and_version_still_exit_0() {
    for args in [
        &["--help"][..],
        &["--version"][..],
        &["estimate", "--help"][..],
        &["help", "stream"][..],
    ] {
        let (code, out, err) = run_cli(args);
        assert_eq!(code, 0, "{args:?}: {err}");
        assert!(!out.is_empty(), "{args:?}");
    }
    let (_, out, _) = run_cli(&["--version"]);
    assert!(out.starts_with("cablescope "), "{out}");
}

#[test]
fn negative_numbers_reach_the_option_they_are_for() {
    let (code, _, err) = run_cli(&["fake-device", "--rate", "-1", "--lines", "1"]);
    assert_eq!(code, 2);
    let line = one_line(&err);
    assert!(
        line.contains("--rate") && !line.contains("unexpected"),
        "{line}"
    );
    let (code, _, err) = run_cli(&["stream", "--demo", "--duration", "-2"]);
    assert_eq!(code, 2);
    assert!(one_line(&err).contains("--duration"), "{err}");
    let (code, out, err) = run_cli(&["simulate", "--tensions", "-1,0,0"]);
    assert_eq!(code, 2, "{out}");
    assert!(one_line(&err).contains("tension"), "{err}");
    let (code, out, err) = run_cli(&["estimate", "--displacements", "-4.48,9.17,-4.34"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("profile single-3: "), "{out}");
}

#[test]
fn global_options_work_before_or_after_the_subcommand() {
    let six = "5,0,0,2,0,0";
    let (code, out, err) = run_cli(&["--profile", "two-6", "simulate", "--tensions", six]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("two-6"), "{out}");
    let (code, out, err) = run_cli(&["simulate", "--tensions", six, "--profile", "two-6"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("two-6"), "{out}");

    let dir = TempDir::new("int-global");
    for (k, before) in [true, false].into_iter().enumerate() {
        let logs = dir.path().join(format!("logs{k}"));
        let logs = logs.to_str().unwrap();
        let mut args = vec!["stream", "--demo", "--samples", "3"];
        if before {
            args.splice(0..0, ["--log-dir", logs]);
        } else {
            args.extend(["--log-dir", logs]);
        }
        let (code, _, err) = run_cli(&args);
        assert_eq!(code, 0, "{args:?}: {err}");
        assert_eq!(
            support::logs_in(std::path::Path::new(logs)).len(),
            1,
            "{args:?}"
        );
    }
    // The demo switch before the subcommand.
    let logs = dir.path().join("logs-demo");
    let (code, _, err) = run_cli(&[
        "--demo",
        "--rate",
        "200",
        "stream",
        "--samples",
        "3",
        "--log-dir",
        logs.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");

    // Where an option has no meaning it is refused, never ignored.
    for args in [
        &["--log-dir", "X", "simulate", "--tensions", "1,0,0"][..],
        &["simulate", "--tensions", "1,0,0", "--rate", "5"][..],
        &[
            "--port",
            "/dev/null",
            "estimate",
            "--displacements",
            "1,0,0",
        ][..],
        &["fake-device", "--lines", "1", "--log-dir", "X"][..],
    ] {
        let (code, _, err) = run_cli(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        let line = one_line(&err);
        assert!(line.contains("--"), "{args:?}: {line}");
    }
    assert!(!std::path::Path::new("X").exists());
}

// ---- the property test over command lines ----

#[test]
fn each_subcommand_lists_and_takes_only_its_own_options() {
    let app = cablescope::cli::globals::APP_OPTIONS;
    for (subcommand, takes) in [
        ("simulate", &["--profile"][..]),
        ("estimate", &["--profile"][..]),
        ("calibrate", &["--profile"][..]),
        ("plot", &["--profile"][..]),
        ("fake-device", &["--profile", "--rate"][..]),
        ("replay", &["--profile", "--log-dir"][..]),
        ("stream", &app[..]),
    ] {
        let (code, help, err) = run_cli(&[subcommand, "--help"]);
        assert_eq!(code, 0, "{subcommand}: {err}");
        for option in app {
            let listed = help.lines().any(|l| {
                l.trim_start()
                    .strip_prefix(option)
                    .is_some_and(|rest| rest.is_empty() || rest.starts_with(' '))
            });
            assert_eq!(
                listed,
                takes.contains(&option),
                "{subcommand} --help and {option}:\n{help}"
            );
        }
    }
    // Before the subcommand: the subcommand's own when it takes it, else refused by name.
    let (code, out, err) = run_cli(&[
        "--profile",
        "two-6",
        "simulate",
        "--tensions",
        "0,1,0,0,0,0",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("profile two-6"), "{out}");
    let (code, _, err) = run_cli(&["--log-dir", "X", "simulate", "--tensions", "1,0,0"]);
    assert_eq!(code, 2);
    assert_eq!(
        one_line(&err),
        "cablescope: --log-dir has no meaning for simulate"
    );
    // After it, an option it does not take is clap's unknown argument.
    let (code, _, err) = run_cli(&["simulate", "--tensions", "1,0,0", "--demo"]);
    assert_eq!(code, 2);
    assert!(
        one_line(&err).contains("unexpected argument '--demo'"),
        "{err}"
    );
}

/// Values an option may get: sane, hostile and malformed.
fn value(r: &mut Rng) -> String {
    const VALUES: &[&str] = &[
        "1",
        "0",
        "-1",
        "1e-30",
        "nan",
        "inf",
        "",
        "5,0,0",
        "9.17,-4.48,-4.34",
        "two-6",
        "single-3",
        "/dev/null",
        "/nonexistent/x.csv",
        "auto",
        "in.csv",
        "out.csv",
        "2",
        "9999999999999999999999",
        "\u{e9}\u{1f980}",
        // Issue 22's: tiny noises, infinities, special files, a FIFO, a name with escapes.
        "1e-320",
        "1e309",
        "-inf",
        "/dev/zero",
        "/dev/full",
        "fifo",
        "esc\u{1b}[2J",
        "9.17,-4.48,-4.34,77,nan",
    ];
    // Now and then (as often as each fixed value) a short random word.
    match r.below(VALUES.len() + 1) {
        k if k < VALUES.len() => VALUES[k].to_string(),
        _ => r.text("abcdefghijklmnopqrstuvwxyz0123456789,.=-", 8),
    }
}

const OPTIONS: [&str; 31] = [
    "--from",
    "--to",
    "--model-error-mm",
    "--profile",
    "--log-dir",
    "--rate",
    "--baud",
    "--port",
    "--tensions",
    "--displacements",
    "--slack",
    "--input",
    "--output",
    "--samples",
    "--duration",
    "--garbage-every",
    "--link",
    "--lines",
    "--seed",
    "--speed",
    "--noise-mm",
    "--json",
    "--demo",
    "--force",
    "--headless",
    "--tare",
    "--bogus",
    "--fit",
    "--folds",
    "--format",
    "--cables",
];

/// One option with or without a value, or a stray word.
fn word(r: &mut Rng) -> Vec<String> {
    match r.weighted(&[4, 2, 1]) {
        0 => vec![r.pick(&OPTIONS).to_string(), value(r)],
        1 => vec![r.pick(&OPTIONS).to_string()],
        _ => vec![value(r)],
    }
}

/// Runs the binary (in `dir`, stdin closed) and waits at most 20 s.
fn run_bounded(dir: &std::path::Path, args: &[String]) -> (Option<i32>, String) {
    let mut child = support::spawn(
        Command::new(support::BIN)
            .args(args)
            .current_dir(dir)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped()),
    );
    let Some(status) = wait_child(
        &mut child,
        Duration::from_secs(20),
        Duration::from_millis(5),
    ) else {
        return (None, "still running after 20 s".into());
    };
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    (status.code(), err)
}

#[test]
fn every_command_line_exits_0_or_2_with_one_line_on_error() {
    const SUBCOMMANDS: &[&str] = &[
        "simulate",
        "simulate",
        "estimate",
        "estimate",
        "estimate",
        "stream",
        "fake-device",
        "replay",
        "replay",
        "plot",
        "calibrate",
        "",
        "help",
    ];
    let mut rng = Rng::raw(0x22_A46);
    for _ in 0..256 {
        let sub = rng.pick(SUBCOMMANDS);
        let words: Vec<Vec<String>> = (0..rng.below(5)).map(|_| word(&mut rng)).collect();
        if let Err(e) = command_line_case(sub, words) {
            panic!("{e}");
        }
    }
}

/// One case of [`every_command_line_exits_0_or_2_with_one_line_on_error`].
fn command_line_case(sub: &str, words: Vec<Vec<String>>) -> Result<(), String> {
    let dir = TempDir::new("int-argv");
    std::fs::write(dir.path().join("in.csv"), "d1,d2,d3\n9.17,-4.48,-4.34\n").unwrap();
    let fifo = std::ffi::CString::new(dir.path().join("fifo").to_str().unwrap()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(fifo.as_ptr(), 0o600) }, 0);
    let mut args: Vec<String> = Vec::new();
    if !sub.is_empty() {
        args.push(sub.to_string());
    }
    args.extend(words.into_iter().flatten());
    // Live commands end by themselves: a bound on what they stream.
    match sub {
        "stream" => args.extend(["--duration".into(), "0.3".into()]),
        "fake-device" => args.extend(["--lines".into(), "1".into()]),
        _ => {}
    }
    let (code, err) = run_bounded(dir.path(), &args);
    ensure!(
        code == Some(0) || code == Some(2),
        "{args:?}: {code:?} {err}"
    );
    ensure!(!err.contains("panicked"), "{args:?}: {err}");
    if code == Some(2) {
        // The refusal is the last line; clap's usage text never shows.
        let last = err.lines().last().unwrap_or("");
        ensure!(last.starts_with("cablescope: "), "{:?}: {}", args, err);
        ensure!(
            !err.contains("Usage:") && !err.contains("error:"),
            "{:?}: {}",
            args,
            err
        );
    }
    Ok(())
}
