//! A list to choose one item from (profiles, slack cables).

use super::keys::KeyHint;

/// The items with their labels, and the highlighted one.
#[derive(Debug, Clone, PartialEq)]
pub struct Picker<T> {
    pub title: String,
    pub items: Vec<(String, T)>,
    pub selected: usize,
}

impl<T> Picker<T> {
    pub fn new(title: impl Into<String>, items: Vec<(String, T)>, selected: usize) -> Picker<T> {
        let selected = selected.min(items.len().saturating_sub(1));
        Picker {
            title: title.into(),
            items,
            selected,
        }
    }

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
