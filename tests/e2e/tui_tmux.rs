//! End to end: the real binary in tmux (120x40). Types the single-3 reading, presses Enter,
//! checks the screen and the CSV row, quits with Esc q; the demo stream at 80x24 until
//! estimates arrive; stream control: space pauses the panes while the log grows, a note
//! lands on exactly one streamed row, x stops the stream; and a caliper's presses at 100x30
//! (each reading ended by Enter, Tab or a literal CR LF) logging exactly one row. Every wait
//! is bounded; the tmux server (a private socket) is killed at the end, also when the test
//! fails.

use crate::support::estimator;
use crate::support::tmux::Tmux;
use crate::support::{self, TempDir, csv_rows, logs_in, read_csv, wait_until};
use cablescope::estimate::{EstimatorOptions, SlackChoice};
use std::process::Command;
use std::time::{Duration, Instant};

#[test]
fn typing_a_reading_and_enter_shows_the_estimate_and_writes_the_csv_row() {
    let dir = TempDir::new("tmux");
    let logs = dir.path().join("logs");
    // After the app, the shell reports its exit status and whether the tty is back in
    // canonical mode (raw mode undone), then waits to be killed.
    let command = format!(
        "'{}' --log-dir '{}'; echo \"EXIT=$? $(stty -a | grep -o -- '-*icanon' | head -n 1)\"; \
         sleep 120",
        env!("CARGO_BIN_EXE_cablescope"),
        logs.display()
    );
    let tmux = Tmux::start("e2e", dir.path(), 120, 40, &command);

    let first = tmux.wait_for("Sensing cables (mm)", Duration::from_secs(20));
    assert!(first.contains("single-3 · built-in"), "{first}");
    assert!(first.contains("no estimate yet"), "{first}");

    for (k, value) in ["9.17", "-4.48", "-4.34"].iter().enumerate() {
        tmux.type_text(value);
        tmux.keys(&[if k < 2 { "Tab" } else { "Enter" }]);
    }
    // The paper's reading departs from the model by 0.08 mm RMS, well within the profile's
    // model error (0.564 mm, issue 21): a converged fit, the message says where it went.
    let screen = tmux.wait_for("estimate 1 written to session-", Duration::from_secs(30));

    let direct = estimator("single-3", EstimatorOptions::default())
        .estimate(&[9.17, -4.48, -4.34], &SlackChoice::Auto, None)
        .unwrap();
    let line = |prefix: &str| {
        screen
            .lines()
            .find(|l| l.contains(prefix))
            .unwrap_or_else(|| panic!("no '{prefix}' line:\n{screen}"))
            .to_string()
    };
    assert!(screen.contains("converged · rms"), "{screen}");
    assert!(screen.contains("noise 0.02 + model 0.564 mm"), "{screen}");
    assert!(
        line("│ T1 ").contains(&format!("{:.3}", direct.tensions_n[0])),
        "{screen}"
    );
    // Each free tension with its 1-sigma, the chi-square test in the header.
    let sd = direct.tensions_sd_n[0].unwrap();
    assert!(line("│ T1 ").contains(&format!("+- {sd:.3}")), "{screen}");
    assert!(
        screen.contains(&format!("chi2 {:.1} / {} dof", direct.chi2, direct.dof)),
        "{screen}"
    );
    assert!(line("│ T2 ").contains("pinned"), "{screen}");
    assert!(line("│ T3 ").contains("slack"), "{screen}");
    assert!(
        line("d1 [9.17").contains(&format!("{:.3}", direct.model_mm[0])),
        "{screen}"
    );
    assert!(
        screen.contains(&format!("tip x {:.1}", direct.tip_mm[0])),
        "{screen}"
    );

    let files = logs_in(&logs);
    assert_eq!(files.len(), 1, "{files:?}");
    let name = files[0].file_name().unwrap().to_str().unwrap().to_string();
    assert!(line("log session-").contains(&name), "{screen}");
    let rows = read_csv(&files[0]);
    assert_eq!(rows.len(), 1);
    let row = &rows[0];
    assert_eq!(
        [&row["d1"], &row["d2"], &row["d3"]],
        ["9.170000", "-4.480000", "-4.340000"]
    );
    assert_eq!(row["T1"], format!("{:.6}", direct.tensions_n[0]));
    assert_eq!(row["slack"], "3");
    assert_eq!(row["pinned"], "2");
    assert_eq!(row["status"], "converged");
    assert_eq!(row["source"], "keyboard");
    assert!(row["timestamp"].ends_with('Z') && row["timestamp"].contains('T'));
    assert!(row["solve_us"].parse::<u64>().is_ok_and(|us| us > 0));

    // Esc leaves the fields, q quits with status 0 and the terminal restored.
    escape(&tmux);
    tmux.keys(&["q"]);
    let after = tmux.wait_for("EXIT=", Duration::from_secs(10));
    assert!(after.contains("EXIT=0 icanon"), "{after}");
    let alternate = tmux.run(&[
        "display-message",
        "-p",
        "-t",
        &tmux.session,
        "#{alternate_on}",
    ]);
    assert_eq!(
        String::from_utf8_lossy(&alternate.stdout).trim(),
        "0",
        "alternate screen left"
    );
    assert!(tmux.alive());
}

#[test]
fn the_demo_stream_shows_estimates_arriving_and_logs_rows_from_demo() {
    let dir = TempDir::new("tmux-demo");
    let logs = dir.path().join("logs");
    let command = format!(
        "'{}' --demo --rate 50 --log-dir '{}'; echo \"EXIT=$?\"; sleep 120",
        env!("CARGO_BIN_EXE_cablescope"),
        logs.display()
    );
    let tmux = Tmux::start("demo", dir.path(), 80, 24, &command);

    let screen = tmux.wait_for("source demo · ", Duration::from_secs(20));
    // Link state first; the profile is the first thing left out of a narrow header.
    assert!(
        screen.lines().next().unwrap().contains("source demo · "),
        "{screen}"
    );
    // Estimates arrive: the row count passes 25 (half a second of the demo) and a fit shows.
    let start = Instant::now();
    let rows_on = |screen: &str| -> Option<u64> {
        let after = screen.split("rows ").nth(1)?;
        after.split(' ').next()?.parse().ok()
    };
    let screen = loop {
        let screen = tmux.screen();
        if rows_on(&screen).is_some_and(|n| n >= 25) && screen.contains("converged") {
            break screen;
        }
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "no estimates arriving:\n{screen}"
        );
        std::thread::sleep(Duration::from_millis(100));
    };
    assert!(screen.contains("not estimated 0"), "{screen}");
    assert!(screen.contains("/s"), "the rate shows: {screen}");

    // q answers straight away (the stream starts outside the fields).
    tmux.keys(&["q"]);
    let after = tmux.wait_for("EXIT=", Duration::from_secs(10));
    assert!(after.contains("EXIT=0"), "{after}");
    let files = logs_in(&logs);
    assert_eq!(files.len(), 1, "{files:?}");
    let rows = read_csv(&files[0]);
    assert!(rows.len() >= 25, "{} rows", rows.len());
    assert!(rows.iter().all(|r| r["source"] == "demo"));
    let converged = rows.iter().filter(|r| r["status"] == "converged").count();
    assert!(converged >= 25, "{converged} converged rows");
    // The demo knows the tensions it applied; the estimates follow them.
    for r in rows.iter().filter(|r| r["status"] == "converged") {
        for j in 1..=3 {
            let est: f64 = r[&format!("T{j}")].parse().unwrap();
            let applied: f64 = r[&format!("applied_T{j}")].parse().unwrap();
            assert!((est - applied).abs() < 0.25, "{r:?}");
        }
    }
    assert!(tmux.alive());
}

/// Esc out of the fields, waiting until the help bar lists the keys outside them: the Esc was
/// read alone, so the next key sent is not taken with it for an Alt chord.
fn escape(tmux: &Tmux) {
    tmux.keys(&["Escape"]);
    tmux.wait_until(
        "help bar of the keys outside the fields",
        Duration::from_secs(10),
        |screen| {
            screen
                .lines()
                .rev()
                .find(|l| !l.trim().is_empty())
                .is_some_and(|bar| bar.contains("Tab/i fields"))
        },
    );
}

#[test]
fn the_demo_stream_pauses_takes_a_note_on_one_row_and_stops_with_x() {
    let dir = TempDir::new("tmux-control");
    let logs = dir.path().join("logs");
    let command = format!(
        "'{}' --demo --rate 50 --log-dir '{}'; echo \"EXIT=$?\"; sleep 120",
        env!("CARGO_BIN_EXE_cablescope"),
        logs.display()
    );
    let tmux = Tmux::start("control", dir.path(), 80, 24, &command);
    tmux.wait_for("converged", Duration::from_secs(30));
    let log = {
        let start = Instant::now();
        loop {
            if let Some(f) = logs_in(&logs).into_iter().next() {
                break f;
            }
            assert!(start.elapsed() < Duration::from_secs(10), "no log file");
            std::thread::sleep(Duration::from_millis(100));
        }
    };

    // Paused: the header says so, the panes keep their numbers, the log keeps growing.
    tmux.keys(&["Space"]);
    let screen = tmux.wait_for("paused", Duration::from_secs(10));
    let t1 = |screen: &str| {
        screen
            .lines()
            .find(|l| l.contains("│ T1 "))
            .map(str::to_string)
    };
    let shown = t1(&screen);
    let rows_then = csv_rows(&log);
    // Half a second of the demo later (the log grown by 25 rows) the panes are still paused.
    let grew = wait_until(Duration::from_secs(30), Duration::from_millis(50), || {
        csv_rows(&log) >= rows_then + 25
    });
    let rows_now = csv_rows(&log);
    assert!(
        grew && rows_now >= rows_then + 25,
        "the log grows while paused: {rows_then} -> {rows_now}"
    );
    let screen = tmux.screen();
    assert!(screen.contains("paused"), "{screen}");
    assert_eq!(t1(&screen), shown, "the panes are paused:\n{screen}");
    tmux.keys(&["Space"]);
    let start = Instant::now();
    while tmux
        .screen()
        .lines()
        .next()
        .unwrap_or("")
        .contains("paused")
    {
        assert!(start.elapsed() < Duration::from_secs(10), "still paused");
        std::thread::sleep(Duration::from_millis(100));
    }

    // A note typed while streaming: into the fields, up to the note, Enter.
    tmux.keys(&["i"]);
    tmux.keys(&["Up"]);
    tmux.type_text("mark-A");
    tmux.keys(&["Enter"]);
    tmux.wait_for("logged on row", Duration::from_secs(10));

    // x stops the stream: back to keyboard entry, the stream's rows stay in the log.
    escape(&tmux);
    tmux.keys(&["x"]);
    let screen = tmux.wait_for("keyboard entry", Duration::from_secs(10));
    assert!(!screen.contains("source demo · "), "{screen}");
    let stopped = csv_rows(&log);

    escape(&tmux);
    tmux.keys(&["q"]);
    let after = tmux.wait_for("EXIT=", Duration::from_secs(10));
    assert!(after.contains("EXIT=0"), "{after}");
    // From the stop to the app's end (the Esc and the q it read meanwhile), no row came.
    assert_eq!(csv_rows(&log), stopped, "no rows after the stop");
    let rows = read_csv(&log);
    let marked: Vec<usize> = rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r["note"].contains("mark-A"))
        .map(|(k, _)| k)
        .collect();
    assert_eq!(marked.len(), 1, "exactly one row has the note");
    assert_eq!(rows[marked[0]]["note"], "mark-A");
    assert_eq!(rows[marked[0]]["source"], "demo", "a streamed row");
    assert!(rows.iter().all(|r| r["source"] == "demo"));
}

#[test]
fn the_port_prompt_connects_to_a_fake_device_link_typed_over_the_prefill() {
    let dir = TempDir::new("tmux-port");
    let logs = dir.path().join("logs");
    let link = dir.path().join("fake-link");
    let mut device = support::spawn(
        Command::new(env!("CARGO_BIN_EXE_cablescope"))
            .args(["fake-device", "--rate", "50", "--link"])
            .arg(&link)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null()),
    );
    struct Kill<'a>(&'a mut std::process::Child);
    impl Drop for Kill<'_> {
        fn drop(&mut self) {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
    let _device = Kill(&mut device);
    let start = Instant::now();
    while !link.exists() {
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "no link from fake-device"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let command = format!(
        "'{}' --log-dir '{}'; echo \"EXIT=$?\"; sleep 120",
        env!("CARGO_BIN_EXE_cablescope"),
        logs.display()
    );
    let tmux = Tmux::start("port", dir.path(), 100, 30, &command);
    tmux.wait_for("no estimate yet", Duration::from_secs(20));
    escape(&tmux);
    tmux.keys(&["s"]);
    tmux.wait_for("baud", Duration::from_secs(10));
    // The first key replaces whatever path was pre-filled.
    tmux.type_text(link.to_str().unwrap());
    tmux.keys(&["Enter"]);
    let name = link.file_name().unwrap().to_str().unwrap();
    let screen = tmux.wait_for("rows ", Duration::from_secs(20));
    assert!(screen.contains(name), "{screen}");
    let start = Instant::now();
    loop {
        let files = logs_in(&logs);
        if let Some(f) = files.first()
            && read_csv(f).len() >= 10
        {
            let rows = read_csv(f);
            assert!(
                rows.iter().all(|r| r["source"] == link.to_str().unwrap()),
                "{:?}",
                rows[0]
            );
            break;
        }
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "no rows from the device"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    tmux.keys(&["q"]);
    let after = tmux.wait_for("EXIT=", Duration::from_secs(10));
    assert!(after.contains("EXIT=0"), "{after}");
}

/// The app at 100x30 typed into as a caliper in keyboard mode types: each reading with
/// `terminator` after it (a key name for send-keys, or literal text to type), 9.17, -4.48,
/// -4.34. Exactly one row is logged, with the three readings and no applied tension, and the
/// next press goes into d1, replacing the last row's reading.
fn caliper_logs_one_row(tag: &str, terminator: Terminator) {
    let dir = TempDir::new(tag);
    let logs = dir.path().join("logs");
    let command = format!(
        "'{}' --log-dir '{}'; echo \"EXIT=$?\"; sleep 120",
        env!("CARGO_BIN_EXE_cablescope"),
        logs.display()
    );
    let tmux = Tmux::start(tag, dir.path(), 100, 30, &command);
    tmux.wait_for("no estimate yet", Duration::from_secs(20));

    for value in ["9.17", "-4.48", "-4.34"] {
        match terminator {
            Terminator::Key(key) => {
                tmux.type_text(value);
                tmux.keys(&[key]);
            }
            // One write, as the wedge's burst of key presses arrives.
            Terminator::Text(end) => tmux.type_text(&format!("{value}{end}")),
        }
    }
    tmux.wait_for("chi2 0.1 / 2 dof", Duration::from_secs(30));
    // A press after the row: when the screen shows it in d1 (replacing 9.17, not appended),
    // every key before it was handled, so the log holds all the rows those keys made.
    tmux.type_text("1");
    let screen = tmux.wait_for(">d1 [1 ", Duration::from_secs(10));
    assert!(screen.contains(" d2 [-4.48 "), "{screen}");
    let files = logs_in(&logs);
    assert_eq!(files.len(), 1, "{files:?}\n{screen}");
    let rows = read_csv(&files[0]);
    assert_eq!(rows.len(), 1, "{rows:?}\n{screen}");
    let row = &rows[0];
    assert_eq!(
        [&row["d1"], &row["d2"], &row["d3"]],
        ["9.170000", "-4.480000", "-4.340000"]
    );
    assert_eq!(
        [&row["applied_T1"], &row["applied_T2"], &row["applied_T3"]],
        ["", "", ""]
    );
    assert_eq!(row["note"], "");
    assert_eq!(row["status"], "converged");
    // No terminator met an empty reading (the LF of a CR LF included): the only message of
    // the session is the estimate's.
    tmux.keys(&["Escape", "m"]);
    let messages = tmux.wait_for("Messages (", Duration::from_secs(10));
    assert!(messages.contains("Messages (1 of the last"), "{messages}");
    assert!(
        messages.contains("estimate 1 written to session-"),
        "{messages}"
    );

    tmux.keys(&["C-c"]);
    let after = tmux.wait_for("EXIT=", Duration::from_secs(10));
    assert!(after.contains("EXIT=0"), "{after}");
    // Quitting wrote nothing more.
    assert_eq!(read_csv(&files[0]).len(), 1);
}

#[derive(Clone, Copy)]
enum Terminator {
    /// A key as send-keys names it (`Enter` sends CR, `Tab` sends HT).
    Key(&'static str),
    /// Literal text after the reading, typed in the same write.
    Text(&'static str),
}

#[test]
fn a_caliper_ending_each_reading_with_enter_logs_exactly_one_row() {
    caliper_logs_one_row("caliper-enter", Terminator::Key("Enter"));
}

#[test]
fn a_caliper_ending_each_reading_with_tab_logs_exactly_one_row() {
    caliper_logs_one_row("caliper-tab", Terminator::Key("Tab"));
}

#[test]
fn a_caliper_ending_each_reading_with_cr_lf_logs_exactly_one_row() {
    caliper_logs_one_row("caliper-crlf", Terminator::Text("\r\n"));
}
