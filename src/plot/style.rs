//! Colours, fonts and sizes of the figures: one place for the look, so every panel matches.
//!
//! Drawing units are 1/300 inch (the summary is an A4 page of 2480 x 3508 units); text sizes
//! are given in points and turned into plotters' sizes here.

use plotters::style::{FontDesc, FontFamily, FontStyle, IntoFont, RGBColor, TextStyle};

/// Drawing units per inch.
pub const UNITS_PER_INCH: f64 = 300.0;

/// Millimetres per drawing unit.
pub const MM_PER_UNIT: f64 = 25.4 / UNITS_PER_INCH;

/// Line height (ascent - descent) per em of the embedded Noto Sans (1069 + 293 per 1000).
pub const LINE_PER_EM: f64 = 1.362;

/// The family name the embedded font is registered under for plotters' text measuring.
const FAMILY: &str = "sans-serif";

/// The font shipped inside the binary: text is measured and rasterised with it, so a figure
/// looks the same on every machine, with no font installed.
pub fn font_bytes() -> &'static [u8] {
    ttf_noto_sans::REGULAR
}

/// Registers the embedded font with plotters (once; later calls do nothing).
pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font shipped by the font crate; a failure here would
        // show as a drawing error naming the font, never as a panic.
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, font_bytes());
    });
}

/// Text of `pt` points (an em of `pt`/72 inch) in `color`.
pub fn text(pt: f64, color: RGBColor) -> TextStyle<'static> {
    font(pt).color(&color)
}

/// The font of `pt` points.
pub fn font(pt: f64) -> FontDesc<'static> {
    (
        FontFamily::Name(FAMILY),
        pt * UNITS_PER_INCH / 72.0 * LINE_PER_EM,
    )
        .into_font()
}

/// A character's width for laying text out \[em\]: a wide face's (DejaVu Sans, what a viewer
/// without Noto Sans draws the SVG in), so that text fits whichever sans-serif face draws it.
pub const CHAR_EM: f64 = 0.6;

/// The width \[units\] `text` takes at `pt` points, at [`CHAR_EM`] a character.
pub fn text_width(text: &str, pt: f64) -> f64 {
    text.chars().count() as f64 * CHAR_EM * pt * UNITS_PER_INCH / 72.0
}

/// Tick labels \[pt\].
pub const TICK_PT: f64 = 8.0;
/// Axis titles and legend text \[pt\].
pub const LABEL_PT: f64 = 8.5;
/// Panel captions \[pt\].
pub const CAPTION_PT: f64 = 10.0;
/// The summary's title \[pt\].
pub const TITLE_PT: f64 = 13.0;

/// Line widths \[units\] (300 per inch: 3 units = 0.25 mm).
pub const LINE: u32 = 4;
/// Thin line width \[units\]: grid lines, reference lines, note markers.
pub const THIN: u32 = 2;

/// Text and axes.
pub const INK: RGBColor = RGBColor(0x22, 0x22, 0x22);
/// Secondary lines (the identity line) and "no estimates" notes.
pub const GREY: RGBColor = RGBColor(0x88, 0x88, 0x88);
/// The grid.
pub const LIGHT_GREY: RGBColor = RGBColor(0xdd, 0xdd, 0xdd);
/// Note markers and their labels.
pub const NOTE: RGBColor = RGBColor(0x55, 0x55, 0x55);
/// Poor-fit rows (the app's yellow, darkened for paper).
pub const POOR: RGBColor = RGBColor(0xe0, 0x8a, 0x00);
/// Failed rows (the app's red).
pub const FAILED: RGBColor = RGBColor(0xc6, 0x28, 0x28);
/// The noise reference lines of the fit panel.
pub const NOISE: RGBColor = RGBColor(0x55, 0x55, 0x55);

/// The app's cable colours (`tui::ui::cables::cable_color`: green, magenta, cyan, yellow,
/// light blue, light red), in shades that read on white paper.
pub const CABLE_COLORS: [RGBColor; 6] = [
    RGBColor(0x2e, 0x9e, 0x44),
    RGBColor(0xb5, 0x17, 0x9e),
    RGBColor(0x00, 0x97, 0xa7),
    RGBColor(0xc9, 0x9a, 0x00),
    RGBColor(0x3a, 0x6f, 0xd8),
    RGBColor(0xe0, 0x52, 0x4a),
];

/// The names of the app's colours, in the order of [`CABLE_COLORS`].
pub const CABLE_HUES: [&str; 6] = [
    "Green",
    "Magenta",
    "Cyan",
    "Yellow",
    "LightBlue",
    "LightRed",
];

/// The colour of actuating cable `j` (0-based), as in the app.
pub fn cable_color(j: usize) -> RGBColor {
    CABLE_COLORS[j % CABLE_COLORS.len()]
}

/// The colour of sensing cable `j` (0-based): darker tones, apart from the tension colours.
pub fn sensing_color(j: usize) -> RGBColor {
    const COLORS: [RGBColor; 6] = [
        RGBColor(0x1f, 0x3a, 0x93),
        RGBColor(0xa0, 0x40, 0x00),
        RGBColor(0x11, 0x78, 0x64),
        RGBColor(0x6c, 0x34, 0x83),
        RGBColor(0x7b, 0x7d, 0x2a),
        RGBColor(0x5d, 0x6d, 0x7e),
    ];
    COLORS[j % COLORS.len()]
}

/// The colour of time `f` (0 = start, 1 = end) on the tip path: a viridis-like ramp.
pub fn time_color(f: f64) -> RGBColor {
    const RAMP: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let f = if f.is_finite() {
        f.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = f * (RAMP.len() - 1) as f64;
    let i = (x.floor() as usize).min(RAMP.len() - 2);
    let t = x - i as f64;
    let (a, b) = (RAMP[i], RAMP[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * t).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// `c` darkened (for a line drawn on top of one in `c`).
pub fn darker(c: RGBColor) -> RGBColor {
    let d = |v: u8| (v as f64 * 0.62).round() as u8;
    RGBColor(d(c.0), d(c.1), d(c.2))
}

/// `#rrggbb` of a colour (for the tests and the SVG groups' data).
pub fn hex(c: RGBColor) -> String {
    format!("#{:02x}{:02x}{:02x}", c.0, c.1, c.2)
}
