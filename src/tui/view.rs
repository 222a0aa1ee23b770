//! How the drawings are made: the side view's plane and the characters used.

/// Which plane the side view shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Projection {
    #[default]
    XZ,
    YZ,
}

impl Projection {
    pub fn label(self) -> &'static str {
        match self {
            Projection::XZ => "x-z",
            Projection::YZ => "y-z",
        }
    }

    /// The next one of `v`.
    pub fn next(self) -> Projection {
        match self {
            Projection::XZ => Projection::YZ,
            Projection::YZ => Projection::XZ,
        }
    }
}

/// Characters for the drawings: braille dots, or plain ASCII for terminals and captures
/// without braille.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Glyphs {
    #[default]
    Braille,
    Ascii,
}

impl Glyphs {
    /// The other one (`b`).
    pub fn toggled(self) -> Glyphs {
        match self {
            Glyphs::Braille => Glyphs::Ascii,
            Glyphs::Ascii => Glyphs::Braille,
        }
    }
}
