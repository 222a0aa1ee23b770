//! The serial-port prompt (`s`): the ports the system lists and the `/dev/serial/by-id/`
//! links, a path that can be typed (a pty from `cablescope fake-device`, a link; one that does
//! not exist is taken only on a second Enter), and the baud rate: the prompt's state, its keys
//! and its drawing. A gauge per channel is typed on the path line as `stream --port` takes
//! it, the ports separated by spaces: `d1=/dev/ttyUSB0,format=mitutoyo d2=/dev/ttyUSB1`.

use super::super::keys::{BACK_TAB, BACKSPACE, DOWN, ENTER, ESC, TAB, UP};
use super::super::keys::{Key, KeyRow, KeyTable, plain};
use super::super::live::LiveSpec;
use super::widgets::title;
use super::window::{centered, list_line, path_tail};
use crate::model::Profile;
use crate::stream::SourceSpec;
use crate::stream::serial::DEFAULT_BAUD;
use crate::stream::settings::{RememberedPort, Settings};
use crate::stream::spec::PortOptions;
use crate::tui::error::Refused;
use crossterm::event::{KeyCode, KeyEvent};
use ratatui::Frame;
use ratatui::layout::{Position, Rect};
use ratatui::style::{Color, Style, Stylize};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Clear, Paragraph};

/// Which line of the prompt takes the typing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PortField {
    /// The port's path.
    Path,
    /// The baud rate.
    Baud,
}

/// The serial-port prompt (`s`): the ports found, the path and baud rate typed.
#[derive(Debug, Clone, PartialEq)]
pub struct PortPrompt {
    /// The ports `serialport::available_ports()` found.
    pub ports: Vec<String>,
    /// Why the ports could not be listed, if they could not.
    pub list_error: Option<String>,
    /// The highlighted port (None: a typed path).
    pub selected: Option<usize>,
    /// The port's path typed (or the highlighted port's).
    pub path: String,
    /// The baud rate typed.
    pub baud: String,
    /// The line that takes the typing.
    pub field: PortField,
    /// Why the last Enter was refused.
    pub error: Option<String>,
    /// The path is the pre-filled one: the first character typed replaces it.
    pub fresh: bool,
    /// A path that does not exist yet, confirmed by a second Enter (a link that will appear).
    pub confirmed_missing: Option<String>,
    /// Whether the baud rate was typed: with a gauge per channel, a port without its own
    /// `baud=` then takes it (else the app's `--baud`, else its format's own).
    pub baud_typed: bool,
    /// How the ports are opened unless the path line says otherwise: the app's `--format`,
    /// `--baud`, `--data-bits`, `--parity`, `--stop-bits`, `--poll`, `--max-skew-ms`.
    pub options: PortOptions,
}

/// What a key did to the prompt.
#[derive(Debug, Clone, PartialEq)]
pub enum PortAction {
    /// Nothing more: the prompt stays open.
    Stay,
    /// Close the prompt, nothing changed.
    Cancel,
    /// Stream from this port.
    Connect(LiveSpec),
    /// Closed by Esc typed fast with the next key: the prompt is closed, then the key.
    CloseThen(KeyEvent),
}

impl PortPrompt {
    /// The prompt with the system's ports, starting at `path` (the port in use) or the first
    /// port listed.
    pub fn new(path: Option<&str>, baud: u32) -> PortPrompt {
        let (ports, list_error) = system_ports();
        PortPrompt::with_ports(ports, list_error, path, baud)
    }

    /// Ctrl-R: lists the system's ports again (a device plugged in since), keeping the path.
    pub fn rescan(&mut self) {
        let (ports, list_error) = system_ports();
        self.selected = ports.iter().position(|p| *p == self.path);
        self.ports = ports;
        self.list_error = list_error;
    }

    /// The prompt with the ports `ports` (and why they could not be listed), starting at
    /// `path` or the first port.
    pub fn with_ports(
        ports: Vec<String>,
        list_error: Option<String>,
        path: Option<&str>,
        baud: u32,
    ) -> PortPrompt {
        let path = path
            .map(str::to_string)
            .or_else(|| ports.first().cloned())
            .unwrap_or_default();
        PortPrompt {
            options: PortOptions::default(),
            fresh: false,
            confirmed_missing: None,
            baud_typed: false,
            selected: ports.iter().position(|p| *p == path),
            ports,
            list_error,
            path,
            baud: baud.to_string(),
            field: PortField::Path,
            error: None,
        }
        .with_fresh_path()
    }

    /// The prompt opening the ports as `options` say, unless the path line says otherwise.
    pub fn with_options(mut self, options: PortOptions) -> PortPrompt {
        self.options = options;
        self
    }

    fn with_fresh_path(mut self) -> PortPrompt {
        self.fresh = !self.path.is_empty();
        self
    }

    fn select(&mut self, k: usize) {
        if let Some(p) = self.ports.get(k) {
            self.selected = Some(k);
            self.path = p.clone();
            self.fresh = true;
        }
    }

    /// The prompt's answer to `key`: what [`KEYS`] says it does (a gauge per channel is of
    /// `profile`'s channels). The first character typed replaces the path filled in; any other
    /// key of the prompt but Enter and Esc keeps it.
    pub fn key(&mut self, key: KeyEvent, profile: &Profile) -> PortAction {
        let Some(command) = KEYS.command(key) else {
            return PortAction::Stay;
        };
        if self.fresh && self.field == PortField::Path && command == Command::Type {
            self.path.clear();
        }
        if !matches!(command, Command::Connect | Command::Cancel) {
            self.fresh = false;
        }
        if self.field == PortField::Baud
            && matches!(command, Command::Type | Command::Delete | Command::Clear)
        {
            self.baud_typed = true;
        }
        let text = match self.field {
            PortField::Path => &mut self.path,
            PortField::Baud => &mut self.baud,
        };
        match command {
            Command::CloseThen => return PortAction::CloseThen(plain(key)),
            Command::Cancel => return PortAction::Cancel,
            Command::Connect => match self.spec(profile) {
                Ok(spec) => return PortAction::Connect(spec),
                Err(e) => {
                    if let Refused::Missing(_, text) = &e {
                        self.confirmed_missing = Some(text.clone());
                    }
                    self.error = Some(e.to_string());
                }
            },
            Command::Rescan => self.rescan(),
            Command::Switch => {
                self.field = match self.field {
                    PortField::Path => PortField::Baud,
                    PortField::Baud => PortField::Path,
                }
            }
            Command::Up => self.select(self.selected.map_or(0, |k| k.saturating_sub(1))),
            Command::Down => self.select(self.selected.map_or(0, |k| k + 1)),
            Command::Delete => {
                text.pop();
                if self.field == PortField::Path {
                    self.selected = None;
                }
            }
            Command::Clear => text.clear(),
            Command::Type => {
                if let KeyCode::Char(c) = key.code {
                    text.push(c);
                }
                if self.field == PortField::Path {
                    self.selected = None;
                }
            }
            Command::Keep => {}
        }
        PortAction::Stay
    }

    /// The serial source the prompt describes: one port of every channel, or a gauge per
    /// channel of `profile` (`d1=PATH[,format=F][,baud=N]... d2=PATH ...`, as `stream --port`
    /// takes them).
    pub fn spec(&self, profile: &Profile) -> Result<LiveSpec, Refused> {
        let words: Vec<&str> = self.path.split_whitespace().collect();
        if words.is_empty() {
            return Err(Refused::NoPath);
        }
        let baud = self.baud.trim();
        let baud = match baud.parse::<u32>() {
            Ok(b) if b > 0 => Some(b),
            _ if baud.is_empty() && self.gauges() => None,
            _ => return Err(Refused::Baud(self.baud.clone())),
        };
        // A gauge per channel takes the baud line only when it was typed (a port's own
        // `baud=` before it); one port of every channel always.
        let baud = match self.gauges() {
            true => baud.filter(|_| self.baud_typed),
            false => baud.or(Some(DEFAULT_BAUD)),
        };
        let mut options = self.options;
        options.defaults.baud = baud.or(options.defaults.baud);
        let specs: Vec<String> = match self.gauges() {
            true => words.iter().map(|w| w.to_string()).collect(),
            false => vec![words[0].to_string()],
        };
        let source = options
            .source(&specs, profile)
            .map_err(|e| Refused::Ports(e.to_string()))?;
        let paths: Vec<String> = match &source {
            SourceSpec::Gauges { ports, .. } => ports.iter().map(|p| p.path.clone()).collect(),
            other => vec![other.label()],
        };
        let text = words.join(" ");
        if let Some(missing) = paths.iter().find(|p| !std::path::Path::new(p).exists())
            && self.confirmed_missing.as_deref() != Some(text.as_str())
        {
            return Err(Refused::Missing(missing.clone(), text));
        }
        Ok(LiveSpec::of_source(source))
    }

    /// Whether the path line holds a gauge per channel (`d1=PATH`, or several words).
    fn gauges(&self) -> bool {
        self.path.contains('=') || self.path.split_whitespace().nth(1).is_some()
    }
}

/// The path line and baud rate of the prompt for `settings`' ports: a port of every
/// channel's path and baud, or every gauge as `--port` takes it (`d1=PATH,format=...`), the
/// gauges separated by spaces (None: no port).
pub fn prompt_text(settings: &Settings) -> (Option<String>, u32) {
    let text = settings
        .ports
        .iter()
        .map(RememberedPort::port_spec)
        .collect::<Vec<_>>()
        .join(" ");
    let baud = match settings.ports.as_slice() {
        [one] if one.channel.is_none() => one.baud,
        _ => DEFAULT_BAUD,
    };
    ((!text.is_empty()).then_some(text), baud)
}

/// The ports `serialport` lists, then the `/dev/serial/by-id/` links (the names that stay
/// the same when a device is plugged in again), sorted, each once.
fn system_ports() -> (Vec<String>, Option<String>) {
    let (mut ports, error): (Vec<String>, _) = match serialport::available_ports() {
        Ok(list) => (list.into_iter().map(|p| p.port_name).collect(), None),
        Err(e) => (Vec::new(), Some(e.to_string())),
    };
    if let Ok(dir) = std::fs::read_dir("/dev/serial/by-id") {
        let mut links: Vec<String> = dir
            .filter_map(|e| e.ok().map(|e| e.path().display().to_string()))
            .collect();
        links.sort();
        ports.extend(links);
    }
    let mut seen = std::collections::HashSet::new();
    ports.retain(|p| seen.insert(p.clone()));
    (ports, error)
}

/// What a key of the prompt does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// `Ctrl+R`: list the system's ports again.
    Rescan,
    /// The port above.
    Up,
    /// The port below.
    Down,
    /// A character into the line in focus.
    Type,
    /// `Backspace`: delete the last character.
    Delete,
    /// `Ctrl+U`: clear the line.
    Clear,
    /// Between the path and the baud rate.
    Switch,
    /// `Enter`: connect.
    Connect,
    /// `Esc`: close, nothing changed.
    Cancel,
    /// A key that only keeps the path filled in (the next character typed goes after it).
    Keep,
    /// Esc and a key typed fast (Alt+key): close, then the key.
    CloseThen,
}

/// The prompt's keys.
pub const KEYS: KeyTable<Command> = KeyTable {
    shown: &[
        KeyRow::new("^R", "rescan", &[(Key::Ctrl('r'), Command::Rescan)]),
        KeyRow::new("↑/↓", "ports", &[(UP, Command::Up), (DOWN, Command::Down)]),
        KeyRow::new("type", "path", &[(Key::Text, Command::Type)]),
        KeyRow::new("Tab", "path/baud", &[(TAB, Command::Switch)]),
        KeyRow::new("Enter", "connect", &[(ENTER, Command::Connect)]),
        KeyRow::new("Esc", "cancel", &[(ESC, Command::Cancel)]),
    ],
    unlisted: &[
        (Key::Alt, Command::CloseThen),
        (BACK_TAB, Command::Switch),
        (BACKSPACE, Command::Delete),
        (Key::Ctrl('u'), Command::Clear),
        (Key::Code(KeyCode::Left), Command::Keep),
        (Key::Code(KeyCode::Right), Command::Keep),
        (Key::Code(KeyCode::Home), Command::Keep),
        (Key::Code(KeyCode::End), Command::Keep),
    ],
};

impl PortPrompt {
    /// `s`: the listed ports, the path and the baud rate.
    pub fn draw(&self, frame: &mut Frame, area: Rect) {
        let prompt = self;
        let listed = u16::try_from(prompt.ports.len().clamp(1, 8)).unwrap_or(8);
        let rect = centered(area, 64, listed + 8);
        frame.render_widget(Clear, rect);
        let block = Block::bordered().title(title("Serial port")).title_bottom(
            Line::from(" ↑/↓ port  Tab path/baud  Enter connect  Esc cancel ").right_aligned(),
        );
        let inner = block.inner(rect);
        let mut lines: Vec<Line> = Vec::new();
        if prompt.ports.is_empty() {
            let why = prompt
                .list_error
                .as_deref()
                .map_or_else(String::new, |e| format!(" ({e})"));
            lines.push(
                Line::from(format!("no serial ports found{why}: type a path")).fg(Color::Gray),
            );
        }
        let first = prompt
            .selected
            .unwrap_or(0)
            .saturating_sub(usize::from(listed) - 1);
        for (k, port) in prompt
            .ports
            .iter()
            .enumerate()
            .skip(first)
            .take(usize::from(listed))
        {
            lines.push(list_line(port, prompt.selected == Some(k)));
        }
        lines.push(Line::from(""));
        let field = |label: &'static str, text: &str, on: bool| {
            let style = if on {
                Style::new().underlined().bold()
            } else {
                Style::new()
            };
            Line::from(vec![
                Span::raw(label),
                Span::styled(text.to_string(), style),
            ])
        };
        let path = path_tail(&prompt.path, inner.width);
        lines.push(field("path  ", &path, prompt.field == PortField::Path));
        lines.push(field(
            "baud  ",
            &prompt.baud,
            prompt.field == PortField::Baud,
        ));
        let cursor_row = lines.len() - 2;
        match &prompt.error {
            Some(e) => lines.push(Line::from(e.clone()).fg(Color::Red)),
            None => lines.push(
                Line::from("a gauge per channel: d1=PATH d2=PATH ... (,format=F,baud=N)")
                    .fg(Color::DarkGray),
            ),
        }
        let (text, row) = match prompt.field {
            PortField::Path => (&path, cursor_row),
            PortField::Baud => (&prompt.baud, cursor_row + 1),
        };
        frame.render_widget(Paragraph::new(lines).block(block), rect);
        let x = inner.x + 6 + u16::try_from(text.chars().count()).unwrap_or(0);
        let pos = Position::new(x, inner.y + u16::try_from(row).unwrap_or(0));
        if inner.contains(pos) {
            frame.set_cursor_position(pos);
        }
    }
}
