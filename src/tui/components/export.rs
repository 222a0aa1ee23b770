//! The export prompt: the CSV path the operator types and which rows to take.

use super::super::keys::KeyHint;
use crate::session::ExportFilter;

#[derive(Debug, Clone, PartialEq)]
pub struct ExportPrompt {
    pub path: String,
    pub filter: ExportFilter,
    /// Why the last Enter wrote nothing, shown inside the dialog.
    pub error: Option<String>,
}

impl ExportPrompt {
    pub fn new(path: String, filter: ExportFilter) -> ExportPrompt {
        ExportPrompt {
            path,
            filter,
            error: None,
        }
    }

    pub fn toggle_filter(&mut self) {
        self.filter = match self.filter {
            ExportFilter::All => ExportFilter::WithNote,
            ExportFilter::WithNote => ExportFilter::All,
        };
    }
}

pub const KEYS: &[KeyHint] = &[
    KeyHint::new("type", "path"),
    KeyHint::new("Tab", "all / with a note"),
    KeyHint::new("^U", "clear"),
    KeyHint::new("Enter", "write"),
    KeyHint::new("Esc", "cancel"),
];
