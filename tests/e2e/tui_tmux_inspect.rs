//! End to end, issue 26: the real binary in tmux (100x30) streaming the demo under a profile
//! file whose `max_tension_n` the demo's tensions pass: the ALERT banner; `space` pauses, `→`
//! and `←` read the history out at the cursor, `+` zooms; `h` turns the history to the
//! displacements, the residual and back; `p` and a typed path that is no
//! profile refuse it in one line; q quits. Every wait is bounded.

use crate::support::TempDir;
use crate::support::tmux::Tmux;
use cablescope::model::Profile;
use std::time::Duration;

#[test]
fn the_real_app_alerts_inspects_the_history_and_refuses_a_broken_profile_in_tmux() {
    let dir = TempDir::new("tmux-inspect");
    let logs = dir.path().join("logs");
    let mut strict = Profile::builtin("single-3").unwrap();
    strict.max_tension_n = Some(1.0);
    let profile = dir.path().join("strict.toml");
    std::fs::write(&profile, strict.to_toml_string()).unwrap();
    let broken = dir.path().join("broken.toml");
    std::fs::write(&broken, "[robot\nname = ").unwrap();
    let command = format!(
        "'{}' --demo --rate 50 --profile '{}' --log-dir '{}'; echo \"EXIT=$?\"; sleep 120",
        env!("CARGO_BIN_EXE_cablescope"),
        profile.display(),
        logs.display()
    );
    let tmux = Tmux::start("inspect", dir.path(), 100, 30, &command);
    // The demo pulls T1 past 1 N within its first seconds.
    let alert = tmux.wait_for("ALERT T", Duration::from_secs(30));
    assert!(alert.contains("N above max_tension_n 1 N"), "{alert}");

    tmux.keys(&["Escape"]);
    tmux.keys(&["Space"]);
    tmux.wait_for("paused", Duration::from_secs(10));
    tmux.keys(&["Right"]);
    let read = tmux.wait_until("the readout", Duration::from_secs(10), |s| {
        s.lines()
            .any(|l| l.contains("│t ") && l.contains(" s · T1 "))
    });
    assert!(
        read.contains("T2 pinned") || read.contains("T2 0."),
        "{read}"
    );
    tmux.keys(&["Left", "+"]);
    tmux.keys(&["Space"]);
    tmux.wait_for("resumed", Duration::from_secs(10));
    // `h`: the displacements, then the residual, then the tensions again.
    tmux.keys(&["h"]);
    let chart = tmux.wait_for(
        "Displacements over the session (mm)",
        Duration::from_secs(10),
    );
    assert!(chart.contains("d1 d2 d3 · h chart"), "{chart}");
    tmux.keys(&["h"]);
    tmux.wait_for(
        "RMS residual over the session (mm)",
        Duration::from_secs(10),
    );
    tmux.keys(&["h"]);
    tmux.wait_for("Tensions over the session (N)", Duration::from_secs(10));

    tmux.keys(&["p"]);
    tmux.wait_for("another file: type its path...", Duration::from_secs(10));
    tmux.keys(&["End"]);
    for _ in 0..8 {
        tmux.keys(&["Down"]);
    }
    tmux.keys(&["Enter"]);
    tmux.wait_for("Load a profile file", Duration::from_secs(10));
    tmux.type_text(&broken.display().to_string());
    tmux.keys(&["Enter"]);
    let refused = tmux.wait_until("the refusal", Duration::from_secs(10), |s| {
        s.contains("Load a profile file") && s.contains("broken.toml:")
    });
    assert!(refused.contains("line 1:"), "{refused}");
    tmux.keys(&["Escape"]);
    tmux.wait_for("profile unchanged", Duration::from_secs(10));
    tmux.keys(&["q"]);
    let after = tmux.wait_for("EXIT=", Duration::from_secs(15));
    assert!(after.contains("EXIT=0"), "{after}");
}
