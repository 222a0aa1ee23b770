//! Commands to a streaming port through real pseudo-terminals: text the operator sends reaches
//! the device through the thread that owns the port (between two reads, the readings going
//! on), a gauge's command reaches that gauge only, and DTR/RTS on a pty (which has no modem
//! lines) or a port not open are refused in one line each, as source events.

use crate::stream_pty::pty_at;
use crate::support::TempDir;
use cablescope::model::{ChannelKind, Profile};
use cablescope::stream::control::{CommandError, ModemLine, PortCommand};
use cablescope::stream::formats::DeviceFormat;
use cablescope::stream::gauges::{PortDefaults, gauge_ports, spawn_gauges};
use cablescope::stream::protocol::LineLayout;
use cablescope::stream::serial::{Buffered, Framing, Link, spawn_serial_as};
use cablescope::stream::{SourceEvent, SourceHandle};
use std::io::{Read, Write};
use std::time::{Duration, Instant};

const TIMEOUT: Duration = Duration::from_secs(10);

/// The next event `pick` takes, within [`TIMEOUT`] (others skipped).
fn next_of<T>(handle: &SourceHandle, pick: impl Fn(SourceEvent) -> Option<T>) -> T {
    let start = Instant::now();
    while start.elapsed() < TIMEOUT {
        if let Ok(e) = handle.events().recv_timeout(Duration::from_millis(50))
            && let Some(t) = pick(e)
        {
            return t;
        }
    }
    panic!("no such event within {TIMEOUT:?}");
}

fn outcome(handle: &SourceHandle) -> (usize, PortCommand, Result<(), CommandError>) {
    next_of(handle, |e| match e {
        SourceEvent::Command {
            port,
            command,
            outcome,
            ..
        } => Some((port, command, outcome)),
        _ => None,
    })
}

/// What the device end `master` receives within [`TIMEOUT`], until it has `n` bytes.
fn received(master: &mut serialport::TTYPort, n: usize) -> Vec<u8> {
    received_within(master, n, TIMEOUT)
}

/// What `master` receives within `wait`, until it has `n` bytes.
fn received_within(master: &mut serialport::TTYPort, n: usize, wait: Duration) -> Vec<u8> {
    use serialport::SerialPort;
    master.set_timeout(Duration::from_millis(50)).unwrap();
    let mut got = Vec::new();
    let start = Instant::now();
    let mut buf = [0u8; 64];
    while got.len() < n && start.elapsed() < wait {
        if let Ok(k) = master.read(&mut buf) {
            got.extend_from_slice(&buf[..k]);
        }
    }
    got
}

fn link_of(baud: u32) -> Link {
    Link {
        baud,
        framing: Framing::EIGHT_N_ONE,
        buffered: Buffered::Keep,
        poll: None,
    }
}

#[test]
fn a_command_reaches_the_device_and_a_pty_refuses_dtr_and_rts_in_one_line() {
    let dir = TempDir::new("port-commands");
    let link = dir.path().join("device");
    let (mut master, _slave) = pty_at(&link);
    let layout = LineLayout::of(&[ChannelKind::Sensing(0), ChannelKind::Sensing(1)]);
    let handle = spawn_serial_as(
        link.to_str().unwrap(),
        link_of(115_200),
        layout,
        DeviceFormat::Csv,
    )
    .unwrap();
    next_of(&handle, |e| {
        matches!(e, SourceEvent::Connected(_)).then_some(())
    });
    assert_eq!(handle.controls().len(), 1);

    handle
        .command(0, PortCommand::Send(b"1\r".to_vec()))
        .unwrap();
    let (port, command, result) = outcome(&handle);
    assert_eq!((port, &command), (0, &PortCommand::Send(b"1\r".to_vec())));
    assert_eq!(result, Ok(()));
    assert_eq!(received(&mut master, 2), b"1\r");

    // The readings go on around the commands.
    master.write_all(b"0.5,0.25\n").unwrap();
    let values = next_of(&handle, |e| match e {
        SourceEvent::Sample { sample, .. } => Some(sample.values),
        _ => None,
    });
    assert_eq!(values, [0.5, 0.25]);

    // A pseudo-terminal has no modem lines: each toggle is refused, in one line.
    for line in [ModemLine::Dtr, ModemLine::Rts] {
        handle.command(0, PortCommand::Set(line, false)).unwrap();
        let (_, _, result) = outcome(&handle);
        let message = result.unwrap_err().to_string();
        assert!(
            message.starts_with(&format!(
                "{}: cannot set {} off (",
                link.display(),
                line.name()
            )),
            "{message}"
        );
        assert!(
            message.ends_with("a pseudo-terminal and some adapters have no modem lines"),
            "{message}"
        );
        assert!(!message.contains('\n'), "{message}");
    }
    assert!(matches!(
        handle.command(3, PortCommand::Send(b"x".to_vec())),
        Err(CommandError::NoPort(3))
    ));
    handle.join();
}

#[test]
fn a_command_to_a_port_not_open_is_refused_and_one_to_a_gauge_reaches_that_gauge_only() {
    let dir = TempDir::new("port-commands-gauges");
    let links: Vec<_> = (1..=3).map(|j| dir.path().join(format!("g{j}"))).collect();
    // d3's device is not plugged in yet.
    let mut ptys: Vec<_> = links[..2].iter().map(|l| pty_at(l)).collect();
    let profile = Profile::builtin("single-3").unwrap();
    let specs: Vec<String> = links
        .iter()
        .enumerate()
        .map(|(j, l)| format!("d{}={},format=mitutoyo", j + 1, l.display()))
        .collect();
    let ports = gauge_ports(&specs, &profile, PortDefaults::default()).unwrap();
    let handle = spawn_gauges(ports, Duration::from_millis(100)).unwrap();
    let paths: Vec<&str> = handle.controls().iter().map(|c| c.path.as_str()).collect();
    let expected: Vec<&str> = links.iter().map(|l| l.to_str().unwrap()).collect();
    assert_eq!(paths, expected, "in the profile's channel order");
    next_of(&handle, |e| match e {
        SourceEvent::Disconnected(why) if why.starts_with("d3") => Some(()),
        _ => None,
    });

    handle
        .command(1, PortCommand::Send(b"1\r".to_vec()))
        .unwrap();
    let (port, _, result) = outcome(&handle);
    assert_eq!((port, result), (1, Ok(())));
    assert_eq!(received(&mut ptys[1].0, 2), b"1\r");
    let other = received_within(&mut ptys[0].0, 1, Duration::from_millis(500));
    assert!(other.is_empty(), "d1 got {other:?}");

    handle
        .command(2, PortCommand::Send(b"1\r".to_vec()))
        .unwrap();
    let start = Instant::now();
    let (port, _, result) = outcome(&handle);
    assert!(
        start.elapsed() < Duration::from_secs(2),
        "refused while it retries"
    );
    assert_eq!(port, 2);
    assert_eq!(
        result.unwrap_err().to_string(),
        format!(
            "{} is not open now (unplugged or not found; retried every second): sent \"1\\r\" not done",
            links[2].display()
        )
    );
    handle.join();
}
