//! End to end, issue 24, item 3: the real binary in tmux (120x40) streaming the demo of
//! profiles/single-3-sensors.toml shows the other sensors' table and the tracked tip, quits
//! with q and has logged every channel. Every wait is bounded.

use crate::support::tmux::Tmux;
use crate::support::{TempDir, logs_in, read_csv, sensors_profile};
use std::time::Duration;

#[test]
fn the_real_app_streams_the_sensors_demo_in_tmux() {
    let dir = TempDir::new("tmux-sensors");
    let logs = dir.path().join("logs");
    let command = format!(
        "'{}' --demo --rate 50 --profile '{}' --log-dir '{}'; echo \"EXIT=$?\"; sleep 120",
        env!("CARGO_BIN_EXE_cablescope"),
        sensors_profile().display(),
        logs.display()
    );
    let tmux = Tmux::start("sensors", dir.path(), 120, 40, &command);
    let screen = tmux.wait_for("converged", Duration::from_secs(30));
    for text in ["┌ Other sensors", "f1 N", "px mm", "× tracked"] {
        assert!(screen.contains(text), "{text}\n{screen}");
    }
    tmux.keys(&["q"]);
    let after = tmux.wait_for("EXIT=", Duration::from_secs(10));
    assert!(after.contains("EXIT=0"), "{after}");
    let rows = read_csv(&logs_in(&logs)[0]);
    assert!(!rows.is_empty());
    assert!(
        rows.iter()
            .all(|r| !r["a1"].is_empty() && !r["tracker_x_mm"].is_empty())
    );
}
