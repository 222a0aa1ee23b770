//! The serial-port prompt (`s`): the ports the system lists and the `/dev/serial/by-id/`
//! links, a path that can be typed (a pty from `cablescope fake-device`, a link; one that does
//! not exist is taken only on a second Enter), and the baud rate.

use super::super::keys::KeyHint;
use super::super::live::LiveSpec;
use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};

/// Which line of the prompt takes the typing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PortField {
    Path,
    Baud,
}

#[derive(Debug, Clone, PartialEq)]
pub struct PortPrompt {
    /// The ports `serialport::available_ports()` found.
    pub ports: Vec<String>,
    /// Why the ports could not be listed, if they could not.
    pub list_error: Option<String>,
    /// The highlighted port (None: a typed path).
    pub selected: Option<usize>,
    pub path: String,
    pub baud: String,
    pub field: PortField,
    /// Why the last Enter was refused.
    pub error: Option<String>,
    /// The path is the pre-filled one: the first character typed replaces it.
    pub fresh: bool,
    /// A path that does not exist yet, confirmed by a second Enter (a link that will appear).
    pub confirmed_missing: Option<String>,
}

/// What a key did to the prompt.
#[derive(Debug, Clone, PartialEq)]
pub enum PortAction {
    Stay,
    Cancel,
    Connect(LiveSpec),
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
            fresh: false,
            confirmed_missing: None,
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

    pub fn key(&mut self, key: KeyEvent) -> PortAction {
        let ctrl = key.modifiers.contains(KeyModifiers::CONTROL);
        let typing = matches!(key.code, KeyCode::Char(c) if !ctrl && !c.is_control());
        if self.fresh && self.field == PortField::Path && typing {
            self.path.clear();
        }
        if !matches!(key.code, KeyCode::Enter | KeyCode::Esc) {
            self.fresh = false;
        }
        let text = match self.field {
            PortField::Path => &mut self.path,
            PortField::Baud => &mut self.baud,
        };
        match key.code {
            KeyCode::Esc => return PortAction::Cancel,
            KeyCode::Enter => match self.spec() {
                Ok(spec) => return PortAction::Connect(spec),
                Err(e) => {
                    if e.ends_with("to wait for it to appear") {
                        self.confirmed_missing = Some(self.path.trim().to_string());
                    }
                    self.error = Some(e);
                }
            },
            KeyCode::Char('r') if ctrl => {
                self.rescan();
                return PortAction::Stay;
            }
            KeyCode::Tab | KeyCode::BackTab => {
                self.field = match self.field {
                    PortField::Path => PortField::Baud,
                    PortField::Baud => PortField::Path,
                }
            }
            KeyCode::Up => self.select(self.selected.map_or(0, |k| k.saturating_sub(1))),
            KeyCode::Down => self.select(self.selected.map_or(0, |k| k + 1)),
            KeyCode::Backspace => {
                text.pop();
                if self.field == PortField::Path {
                    self.selected = None;
                }
            }
            KeyCode::Char('u') if ctrl => text.clear(),
            KeyCode::Char(c) if !ctrl && !c.is_control() => {
                text.push(c);
                if self.field == PortField::Path {
                    self.selected = None;
                }
            }
            _ => {}
        }
        PortAction::Stay
    }

    /// The serial source the prompt describes.
    pub fn spec(&self) -> Result<LiveSpec, String> {
        let path = self.path.trim();
        if path.is_empty() {
            return Err("type the device path (e.g. /dev/ttyUSB0 or a fake-device link)".into());
        }
        let baud = match self.baud.trim().parse::<u32>() {
            Ok(b) if b > 0 => b,
            _ => return Err(format!("baud rate '{}' is not a whole number", self.baud)),
        };
        if !std::path::Path::new(path).exists() && self.confirmed_missing.as_deref() != Some(path) {
            return Err(format!(
                "{path} does not exist; Enter again to wait for it to appear"
            ));
        }
        Ok(LiveSpec::Serial {
            path: path.to_string(),
            baud,
        })
    }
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

pub const KEYS: &[KeyHint] = &[
    KeyHint::new("^R", "rescan"),
    KeyHint::new("↑/↓", "ports"),
    KeyHint::new("type", "path"),
    KeyHint::new("Tab", "path/baud"),
    KeyHint::new("Enter", "connect"),
    KeyHint::new("Esc", "cancel"),
];
