//! End to end, issue 24, item 5: the real binary in tmux (120x40) streaming the demo with
//! the profile's filter on: `f` turns it off and on, q quits, and the log has the filter's
//! tensions. Every wait is bounded.

use crate::support::tmux::Tmux;
use crate::support::{TempDir, filtered_profile, logs_in, read_csv};
use std::time::Duration;

#[test]
fn the_real_app_filters_the_demo_in_tmux() {
    let dir = TempDir::new("tmux-filter");
    let logs = dir.path().join("logs");
    let profile = dir.path().join("filtered.toml");
    std::fs::write(&profile, filtered_profile().to_toml_string()).unwrap();
    let command = format!(
        "'{}' --demo --rate 200 --profile '{}' --log-dir '{}'; echo \"EXIT=$?\"; sleep 120",
        env!("CARGO_BIN_EXE_cablescope"),
        profile.display(),
        logs.display()
    );
    let tmux = Tmux::start("filter", dir.path(), 120, 40, &command);
    tmux.wait_for("Actuating cables (N) · filtered", Duration::from_secs(30));
    tmux.keys(&["f"]);
    let off = tmux.wait_for("filter off", Duration::from_secs(10));
    assert!(off.contains("each sample's own"), "{off}");
    tmux.keys(&["f"]);
    tmux.wait_for("filter on (a = 10 N/s^2)", Duration::from_secs(10));
    tmux.keys(&["q"]);
    let after = tmux.wait_for("EXIT=", Duration::from_secs(10));
    assert!(after.contains("EXIT=0"), "{after}");
    let rows = read_csv(&logs_in(&logs)[0]);
    assert!(rows.iter().any(|r| !r["Tf1"].is_empty()));
}
