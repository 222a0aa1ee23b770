//! A list to choose one item from (the profiles of `p`, the slack cables of `a`): its items
//! and the highlighted one, its keys and its drawing.

use super::super::keys::{BACK_TAB, DOWN, ENTER, ESC, KeyRow, KeyTable, TAB, UP, char};
use super::widgets::title;
use super::window::centered;
use crossterm::event::KeyEvent;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::text::Line;
use ratatui::widgets::{Block, Clear, List, ListItem, ListState};

/// The items with their labels, and the highlighted one.
#[derive(Debug, Clone, PartialEq)]
pub struct Picker<T> {
    /// The title of the list.
    pub title: String,
    /// The items, each with its label.
    pub items: Vec<(String, T)>,
    /// The highlighted item.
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
    /// Highlights the item above (stays at the first).
    pub fn up(&mut self) {
        self.selected = self.selected.saturating_sub(1);
    }

    /// Highlights the item below (stays at the last).
    pub fn down(&mut self) {
        if self.selected + 1 < self.items.len() {
            self.selected += 1;
        }
    }

    /// The highlighted item (None when there is none).
    pub fn current(&self) -> Option<&T> {
        self.items.get(self.selected).map(|(_, t)| t)
    }

    /// The items' labels, in order.
    pub fn labels(&self) -> impl Iterator<Item = &str> {
        self.items.iter().map(|(l, _)| l.as_str())
    }
}

/// What a key did to the picker.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PickerAction {
    /// Nothing more: the picker stays open.
    Stay,
    /// Close the picker, nothing chosen.
    Cancel,
    /// The highlighted item is chosen.
    Select,
}

/// What a key of the picker does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// The item above.
    Up,
    /// The item below.
    Down,
    /// `Enter`: choose the highlighted item.
    Select,
    /// `Esc`: close, nothing chosen.
    Cancel,
}

/// The picker's keys.
pub const KEYS: KeyTable<Command> = KeyTable {
    shown: &[
        KeyRow::new("↑/↓", "choose", &[(UP, Command::Up), (DOWN, Command::Down)]),
        KeyRow::new("Enter", "select", &[(ENTER, Command::Select)]),
        KeyRow::new("Esc", "cancel", &[(ESC, Command::Cancel)]),
    ],
    unlisted: &[
        (char('k'), Command::Up),
        (BACK_TAB, Command::Up),
        (char('j'), Command::Down),
        (TAB, Command::Down),
    ],
};

impl<T> Picker<T> {
    /// The picker's answer to `key`: what [`KEYS`] says it does.
    pub fn key(&mut self, key: KeyEvent) -> PickerAction {
        match KEYS.command(key) {
            None => {}
            Some(Command::Up) => self.up(),
            Some(Command::Down) => self.down(),
            Some(Command::Select) => return PickerAction::Select,
            Some(Command::Cancel) => return PickerAction::Cancel,
        }
        PickerAction::Stay
    }

    /// Draws the list in a window centered in `area`, the highlighted item marked.
    pub fn draw(&self, frame: &mut Frame, area: Rect) {
        let picker = self;
        let height = u16::try_from(picker.items.len())
            .unwrap_or(u16::MAX)
            .saturating_add(2);
        let rect = centered(area, 64, height.min(area.height.saturating_sub(4)));
        frame.render_widget(Clear, rect);
        let items: Vec<ListItem> = picker
            .labels()
            .map(|l| ListItem::new(l.to_string()))
            .collect();
        let block = Block::bordered()
            .title(title(&picker.title))
            .title_bottom(Line::from(" ↑/↓ choose  Enter select  Esc cancel ").right_aligned());
        let widget = List::new(items)
            .block(block)
            .highlight_symbol("> ")
            .highlight_style(Style::new().fg(Color::Black).bg(Color::Yellow));
        let mut state = ListState::default().with_selected(Some(picker.selected));
        frame.render_stateful_widget(widget, rect, &mut state);
    }
}
