//! Key hints: each component lists its own keys for the help bar and the help overlay.

/// One key and what it does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct KeyHint {
    pub key: &'static str,
    pub action: &'static str,
}

impl KeyHint {
    pub const fn new(key: &'static str, action: &'static str) -> KeyHint {
        KeyHint { key, action }
    }
}
