//! End to end: the real app in tmux (100x30) reading a gauge per cable from three
//! pseudo-terminals in the Mitutoyo format (`--port d1=PATH,format=mitutoyo` three times).
//! The header shows every port's state; one gauge unplugged and replugged loses no row of the
//! other two, its rows logged not estimated with the reason; the ports are remembered in the
//! settings file and offered again by the port prompt of the next start.

use crate::stream_pty::pty_at;
use crate::support::tmux::Tmux;
use crate::support::{TempDir, logs_in, read_csv};
use std::io::Write;
use std::path::PathBuf;
use std::time::{Duration, Instant};

fn mitutoyo_line(mm: f64) -> String {
    format!("01A{mm:+09.3}\r")
}

#[test]
fn three_gauges_in_the_app_one_unplugged_and_replugged_and_the_ports_remembered() {
    let dir = TempDir::new("tmux-gauges");
    let logs = dir.path().join("logs");
    let config = dir.path().join("config");
    let links: Vec<PathBuf> = (1..=3)
        .map(|j| dir.path().join(format!("gauge{j}")))
        .collect();
    let mut ptys: Vec<Option<_>> = links.iter().map(|l| Some(pty_at(l))).collect();
    let ports: String = links
        .iter()
        .enumerate()
        .map(|(j, l)| format!(" --port 'd{}={},format=mitutoyo'", j + 1, l.display()))
        .collect();
    let command = format!(
        "XDG_CONFIG_HOME='{}' '{}'{ports} --log-dir '{}'; echo \"EXIT=$?\"; sleep 120",
        config.display(),
        env!("CARGO_BIN_EXE_cablescope"),
        logs.display()
    );
    let tmux = Tmux::start("gauges", dir.path(), 100, 30, &command);
    tmux.wait_for("3 gauges", Duration::from_secs(20));

    // Every live gauge sends a reading each 100 ms until the screen shows `until`.
    let reading = [9.17, -4.48, -4.34];
    let mut sent = 0;
    let mut pump = |ptys: &mut Vec<Option<_>>, until: &dyn Fn(&str) -> bool, what: &str| {
        let start = Instant::now();
        loop {
            for (j, pty) in ptys.iter_mut().enumerate() {
                if let Some((master, _)) = pty {
                    let master: &mut serialport::TTYPort = master;
                    let _ = master.write_all(mitutoyo_line(reading[j]).as_bytes());
                }
            }
            sent += 1;
            std::thread::sleep(Duration::from_millis(100));
            let screen = tmux.screen();
            if until(&screen) {
                return screen;
            }
            assert!(
                start.elapsed() < Duration::from_secs(30),
                "no {what}:\n{screen}"
            );
        }
    };
    let screen = pump(
        &mut ptys,
        &|s| s.contains("d1 live, d2 live, d3 live") && s.contains("converged"),
        "three live gauges",
    );
    assert!(
        screen.lines().next().unwrap().contains("3 gauges"),
        "{screen}"
    );
    let settings = config.join("cablescope/settings.toml");
    assert!(settings.is_file(), "remembered after a whole sample");

    // d2 unplugged: its device and link gone, as a USB gauge's node goes.
    ptys[1] = None;
    std::fs::remove_file(&links[1]).unwrap();
    let screen = pump(&mut ptys, &|s| s.contains("d2 OUT"), "d2 out in the header");
    assert!(screen.contains("d1 live"), "{screen}");
    pump(
        &mut ptys,
        &|s| s.contains("not estimated") && s.contains("stale"),
        "rows without d2 not estimated",
    );
    ptys[1] = Some(pty_at(&links[1]));
    pump(
        &mut ptys,
        &|s| s.contains("d1 live, d2 live, d3 live") && !s.contains("stale"),
        "d2 back",
    );

    tmux.keys(&["q"]);
    let after = tmux.wait_for("EXIT=", Duration::from_secs(10));
    assert!(after.contains("EXIT=0"), "{after}");
    let rows = read_csv(&logs_in(&logs)[0]);
    assert!(rows.len() >= 3, "{} rows of {sent} steps", rows.len());
    let without: Vec<_> = rows.iter().filter(|r| r["d2"].is_empty()).collect();
    assert!(!without.is_empty(), "rows were made while d2 was out");
    for r in &without {
        assert_eq!(r["status"], "not estimated", "{r:?}");
        assert!(r["reason"].contains("no reading of d2"), "{r:?}");
        assert_eq!(r["d1"], "9.170000", "{r:?}");
    }
    // After the replug the readings are estimated again (the very last row may be one the
    // estimator had not reached when q stopped the session: `not estimated`, never lost).
    let last_out = rows.iter().rposition(|r| r["d2"].is_empty()).unwrap();
    assert!(
        rows[last_out + 1..]
            .iter()
            .any(|r| r["status"] == "converged" && !r["d2"].is_empty()),
        "no estimate after d2 came back: {:?}",
        &rows[last_out..]
    );

    // The next start offers the remembered ports on the prompt's path line.
    let text = std::fs::read_to_string(&settings).unwrap();
    assert_eq!(text.matches("format = \"mitutoyo\"").count(), 3, "{text}");
    drop(tmux);
    let command = format!(
        "XDG_CONFIG_HOME='{}' '{}' --log-dir '{}'; echo \"EXIT=$?\"; sleep 120",
        config.display(),
        env!("CARGO_BIN_EXE_cablescope"),
        logs.display()
    );
    let tmux = Tmux::start("gauges-again", dir.path(), 100, 30, &command);
    tmux.wait_for("Sensing cables (mm)", Duration::from_secs(20));
    tmux.keys(&["Escape"]);
    // Alone, not an Alt chord with the next key.
    std::thread::sleep(Duration::from_millis(500));
    tmux.keys(&["s"]);
    let screen = tmux.wait_for("Serial port", Duration::from_secs(10));
    assert!(screen.contains("format=mitutoyo"), "{screen}");
}

#[test]
fn the_app_takes_streams_format_and_poll_options_for_polled_gauges() {
    let dir = TempDir::new("tmux-polled");
    let links: Vec<PathBuf> = (1..=3)
        .map(|j| dir.path().join(format!("polled{j}")))
        .collect();
    // Mitutoyo gauges in virtual-COM mode: silent until asked with `1` CR.
    let _devices: Vec<_> = links
        .iter()
        .enumerate()
        .map(|(j, l)| {
            let channel = format!("d{}", j + 1);
            crate::stream_gauges::device(
                l,
                &["--format", "mitutoyo", "--channel", &channel, "--polled"],
            )
        })
        .collect();
    let ports: String = links
        .iter()
        .enumerate()
        .map(|(j, l)| format!(" --port 'd{}={}'", j + 1, l.display()))
        .collect();
    let command = format!(
        "XDG_CONFIG_HOME='{}' '{}'{ports} --format mitutoyo --poll 50 --max-skew-ms 100 \
         --log-dir '{}'; echo \"EXIT=$?\"; sleep 120",
        dir.path().join("config").display(),
        env!("CARGO_BIN_EXE_cablescope"),
        dir.path().join("logs").display()
    );
    let tmux = Tmux::start("polled", dir.path(), 100, 30, &command);
    tmux.wait_until(
        "three polled gauges live and estimated",
        Duration::from_secs(30),
        |s| s.contains("d1 live, d2 live, d3 live") && s.contains("converged"),
    );
    tmux.keys(&["q"]);
    let after = tmux.wait_for("EXIT=", Duration::from_secs(10));
    assert!(after.contains("EXIT=0"), "{after}");
    let rows = read_csv(&logs_in(&dir.path().join("logs"))[0]);
    assert!(!rows.is_empty());
    assert!(
        rows.iter().all(|r| r["source"].contains("d1=")),
        "{:?}",
        rows[0]
    );
}
