//! The keys outside the fields and of the small overlays, for the help bar and the help
//! overlay (each component lists its own keys; these are the app's).

use super::keys::KeyHint;

/// The keys outside the fields (the help bar always shows the last one).
pub const COMMAND_KEYS: &[KeyHint] = &[
    KeyHint::new("Enter", "estimate"),
    KeyHint::new("Tab/i", "fields"),
    KeyHint::new("p", "profile"),
    KeyHint::new("a", "slack"),
    KeyHint::new("n", "noise mm"),
    KeyHint::new("v", "view auto/x-z/y-z/top"),
    KeyHint::new("b", "braille/ASCII"),
    KeyHint::new("t", "next tab"),
    KeyHint::new("l", "new log"),
    KeyHint::new("e", "export"),
    KeyHint::new("P", "summary figure"),
    KeyHint::new("k", "calibrate"),
    KeyHint::new("s", "serial port"),
    KeyHint::new("z/Z", "tare unloaded/straight"),
    KeyHint::new("w", "bad lines"),
    KeyHint::new("space", "pause display"),
    KeyHint::new("space", PAUSE_REPLAY),
    KeyHint::new("./,", "step a row (replay)"),
    KeyHint::new("[/]", "seek 10 % (replay)"),
    KeyHint::new("x", "stop stream"),
    KeyHint::new("m", "messages"),
    KeyHint::new("r", "results"),
    KeyHint::new("q", "quit"),
    KeyHint::new("?", "help"),
];

/// What `space` does in a replay (the help bar shows it only then).
pub const PAUSE_REPLAY: &str = "pause replay";

/// The keys of the message log.
pub const MESSAGE_KEYS: &[KeyHint] = &[
    KeyHint::new("↑/↓", "scroll"),
    KeyHint::new("m/Esc", "close"),
];

/// The keys of the help overlay.
pub const HELP_KEYS: &[KeyHint] = &[KeyHint::new("q", "quit"), KeyHint::new("?/Esc", "close")];
