//! Key tables: each component lists the keys it takes, each with the command it stands for,
//! and how the help shows them. A component's `key()` looks the key up in its table and does
//! what the command says; a key its table does not have does nothing. The help bar and the
//! help overlay are drawn from the same tables, so what they show is what the keys do (the
//! test in `tests/it/tui_key_tables.rs` walks every table and every key:
//! `cargo test --test it -- tui_key_tables`).

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// One key and what it does, as the help bar and the help overlay show it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct KeyHint {
    /// The key as the help names it: `z/Z`, `Enter`.
    pub key: &'static str,
    /// What it does: `estimate`.
    pub action: &'static str,
}

impl KeyHint {
    /// The hint `key`: `action`.
    pub const fn new(key: &'static str, action: &'static str) -> KeyHint {
        KeyHint { key, action }
    }
}

/// Which key presses a table entry takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Key {
    /// This key, with any modifiers (Shift for a capital, Alt for Esc and the key typed fast).
    Code(KeyCode),
    /// Ctrl and this character.
    Ctrl(char),
    /// Any character with Alt alone: Esc and a key typed fast arrive so.
    Alt,
    /// Any character without Ctrl or Alt (what a field is typed with).
    Plain,
    /// Any printable character without Ctrl (what a prompt's text is typed with).
    Text,
}

impl Key {
    /// Whether this entry takes the key press `key`.
    pub fn matches(self, key: KeyEvent) -> bool {
        let ctrl = key.modifiers.contains(KeyModifiers::CONTROL);
        let alt = key.modifiers.contains(KeyModifiers::ALT);
        match (self, key.code) {
            (Key::Code(code), pressed) => code == pressed,
            (Key::Ctrl(c), KeyCode::Char(pressed)) => ctrl && c == pressed,
            (Key::Alt, KeyCode::Char(_)) => key.modifiers == KeyModifiers::ALT,
            (Key::Plain, KeyCode::Char(_)) => !ctrl && !alt,
            (Key::Text, KeyCode::Char(c)) => !ctrl && !c.is_control(),
            _ => false,
        }
    }

    /// A key press this entry takes (a digit for the typing entries, Alt+v for [`Key::Alt`]).
    pub fn example(self) -> KeyEvent {
        match self {
            Key::Code(code) => KeyEvent::new(code, KeyModifiers::NONE),
            Key::Ctrl(c) => KeyEvent::new(KeyCode::Char(c), KeyModifiers::CONTROL),
            Key::Alt => KeyEvent::new(KeyCode::Char('v'), KeyModifiers::ALT),
            Key::Plain | Key::Text => KeyEvent::new(KeyCode::Char('5'), KeyModifiers::NONE),
        }
    }
}

/// A character key, with any modifiers.
pub const fn char(c: char) -> Key {
    Key::Code(KeyCode::Char(c))
}

/// Enter.
pub const ENTER: Key = Key::Code(KeyCode::Enter);
/// Esc.
pub const ESC: Key = Key::Code(KeyCode::Esc);
/// Tab.
pub const TAB: Key = Key::Code(KeyCode::Tab);
/// Shift+Tab.
pub const BACK_TAB: Key = Key::Code(KeyCode::BackTab);
/// Backspace.
pub const BACKSPACE: Key = Key::Code(KeyCode::Backspace);
/// The up arrow.
pub const UP: Key = Key::Code(KeyCode::Up);
/// The down arrow.
pub const DOWN: Key = Key::Code(KeyCode::Down);
/// The left arrow.
pub const LEFT: Key = Key::Code(KeyCode::Left);
/// The right arrow.
pub const RIGHT: Key = Key::Code(KeyCode::Right);
/// Page Up.
pub const PAGE_UP: Key = Key::Code(KeyCode::PageUp);
/// Page Down.
pub const PAGE_DOWN: Key = Key::Code(KeyCode::PageDown);

/// `key` without its modifiers: the key of an Alt+key that was Esc and the key typed fast.
pub fn plain(key: KeyEvent) -> KeyEvent {
    KeyEvent::new(key.code, KeyModifiers::NONE)
}

/// An entry the help shows: its keys as it names them (`z/Z`), what they do, and every key
/// press it stands for with the command of each.
#[derive(Debug)]
pub struct KeyRow<C: 'static> {
    /// The keys as the help names them: `z/Z`.
    pub key: &'static str,
    /// What they do.
    pub action: &'static str,
    /// Every key press the entry takes, with its command.
    pub keys: &'static [(Key, C)],
}

impl<C> KeyRow<C> {
    /// The entry `key`: `action`, taking `keys`.
    pub const fn new(key: &'static str, action: &'static str, keys: &'static [(Key, C)]) -> Self {
        KeyRow { key, action, keys }
    }

    /// What the help shows of the entry.
    pub fn hint(&self) -> KeyHint {
        KeyHint::new(self.key, self.action)
    }
}

/// A component's keys: the entries the help shows, in its order, and the keys it takes that
/// the help does not name (aliases such as `k`/`j` for the arrows, Alt+key), looked up first.
#[derive(Debug)]
pub struct KeyTable<C: 'static> {
    /// The entries the help shows, in its order.
    pub shown: &'static [KeyRow<C>],
    /// The keys the help does not name, looked up first.
    pub unlisted: &'static [(Key, C)],
}

impl<C: Copy> KeyTable<C> {
    /// The command `key` stands for (None: the table does not take it, nothing happens).
    pub fn command(&self, key: KeyEvent) -> Option<C> {
        self.keys().find(|(k, _)| k.matches(key)).map(|(_, c)| c)
    }

    /// Every key the table takes with its command, in the order they are looked up.
    pub fn keys(&self) -> impl Iterator<Item = (Key, C)> + '_ {
        self.unlisted
            .iter()
            .chain(self.shown.iter().flat_map(|row| row.keys))
            .copied()
    }

    /// What the help shows.
    pub fn hints(&self) -> impl Iterator<Item = KeyHint> + '_ {
        self.shown.iter().map(KeyRow::hint)
    }
}
