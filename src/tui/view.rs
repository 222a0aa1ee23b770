//! How the drawings are made: the side view's plane and the characters used.

/// Which plane the side view shows (`v` cycles them).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Projection {
    /// The plane of the tip's bend: through the base axis and the tip.
    #[default]
    Auto,
    /// The x-z plane.
    XZ,
    /// The y-z plane.
    YZ,
    /// Looking down the base axis at the base (x-y).
    Top,
}

impl Projection {
    /// The view's short name: `auto`, `x-z`, `y-z` or `top`.
    pub fn label(self) -> &'static str {
        match self {
            Projection::Auto => "auto",
            Projection::XZ => "x-z",
            Projection::YZ => "y-z",
            Projection::Top => "top",
        }
    }

    /// The next one of `v`: auto, x-z, y-z, top.
    pub fn next(self) -> Projection {
        match self {
            Projection::Auto => Projection::XZ,
            Projection::XZ => Projection::YZ,
            Projection::YZ => Projection::Top,
            Projection::Top => Projection::Auto,
        }
    }

    /// The next one of `v` when the top view is drawn beside the side view: top is skipped,
    /// the side view would repeat the pane beside it.
    pub fn next_beside_top(self) -> Projection {
        match self.next() {
            Projection::Top => Projection::Auto,
            p => p,
        }
    }

    /// The plane the side view draws when the top view is beside it: a top projection (chosen
    /// on a narrower window) is drawn as the auto plane.
    pub fn beside_top(self) -> Projection {
        match self {
            Projection::Top => Projection::Auto,
            p => p,
        }
    }
}

/// Characters for the drawings: braille dots, or plain ASCII for terminals and captures
/// without braille.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Glyphs {
    /// Braille dots (2 x 4 per character).
    #[default]
    Braille,
    /// Plain ASCII.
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
