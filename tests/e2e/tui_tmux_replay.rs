//! End to end: `cablescope replay LOG` (the app, not --headless) in tmux at 160x40 on a
//! recorded log of 40 rows a second apart. The replay is paused (the header's `row k of N`
//! stops), stepped with `.` (k + 1), seeks with `]` (k + 1 + 4, the rows in between named
//! skipped), and after `q` the new log on disk holds exactly the rows shown, with the source
//! log's timestamps and notes, the skipped ones absent. Every wait is bounded; the private
//! tmux server is killed at the end, also when the test fails.

use crate::support::tmux::Tmux;
use crate::support::{Recorded, recorded_log};
use crate::support::{START_UNIX_S, TempDir, logs_in, read_csv};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// 40 demo rows of single-3, a second apart, applied tensions and a note on every fifth row.
fn recorded(dir: &Path) -> PathBuf {
    let rows = (0..40).map(|i| Recorded {
        at_s: i as f64,
        demo_t: 1.0 + 0.5 * i as f64,
        device_t: i as f64,
        note: if i % 5 == 0 {
            format!("mark {i}")
        } else {
            String::new()
        },
    });
    recorded_log(dir, "demo", START_UNIX_S - 3600, 5, rows)
}

/// k of the header's `row k of 40`.
fn row_shown(screen: &str) -> usize {
    row_on(screen).unwrap_or_else(|| panic!("no 'row k of 40' on screen:\n{screen}"))
}

/// k of the header's `row k of 40`, if the screen shows one.
fn row_on(screen: &str) -> Option<usize> {
    let at = screen.find(" of 40")?;
    screen[..at].rsplit("row ").next()?.trim().parse().ok()
}

#[test]
fn a_replay_pauses_steps_and_seeks_and_its_new_log_holds_the_rows_shown() {
    let dir = TempDir::new("tmux-replay");
    let source = recorded(&dir.path().join("rec"));
    let logs = dir.path().join("logs");
    let command = format!(
        "'{}' --log-dir '{}' replay '{}' --speed 1; echo \"EXIT=$?\"; sleep 120",
        env!("CARGO_BIN_EXE_cablescope"),
        logs.display(),
        source.display()
    );
    let pane = Tmux::start("replay", dir.path(), 160, 40, &command);
    // Started: the header counts the rows (at whichever one a loaded machine first shows).
    pane.wait_for(" of 40", Duration::from_secs(30));

    pane.type_text(" ");
    let screen = pane.wait_for("paused", Duration::from_secs(10));
    let k = row_shown(&screen);
    assert!(k < 36, "paused too late to seek: row {k}\n{screen}");
    // Paused: no more rows are fed (rows come a second apart at --speed 1). The clock is a
    // second replay of the log at the same speed, started now: once it shows row 4, three
    // rows' time has passed, and the paused replay would have moved on.
    let metronome = Tmux::start(
        "replay-metronome",
        dir.path(),
        160,
        40,
        &format!(
            "'{}' --log-dir '{}' replay '{}' --speed 1; sleep 120",
            env!("CARGO_BIN_EXE_cablescope"),
            dir.path().join("metronome").display(),
            source.display()
        ),
    );
    metronome.wait_until("row 4 of the second replay", Duration::from_secs(60), |s| {
        row_on(s).is_some_and(|m| m >= 4)
    });
    drop(metronome);
    let still = pane.screen();
    assert_eq!(row_shown(&still), k, "the paused replay moved on:\n{still}");

    pane.type_text(".");
    pane.wait_for(&format!("row {} of 40", k + 1), Duration::from_secs(10));
    // 10 % of 40 rows on: rows k+2..k+4 skipped, row k+5 shown.
    pane.type_text("]");
    // The message line is drawn below the header: once it says what the seek skipped, the
    // header above it is the new frame's too (a capture can fall in the middle of a redraw).
    let skipped = format!(
        "seek to row {} of 40: rows {}-{} skipped",
        k + 5,
        k + 2,
        k + 4
    );
    let screen = pane.wait_for(&skipped, Duration::from_secs(10));
    assert_eq!(row_shown(&screen), k + 5, "{screen}");
    assert!(
        screen.contains("paused"),
        "still paused after the seek:\n{screen}"
    );
    // The help bar lists the replay's keys while it runs.
    assert!(
        screen.contains("space pause replay") && screen.contains("[/] seek 10 %"),
        "{screen}"
    );

    pane.type_text("q");
    let end = pane.wait_for("EXIT=", Duration::from_secs(20));
    assert!(end.contains("EXIT=0"), "{end}");

    let files = logs_in(&logs);
    assert_eq!(files.len(), 1, "{files:?}");
    let new = read_csv(&files[0]);
    let old = read_csv(&source);
    let want: Vec<&std::collections::HashMap<String, String>> =
        old[..k + 1].iter().chain(&old[k + 4..k + 5]).collect();
    assert_eq!(new.len(), want.len(), "rows 1..{} and {}", k + 1, k + 5);
    for (i, (n, o)) in new.iter().zip(want).enumerate() {
        for col in [
            "timestamp",
            "elapsed_s",
            "note",
            "d1",
            "applied_T1",
            "applied_T3",
        ] {
            assert_eq!(n[col], o[col], "new row {} column {col}", i + 1);
        }
    }
}
