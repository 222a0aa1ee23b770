//! End to end: the real app in tmux (100x30) streaming from a pseudo-terminal (`--port PATH`)
//! sends a typed command to the device: `S`, `1\r` typed with its escape, Enter; the device
//! receives the bytes, the message line and the line monitor say what was sent; `^D` in the
//! prompt asks for DTR, which a pty refuses, in one line, the app going on.

use crate::stream_pty::pty_at;
use crate::support::TempDir;
use crate::support::tmux::Tmux;
use std::io::Read;
use std::time::{Duration, Instant};

#[test]
fn s_capital_sends_a_typed_command_to_the_device_and_a_pty_refuses_dtr_in_one_line() {
    use serialport::SerialPort;
    let dir = TempDir::new("tmux-send");
    let link = dir.path().join("device");
    let (mut master, _slave) = pty_at(&link);
    master.set_timeout(Duration::from_millis(50)).unwrap();
    let command = format!(
        "XDG_CONFIG_HOME='{}' '{}' --port '{}' --log-dir '{}'; echo \"EXIT=$?\"; sleep 120",
        dir.path().join("config").display(),
        env!("CARGO_BIN_EXE_cablescope"),
        link.display(),
        dir.path().join("logs").display()
    );
    let tmux = Tmux::start("send", dir.path(), 100, 30, &command);
    tmux.wait_for("streaming from", Duration::from_secs(20));

    tmux.keys(&["S"]);
    tmux.wait_for("Send to a port", Duration::from_secs(10));
    tmux.type_text("1\\r");
    tmux.wait_for("text  1\\r", Duration::from_secs(10));
    tmux.keys(&["Enter"]);
    let mut got = Vec::new();
    let start = Instant::now();
    let mut buf = [0u8; 64];
    while got.len() < 2 && start.elapsed() < Duration::from_secs(10) {
        if let Ok(n) = master.read(&mut buf) {
            got.extend_from_slice(&buf[..n]);
        }
    }
    assert_eq!(got, b"1\r", "what the device received");
    tmux.wait_for(": sent \"1\\r\"", Duration::from_secs(10));

    tmux.keys(&["L"]);
    let monitor = tmux.wait_for("Line monitor", Duration::from_secs(10));
    assert!(monitor.contains("device  sent \"1\\r\""), "{monitor}");
    tmux.keys(&["Escape"]);

    tmux.keys(&["S"]);
    tmux.wait_for("Send to a port", Duration::from_secs(10));
    tmux.keys(&["C-d"]);
    let screen = tmux.wait_for("cannot set DTR off", Duration::from_secs(10));
    assert!(screen.contains("DTR ?  RTS ?"), "not taken:\n{screen}");
    tmux.keys(&["Escape"]);
    tmux.wait_until("the prompt closed", Duration::from_secs(10), |s| {
        !s.contains("Send to a port")
    });
    tmux.keys(&["q"]);
    let after = tmux.wait_for("EXIT=", Duration::from_secs(10));
    assert!(after.contains("EXIT=0"), "{after}");
}
