//! The entry fields: one per sensing cable (mm), one per other reading the profile declares
//! (an encoder's mm, a load cell's N, the tracker's x, y, z), one per actuating cable for
//! applied tensions (N, optional), and a note; their editing and parsing (their keys:
//! `app/entry.rs`).

use super::error::Refused;
use crate::model::{ChannelKind, Profile};

/// What a field holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FieldKind {
    /// The displacement of sensing cable `i` (0-based) \[mm\]; required.
    Displacement(usize),
    /// Reading `i` (0-based, in the profile's channel order) of another sensor than a
    /// sensing cable: an encoder, a load cell, the tracker; required.
    Sensor(usize, ChannelKind),
    /// The applied tension of actuating cable `j` (0-based) \[N\]; optional.
    Applied(usize),
    /// Free text written to the log.
    Note,
}

impl FieldKind {
    /// `d1`, `T2`, `note`: the name in messages.
    pub fn name(self) -> String {
        match self {
            FieldKind::Displacement(i) => format!("d{}", i + 1),
            FieldKind::Sensor(_, k) => k.name(),
            FieldKind::Applied(j) => format!("applied T{}", j + 1),
            FieldKind::Note => "note".to_string(),
        }
    }

    /// Whether the field takes a number (every field but the note).
    pub fn is_numeric(self) -> bool {
        !matches!(self, FieldKind::Note)
    }

    /// A reading (what a caliper types): a sensing cable's or another sensor's.
    pub fn is_reading(self) -> bool {
        matches!(self, FieldKind::Displacement(_) | FieldKind::Sensor(..))
    }

    /// The reading's place in a sample (the profile's channel order), if it is one.
    pub fn reading_index(self) -> Option<usize> {
        match self {
            FieldKind::Displacement(i) | FieldKind::Sensor(i, _) => Some(i),
            _ => None,
        }
    }
}

/// One field.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// What the field holds.
    pub kind: FieldKind,
    /// The text typed.
    pub text: String,
    /// Marked by the last Enter as not a valid value (cleared by editing).
    pub invalid: bool,
    /// Just arrived at: the first character typed replaces the text.
    pub fresh: bool,
    /// A reading that still holds the last logged row's value: shown beside that row's
    /// estimate, replaced by the first character typed, and not a reading of the next row
    /// until it is edited.
    pub carried: bool,
}

/// The longest text a field takes.
pub const MAX_NUMBER_LEN: usize = 16;
/// The longest note a field takes.
pub const MAX_NOTE_LEN: usize = 200;

impl Field {
    /// An empty field of `kind`.
    pub fn new(kind: FieldKind) -> Field {
        Field {
            kind,
            text: String::new(),
            invalid: false,
            fresh: false,
            carried: false,
        }
    }

    /// A reading the row being entered has no value for yet: empty, or the last row's.
    pub fn pending(&self) -> bool {
        self.text.is_empty() || self.carried
    }

    /// Types `c`; returns whether the field took it. Number fields take digits, `-` and `.`;
    /// the note takes any printable character.
    pub fn type_char(&mut self, c: char) -> bool {
        let (ok, max) = if self.kind.is_numeric() {
            (c.is_ascii_digit() || c == '-' || c == '.', MAX_NUMBER_LEN)
        } else {
            (!c.is_control(), MAX_NOTE_LEN)
        };
        if !ok {
            return false;
        }
        if self.fresh || self.carried {
            self.text.clear();
            self.fresh = false;
            self.carried = false;
        }
        if self.text.chars().count() < max {
            self.text.push(c);
        }
        self.invalid = false;
        true
    }

    /// Deletes the last character.
    pub fn backspace(&mut self) {
        self.text.pop();
        self.fresh = false;
        self.carried = false;
        self.invalid = false;
    }

    /// Clears the text.
    pub fn clear(&mut self) {
        self.text.clear();
        self.fresh = false;
        self.carried = false;
        self.invalid = false;
    }
}

/// Why a field's text is not a valid value.
pub fn parse_number(text: &str, kind: FieldKind) -> Result<Option<f64>, Refused> {
    let t = text.trim();
    let name = kind.name();
    if t.is_empty() {
        return match kind {
            FieldKind::Displacement(_) | FieldKind::Sensor(..) => Err(Refused::Empty(name)),
            _ => Ok(None),
        };
    }
    let typed = || (name.clone(), t.to_string());
    let v: f64 = t.parse().map_err(|_| {
        let (name, text) = typed();
        Refused::NotANumber { name, text }
    })?;
    if !v.is_finite() {
        let (name, text) = typed();
        return Err(Refused::NotFinite { name, text });
    }
    if matches!(kind, FieldKind::Applied(_)) && v < 0.0 {
        let (name, text) = typed();
        return Err(Refused::NegativeTension { name, text });
    }
    Ok(Some(v))
}

/// d1..dN, the other readings (a1, f1, px, ...), applied T1..Tr, note.
pub fn fields_for(profile: &Profile) -> Vec<Field> {
    profile
        .channels()
        .into_iter()
        .enumerate()
        .map(|(i, k)| match k {
            ChannelKind::Sensing(j) => FieldKind::Displacement(j),
            other => FieldKind::Sensor(i, other),
        })
        .chain((0..profile.actuating.len()).map(FieldKind::Applied))
        .chain(std::iter::once(FieldKind::Note))
        .map(Field::new)
        .collect()
}
