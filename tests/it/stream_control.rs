//! The port's control channel (`src/stream/control.rs`): the escapes of a typed command and
//! a command to a reader that has ended.

use cablescope::stream::control::*;

#[test]
fn escapes_stand_for_their_bytes_and_come_back_as_typed() {
    assert_eq!(unescape("1\\r").unwrap(), b"1\r");
    assert_eq!(unescape("?\\r\\n").unwrap(), b"?\r\n");
    assert_eq!(unescape("a\\tb\\\\c\\x0D").unwrap(), b"a\tb\\c\r");
    assert_eq!(unescape("µ").unwrap(), "µ".as_bytes());
    assert_eq!(escaped(b"1\r\n\t\\\x01"), "1\\r\\n\\t\\\\\\x01");
    assert_eq!(escaped(&unescape("Z\\x1b\\r").unwrap()), "Z\\x1b\\r");
    assert_eq!(
        unescape("1\\q").unwrap_err().to_string(),
        "\\q is no escape: type \\r, \\n, \\t, \\\\ or \\xHH"
    );
    assert!(unescape("\\").is_err());
    assert_eq!(unescape("\\x1").unwrap_err(), EscapeError::Hex("1".into()));
    assert_eq!(
        unescape("\\xzz").unwrap_err(),
        EscapeError::Hex("zz".into())
    );
    assert_eq!(unescape("").unwrap_err(), EscapeError::Empty);
}

#[test]
fn a_command_to_an_ended_reader_says_so_in_one_line() {
    let (control, rx) = PortControl::new("/dev/ttyUSB0");
    control.send(PortCommand::Send(b"1\r".to_vec())).unwrap();
    assert_eq!(pending(&rx), [PortCommand::Send(b"1\r".to_vec())]);
    drop(rx);
    let err = control
        .send(PortCommand::Set(ModemLine::Dtr, false))
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "/dev/ttyUSB0: the port's reader has ended; nothing sent"
    );
    assert_eq!(PortCommand::Set(ModemLine::Rts, true).describe(), "RTS on");
}
