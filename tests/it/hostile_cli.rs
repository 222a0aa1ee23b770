//! Issue 22: the property test over command lines, in-process (`cli::run_args`, the code
//! `main` runs) so that well over 1000 of them run per test run without 1000 processes: each
//! ends Ok or with one error line, never a panic, within 5 s of CPU (a hang runs into a
//! generous deadline), and leaves no temporary file. The values are sane, hostile (the
//! issue's tiny noises, infinities, special files, FIFOs, NUL tails, CR-only files, names
//! with line breaks and escapes, oversized profiles) and malformed. The live commands and the
//! app are in `integrity_cli.rs`'s smaller sample of spawned processes.
//!
//! The test changes its process's working folder (relative paths land in a temporary folder)
//! and descriptors 1 and 2, and counts the process's CPU time, so it runs alone in a child
//! process of the test binary (`support::in_own_process`).

use crate::ensure;
use crate::support;
use crate::support::TempDir;
use crate::support::rng::Rng;
use std::os::fd::AsRawFd;
use std::path::Path;
use std::time::Duration;

const SINGLE3: &str = include_str!("../../profiles/single-3.toml");

/// Values an option may get, by kind: sane, hostile (the issue's) and malformed.
const NUMBERS: &[&str] = &[
    "1",
    "0",
    "-1",
    "2",
    "0.05",
    "0.1",
    "1e-30",
    "1e-320",
    "1e-310",
    "1e-200",
    "1e309",
    "1e300",
    "-1e300",
    "nan",
    "inf",
    "-inf",
    "",
    "11",
    "9999999999999999999999",
    "abc",
    "5",
    "-5",
];
const LISTS: &[&str] = &[
    "5,0,0",
    "9.17,-4.48,-4.34",
    "9.17,-4.48,-4.34,77,nan",
    "-3.23,5.62,-1.96,1.81,3.56,-5.21",
    "1e300,0,0",
    "1e-320,0,0",
    "nan,0,0",
    "inf,1,2",
    "",
    "1,2",
    "0,0,0",
    "-1,0,0",
    "4.32,6.94,-9.29",
    "1,2,3,4,5,6,7,8,9",
    "0,5,0,0,0,5",
    "1,,2",
];
const PROFILES: &[&str] = &[
    "single-3",
    "two-6",
    "single-4",
    "big.toml",
    "g4.toml",
    "esc.toml",
    "lines.toml",
    "/dev/zero",
    "fifo",
    "nope",
    "log.profile.toml",
    "in.csv",
    "single-3",
    "two-6",
];
const INPUTS: &[&str] = &[
    "in.csv",
    "log.csv",
    "nul.csv",
    "cr.csv",
    "runs.csv",
    "/dev/zero",
    "/dev/full",
    "/dev/null",
    "fifo",
    "/nonexistent/x.csv",
    "esc\u{1b}[2J.csv",
    "two\nlines.csv",
    "figs",
    "",
    "in.csv",
    "log.csv",
    "nul.csv",
];
const OUTPUTS: &[&str] = &[
    "out.csv",
    "out2.csv",
    "in.csv",
    "log.csv",
    "/dev/null",
    "/dev/full",
    "fifo",
    "fifo.svg",
    "figs",
    "out.svg",
    "out.png",
    "/nonexistent/o.csv",
    "",
    "esc\u{1b}[2J.csv",
    "two\nlines.csv",
    ".",
    "out.csv",
];
const SLACKS: &[&str] = &["1", "2", "3", "9", "0", "1,2", "3,4", "auto", "", "x"];
const FITS: &[&str] = &[
    "mu",
    "mu,stiffness,offsets",
    "gains",
    "offsets",
    "x",
    "",
    "gravity-roll",
];
const FORMATS: &[&str] = &["svg", "png", "pdf", ""];
const CABLES: &[&str] = &["1", "1,4", "0", "9", "", "x", "2,3"];

/// Makes a part of a command line from the tests' seeded generator.
type Part = Box<dyn Fn(&mut Rng) -> Vec<String>>;

/// `--flag VALUE` or (more often) nothing, so that many lines get past the options.
fn opt(flag: &'static str, pool: &'static [&'static str]) -> Part {
    Box::new(move |r| {
        if r.chance(0.3) {
            vec![flag.to_string(), r.pick(pool).to_string()]
        } else {
            Vec::new()
        }
    })
}

/// `--flag` or nothing.
fn switch(flag: &'static str) -> Part {
    Box::new(move |r| {
        if r.chance(0.5) {
            vec![flag.to_string()]
        } else {
            Vec::new()
        }
    })
}

/// `--flag VALUE`, always.
fn given(flag: &'static str, pool: &'static [&'static str]) -> Part {
    Box::new(move |r| vec![flag.to_string(), r.pick(pool).to_string()])
}

/// A positional value.
fn positional(pool: &'static [&'static str]) -> Part {
    Box::new(move |r| vec![r.pick(pool).to_string()])
}

/// Now and then a stray option or word.
fn stray() -> Part {
    const OPTIONS: &[&str] = &[
        "--bogus",
        "--json",
        "--force",
        "--demo",
        "--log-dir",
        "--slack",
    ];
    Box::new(|r| match r.weighted(&[8, 1, 1]) {
        0 => Vec::new(),
        1 => vec![r.pick(OPTIONS).to_string(), r.pick(NUMBERS).to_string()],
        _ => vec![r.pick(INPUTS).to_string()],
    })
}

/// The subcommands that run in-process, each with its weight and the parts of its lines.
fn subcommands() -> Vec<(u32, &'static str, Vec<Part>)> {
    vec![
        (
            2,
            "simulate",
            vec![
                given("--tensions", LISTS),
                opt("--profile", PROFILES),
                switch("--json"),
                stray(),
            ],
        ),
        (
            3,
            "estimate",
            vec![
                given("--displacements", LISTS),
                opt("--profile", PROFILES),
                opt("--slack", SLACKS),
                opt("--noise-mm", NUMBERS),
                opt("--model-error-mm", NUMBERS),
                switch("--json"),
                stray(),
            ],
        ),
        (
            3,
            "estimate",
            vec![
                given("--input", INPUTS),
                given("--output", OUTPUTS),
                opt("--profile", PROFILES),
                switch("--force"),
                opt("--slack", SLACKS),
                opt("--noise-mm", NUMBERS),
                stray(),
            ],
        ),
        (
            2,
            "replay",
            vec![
                positional(INPUTS),
                given("--output", OUTPUTS),
                opt("--profile", PROFILES),
                switch("--force"),
                opt("--noise-mm", NUMBERS),
                stray(),
            ],
        ),
        (
            3,
            "plot",
            vec![
                positional(INPUTS),
                opt("--output", OUTPUTS),
                opt("--from", NUMBERS),
                opt("--to", NUMBERS),
                opt("--cables", CABLES),
                opt("--format", FORMATS),
                opt("--profile", PROFILES),
                switch("--force"),
                stray(),
            ],
        ),
        (
            1,
            "calibrate",
            vec![
                given("--profile", PROFILES),
                given("--input", INPUTS),
                given("--output", OUTPUTS),
                opt("--fit", FITS),
                opt("--folds", NUMBERS),
                opt("--noise-mm", NUMBERS),
                switch("--force"),
                opt("--max-iterations", NUMBERS),
                stray(),
            ],
        ),
    ]
}

/// A command line (without the program name) of a subcommand that runs in-process.
fn command_line(subs: &[(u32, &'static str, Vec<Part>)], r: &mut Rng) -> Vec<String> {
    let weights: Vec<u32> = subs.iter().map(|s| s.0).collect();
    let (_, name, parts) = &subs[r.weighted(&weights)];
    let mut line = vec![name.to_string()];
    for part in parts {
        line.extend(part(r));
    }
    line
}

/// The files the values name, made afresh in `dir` for every case.
fn fixtures(dir: &Path, log: &[u8], log_profile: &[u8]) {
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let p = entry.path();
        if p.is_dir() {
            std::fs::remove_dir_all(&p).unwrap();
        } else {
            std::fs::remove_file(&p).unwrap();
        }
    }
    let w = |name: &str, bytes: &[u8]| std::fs::write(dir.join(name), bytes).unwrap();
    w("in.csv", b"d1,d2,d3\n9.17,-4.48,-4.34\n4.32,6.94,-9.29\n");
    w("log.csv", log);
    w("log.profile.toml", log_profile);
    w("runs.csv", log);
    // A crash tail: a line of NULs past the readers' bound.
    let mut nul = log.to_vec();
    nul.extend(std::iter::repeat_n(0u8, (1 << 20) + 10));
    w("nul.csv", &nul);
    w("nul.profile.toml", log_profile);
    let mut cr = b"d1,d2,d3\r".to_vec();
    for _ in 0..50 {
        cr.extend_from_slice(b"9.17,-4.48,-4.34\r");
    }
    w("cr.csv", &cr);
    w(
        "g4.toml",
        SINGLE3
            .replace("[-9.81, 0.0, 0.0]", "[-9.81, 0.0, 0.0, 1.0]")
            .as_bytes(),
    );
    w(
        "esc.toml",
        SINGLE3
            .replacen("name = \"single-3\"", "name = \"x\\u001b[2J\"", 1)
            .as_bytes(),
    );
    w(
        "lines.toml",
        SINGLE3
            .replacen("name = \"single-3\"", "name = \"a\\nb\"", 1)
            .as_bytes(),
    );
    let mut big = SINGLE3.split("[[actuating]]").next().unwrap().to_string();
    for k in 0..64 {
        big += &format!(
            "[[actuating]]\nradius_mm = 200.0\nangle_deg = {}\nend_disk = 8\n",
            k as f64 * 5.0
        );
    }
    big += "[[sensing]]\nradius_mm = 8.5\nangle_deg = 0.0\nend_disk = 8\n";
    w("big.toml", big.as_bytes());
    for fifo in ["fifo", "fifo.svg"] {
        let c = std::ffi::CString::new(dir.join(fifo).to_str().unwrap()).unwrap();
        // SAFETY: a valid NUL-terminated path.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    }
}

/// The CPU time of this process so far.
fn cpu() -> Duration {
    // SAFETY: a zeroed rusage is valid for getrusage to fill.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: valid pointer.
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) };
    let tv = |t: libc::timeval| Duration::new(t.tv_sec as u64, t.tv_usec as u32 * 1000);
    tv(u.ru_utime) + tv(u.ru_stime)
}

/// stdout and stderr to /dev/null while a case runs (the commands print to the descriptors
/// themselves), and back after.
struct Quiet {
    saved: [i32; 2],
}

impl Quiet {
    fn new() -> Quiet {
        let null = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/null")
            .unwrap();
        // SAFETY: duplicating and replacing this process's own descriptors 1 and 2.
        unsafe {
            let saved = [libc::dup(1), libc::dup(2)];
            libc::dup2(null.as_raw_fd(), 1);
            libc::dup2(null.as_raw_fd(), 2);
            Quiet { saved }
        }
    }
}

impl Drop for Quiet {
    fn drop(&mut self) {
        // SAFETY: restoring the descriptors saved in `new`.
        unsafe {
            libc::dup2(self.saved[0], 1);
            libc::dup2(self.saved[1], 2);
            libc::close(self.saved[0]);
            libc::close(self.saved[1]);
        }
    }
}

#[test]
fn over_a_thousand_hostile_command_lines_end_ok_or_with_one_line() {
    if !support::in_own_process(
        "hostile_cli::over_a_thousand_hostile_command_lines_end_ok_or_with_one_line",
    ) {
        return;
    }
    let dir = TempDir::new("hostile-argv");
    let work = dir.path().join("work");
    std::fs::create_dir_all(&work).unwrap();
    // A small log of the demo (with applied tensions) and its profile copy.
    let logs = dir.path().join("logs");
    cablescope::cli::run_args([
        "cablescope",
        "stream",
        "--demo",
        "--rate",
        "10000",
        "--samples",
        "5",
        "--log-dir",
        logs.to_str().unwrap(),
    ])
    .unwrap();
    let log_path = support::logs_in(&logs).pop().unwrap();
    let log = std::fs::read(&log_path).unwrap();
    let log_profile = std::fs::read(cablescope::session::profile_beside(&log_path)).unwrap();
    std::env::set_current_dir(&work).unwrap();

    let subs = subcommands();
    let mut rng = Rng::raw(0x22_C11);
    let case = |words: Vec<String>| -> Result<(), String> {
        fixtures(&work, &log, &log_profile);
        let mut args: Vec<String> = vec!["cablescope".into()];
        args.extend(words);
        if args[1] == "replay" {
            // Without it the app would start.
            args.push("--headless".into());
        }
        let run_args = args.clone();
        let (tx, rx) = std::sync::mpsc::channel();
        let before = cpu();
        let quiet = Quiet::new();
        std::thread::spawn(move || {
            let r = std::panic::catch_unwind(|| cablescope::cli::run_args(&run_args));
            let _ = tx.send(r);
        });
        let got = rx.recv_timeout(Duration::from_secs(120));
        drop(quiet);
        let spent = cpu() - before;
        let outcome = got.map_err(|_| format!("{args:?}: a hang"))?;
        let outcome = outcome.map_err(|_| format!("{args:?}: a panic"))?;
        ensure!(spent < Duration::from_secs(5), "{args:?}: {spent:?} of CPU");
        if let Err(message) = &outcome {
            let line = cablescope::cli::run::one_line(message);
            ensure!(!line.is_empty(), "{args:?}: an empty refusal");
            ensure!(
                !line.contains("Usage:") && !line.contains("panicked"),
                "{args:?}: {line}"
            );
            // Short enough to read: no number of hundreds of digits, no file quoted whole.
            ensure!(line.len() < 600, "{args:?}: {line}");
        }
        let left: Vec<String> = std::fs::read_dir(&work)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".cablescope-tmp"))
            .collect();
        ensure!(left.is_empty(), "{args:?}: left {left:?}");
        Ok(())
    };
    let result = (0..1200).try_for_each(|_| case(command_line(&subs, &mut rng)));
    std::env::set_current_dir(env!("CARGO_MANIFEST_DIR")).unwrap();
    if let Err(e) = result {
        panic!("{e}");
    }
}
