//! The keys outside the fields and of the small overlays, for the help bar and the help
//! overlay (each component lists its own keys; these are the app's).

use super::keys::KeyHint;

/// The keys outside the fields (the help bar always shows the last one).
pub const COMMAND_KEYS: &[KeyHint] = &[
    KeyHint::new("Enter", "estimate"),
    KeyHint::new("Tab/i", "fields"),
    KeyHint::new("p", "profile"),
    KeyHint::new("a", "slack"),
    KeyHint::new("d", "driven cables"),
    KeyHint::new("n", "noise + model error"),
    KeyHint::new("v", "view auto/x-z/y-z/top"),
    KeyHint::new("b", "braille/ASCII"),
    KeyHint::new("c", "history cable"),
    KeyHint::new("t", "next tab"),
    KeyHint::new("l", "new log"),
    KeyHint::new("e", "export"),
    KeyHint::new("P", "summary figure"),
    KeyHint::new("k", "calibrate"),
    KeyHint::new("s", "serial port"),
    KeyHint::new("z/Z", "tare unloaded/straight"),
    KeyHint::new("T", "clear tare"),
    KeyHint::new("w", "bad lines"),
    KeyHint::new("space", "pause display"),
    KeyHint::new("x", "stop stream"),
    KeyHint::new("m", "messages"),
    KeyHint::new("r", "results"),
    KeyHint::new("q", "quit"),
    KeyHint::new("?", "help"),
];

/// The keys of a replay, shown first in the help bar and the help overlay while one runs
/// (`space` then pauses the replay, not the display).
pub const REPLAY_KEYS: &[KeyHint] = &[
    KeyHint::new("space", "pause replay"),
    KeyHint::new(".", "step"),
    KeyHint::new(",", "step back"),
    KeyHint::new("[/]", "seek 10 %"),
];

/// The keys of the message log.
pub const MESSAGE_KEYS: &[KeyHint] = &[
    KeyHint::new("↑/↓", "scroll"),
    KeyHint::new("m/Esc", "close"),
];

/// The keys of the help overlay.
pub const HELP_KEYS: &[KeyHint] = &[KeyHint::new("q", "quit"), KeyHint::new("?/Esc", "close")];
