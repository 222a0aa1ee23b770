//! A list to choose one item from (profiles, slack cables).

use super::keys::KeyHint;

/// The items with their labels, and the highlighted one.
#[derive(Debug, Clone, PartialEq)]
pub struct Picker<T> {
    pub title: String,
    pub items: Vec<(String, T)>,
    pub selected: usize,
}

impl<T: PartialEq> Picker<T> {
    /// The picker with `current` highlighted (the first item when it is not among them).
    pub fn new(title: impl Into<String>, items: Vec<(String, T)>, current: &T) -> Picker<T> {
        let selected = items.iter().position(|(_, t)| t == current).unwrap_or(0);
        Picker {
            title: title.into(),
            items,
            selected,
        }
    }
}

impl<T> Picker<T> {
    pub fn up(&mut self) {
        self.selected = self.selected.saturating_sub(1);
    }

    pub fn down(&mut self) {
        if self.selected + 1 < self.items.len() {
            self.selected += 1;
        }
    }

    pub fn current(&self) -> Option<&T> {
        self.items.get(self.selected).map(|(_, t)| t)
    }

    pub fn labels(&self) -> impl Iterator<Item = &str> {
        self.items.iter().map(|(l, _)| l.as_str())
    }
}

pub const KEYS: &[KeyHint] = &[
    KeyHint::new("↑/↓", "choose"),
    KeyHint::new("Enter", "select"),
    KeyHint::new("Esc", "cancel"),
];
