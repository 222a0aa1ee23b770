//! The calibration's setup (`k`): which parameters to fit to the session's rows with known
//! tensions, checked off one by one (none: the model error alone): the picker's state, its
//! keys and its drawing.

use super::super::keys::{DOWN, ENTER, ESC, KeyRow, KeyTable, TAB, UP, char};
use super::widgets::title;
use super::window::centered;
use crate::estimate::calibrate::FitItem;
use crate::tui::message::count;
use crossterm::event::KeyEvent;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Stylize};
use ratatui::text::Line;
use ratatui::widgets::{Block, Clear, Paragraph};

/// The picker of `k` before a calibration: the parameters the profile can fit, checked off.
#[derive(Debug, Clone, PartialEq)]
pub struct FitPicker {
    /// What the profile can fit, in the order of [`FitItem::ALL`] (the encoders', load
    /// cells' and tracker's parameters only when it has them).
    pub items: Vec<FitItem>,
    /// The highlighted line of `items`.
    pub selected: usize,
    /// What is checked.
    pub chosen: Vec<FitItem>,
    /// Rows with every applied tension and their readings, for the header.
    pub rows: usize,
    /// The readings of those rows (rows times channels).
    pub readings: usize,
}

/// What a key did to the picker.
#[derive(Debug, Clone, PartialEq)]
pub enum FitPickerAction {
    /// Nothing more: the picker stays open.
    Stay,
    /// Close the picker, nothing calibrated.
    Cancel,
    /// Calibrate with these parameters.
    Start(Vec<FitItem>),
}

impl FitPicker {
    /// The picker of what `profile` can fit, with `chosen` checked (the last calibration's,
    /// or the command line's default) for `rows` rows of `readings` readings.
    pub fn new(
        profile: &crate::model::Profile,
        chosen: &[FitItem],
        rows: usize,
        readings: usize,
    ) -> FitPicker {
        let items: Vec<FitItem> = FitItem::ALL
            .into_iter()
            .filter(|i| i.applies_to(profile))
            .collect();
        FitPicker {
            chosen: chosen
                .iter()
                .copied()
                .filter(|c| items.contains(c))
                .collect(),
            items,
            selected: 0,
            rows,
            readings,
        }
    }

    /// Checks or unchecks `item`; mu and mu-per-segment exclude each other.
    fn toggle(&mut self, item: FitItem) {
        if let Some(k) = self.chosen.iter().position(|c| *c == item) {
            self.chosen.remove(k);
            return;
        }
        let other = match item {
            FitItem::Mu => Some(FitItem::MuPerSegment),
            FitItem::MuPerSegment => Some(FitItem::Mu),
            _ => None,
        };
        self.chosen.retain(|c| Some(*c) != other);
        // In the order of FitItem::ALL, as the command line lists them.
        self.chosen.push(item);
        self.chosen
            .sort_by_key(|c| FitItem::ALL.iter().position(|a| a == c));
    }

    /// The picker's answer to `key`: what [`KEYS`] says it does.
    pub fn key(&mut self, key: KeyEvent) -> FitPickerAction {
        let n = self.items.len().max(1);
        match KEYS.command(key) {
            None => {}
            Some(Command::Cancel) => return FitPickerAction::Cancel,
            Some(Command::Start) => return FitPickerAction::Start(self.chosen.clone()),
            Some(Command::Up) => self.selected = (self.selected + n - 1) % n,
            Some(Command::Down) => self.selected = (self.selected + 1) % n,
            Some(Command::Toggle) => {
                if let Some(&item) = self.items.get(self.selected) {
                    self.toggle(item);
                }
            }
        }
        FitPickerAction::Stay
    }

    /// `[x] mu` per parameter, the highlighted one first marked by the overlay.
    pub fn lines(&self) -> Vec<String> {
        self.items
            .iter()
            .map(|item| {
                let mark = if self.chosen.contains(item) { 'x' } else { ' ' };
                format!("[{mark}] {}", describe(*item))
            })
            .collect()
    }
}

/// A parameter as the operator reads it.
fn describe(item: FitItem) -> &'static str {
    match item {
        FitItem::Mu => "mu: one friction coefficient",
        FitItem::MuPerSegment => "mu-per-segment: a friction coefficient per segment",
        FitItem::Stiffness => "stiffness: a scale of E and G",
        FitItem::GravityRoll => "gravity-roll: the robot's roll about the base axis",
        FitItem::Offsets => "offsets: each sensing reading's zero",
        FitItem::Gains => "gains: each sensing reading's scale",
        FitItem::EncoderGains => "encoder-gains: each motor encoder's scale",
        FitItem::EncoderOffsets => "encoder-offsets: each motor encoder's zero",
        FitItem::Stretch => "stretch: each encoder cable's stretch (mm/N)",
        FitItem::LoadCellGains => "load-cell-gains: each load cell's scale",
        FitItem::LoadCellOffsets => "load-cell-offsets: each load cell's zero",
        FitItem::TrackerTranslation => "tracker-translation: the tracker's origin",
    }
}

/// What a key of the picker does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// The line above.
    Up,
    /// The line below.
    Down,
    /// Fit the highlighted parameter, or not.
    Toggle,
    /// `Enter`: calibrate with the checked parameters.
    Start,
    /// `Esc`: close, nothing calibrated.
    Cancel,
}

/// The picker's keys.
pub const KEYS: KeyTable<Command> = KeyTable {
    shown: &[
        KeyRow::new("↑/↓", "choose", &[(UP, Command::Up), (DOWN, Command::Down)]),
        KeyRow::new("space", "fit or not", &[(char(' '), Command::Toggle)]),
        KeyRow::new("Enter", "calibrate", &[(ENTER, Command::Start)]),
        KeyRow::new("Esc", "cancel", &[(ESC, Command::Cancel)]),
    ],
    unlisted: &[(TAB, Command::Down), (char('x'), Command::Toggle)],
};

impl FitPicker {
    /// `k` first: which parameters to fit, checked off.
    pub fn draw(&self, frame: &mut Frame, area: Rect) {
        let picker = self;
        // Two borders, the items, a blank line and the note, with room around them.
        let height = u16::try_from(self.items.len() + 8).unwrap_or(u16::MAX);
        let rect = centered(area, 68, height);
        frame.render_widget(Clear, rect);
        let block = Block::bordered()
            .title(title(&format!(
                "Calibrate from {} ({})",
                count(picker.rows, "row"),
                count(picker.readings, "reading")
            )))
            .title_bottom(Line::from(" space fit  Enter calibrate  Esc cancel ").right_aligned());
        let mut lines: Vec<Line> = picker
            .lines()
            .into_iter()
            .enumerate()
            .map(|(i, l)| {
                if i == picker.selected {
                    Line::from(format!("> {l}"))
                        .fg(Color::Black)
                        .bg(Color::Yellow)
                } else {
                    Line::from(format!("  {l}"))
                }
            })
            .collect();
        lines.push(Line::from(""));
        lines.push(
            Line::from(if picker.chosen.is_empty() {
                "nothing checked: the model error alone"
            } else {
                "and the model error the parameters leave"
            })
            .fg(Color::Gray),
        );
        frame.render_widget(Paragraph::new(lines).block(block), rect);
    }
}
