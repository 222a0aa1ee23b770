//! The SVG drawing backend the figures are drawn on: plotters does the layout (scales, ticks,
//! meshes, series) and this writes each primitive as one SVG element, with named groups
//! (`<g class="series" data-name="T1">`) around what belongs together, so that a figure can be
//! edited in a vector editor and checked by a program.

use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
    FontStyle, FontTransform,
};
use std::cell::RefCell;
use std::fmt::Write as _;
use std::rc::Rc;

/// The font family written into the SVG: the embedded Noto Sans (see `style`), then what a
/// viewer has.
pub const FONT_FAMILY: &str = "Noto Sans, DejaVu Sans, Arial, sans-serif";

/// The backend's error: it writes into a string and cannot fail.
#[derive(Debug)]
pub struct Never;

impl std::fmt::Display for Never {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("never")
    }
}

impl std::error::Error for Never {}

/// Writes SVG elements into a shared buffer (see [`SvgDoc`]).
pub struct SvgCanvas {
    doc: SvgDoc,
    size: (u32, u32),
}

/// The document a [`SvgCanvas`] draws into: open and close groups between plotters' drawing
/// calls, and take the finished text when the drawing area is gone.
#[derive(Clone)]
pub struct SvgDoc {
    buf: Rc<RefCell<String>>,
    /// Height of the font's line (ascent - descent) per em: plotters' text sizes are line
    /// heights (ab_glyph's pixel scale), SVG's font-size is the em.
    line_per_em: f64,
}

/// A number as SVG wants it: integers plain, others with at most two decimals.
pub fn num(x: f64) -> String {
    if x.fract() == 0.0 && x.abs() < 1e9 {
        format!("{}", x as i64)
    } else {
        let s = format!("{x:.2}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// `text` for SVG text and attributes: `<`, `>`, `&`, `"` and `'` escaped, control characters
/// (but tabs) as spaces.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if (c as u32) < 0x20 && c != '\t' => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

fn paint(color: BackendColor) -> String {
    let (r, g, b) = color.rgb;
    format!("#{r:02x}{g:02x}{b:02x}")
}

/// ` attr="value"` pairs, escaped.
fn attributes(attrs: &[(&str, &str)]) -> String {
    let mut s = String::new();
    for (k, v) in attrs {
        let _ = write!(s, " {k}=\"{}\"", escape(v));
    }
    s
}

impl SvgDoc {
    /// Opens a group with these attributes (`class`, `data-*`, `stroke-dasharray`, ...).
    pub fn open(&self, attrs: &[(&str, &str)]) {
        let mut b = self.buf.borrow_mut();
        let _ = writeln!(b, "<g{}>", attributes(attrs));
    }

    /// Closes the group opened last.
    pub fn close(&self) {
        self.buf.borrow_mut().push_str("</g>\n");
    }

    /// A `<title>` for the element or group just opened (shown as a tooltip by viewers).
    pub fn title(&self, text: &str) {
        let mut b = self.buf.borrow_mut();
        let _ = writeln!(b, "<title>{}</title>", escape(text));
    }

    /// The finished document (call after the drawing area is dropped).
    pub fn finish(self) -> String {
        let mut b = self.buf.borrow_mut();
        b.push_str("</svg>\n");
        std::mem::take(&mut *b)
    }

    fn push(&self, element: &str) {
        let mut b = self.buf.borrow_mut();
        b.push_str(element);
        b.push('\n');
    }
}

impl SvgCanvas {
    /// A canvas of `size` drawing units shown `width_mm` x `height_mm` wide; `line_per_em` as
    /// in [`SvgDoc`].
    pub fn new(
        size: (u32, u32),
        width_mm: f64,
        height_mm: f64,
        line_per_em: f64,
    ) -> (Self, SvgDoc) {
        let mut head = String::with_capacity(256 * 1024);
        let _ = writeln!(
            head,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}mm\" height=\"{}mm\" viewBox=\"0 0 {} {}\" font-family=\"{FONT_FAMILY}\" stroke-linecap=\"round\" stroke-linejoin=\"round\">",
            num(width_mm),
            num(height_mm),
            size.0,
            size.1
        );
        let doc = SvgDoc {
            buf: Rc::new(RefCell::new(head)),
            line_per_em,
        };
        (
            SvgCanvas {
                doc: doc.clone(),
                size,
            },
            doc,
        )
    }

    fn stroke_attrs<S: BackendStyle>(style: &S) -> String {
        let c = style.color();
        let mut s = format!(
            " fill=\"none\" stroke=\"{}\" stroke-width=\"{}\"",
            paint(c),
            style.stroke_width().max(1)
        );
        if c.alpha < 1.0 {
            let _ = write!(s, " stroke-opacity=\"{}\"", num(c.alpha));
        }
        s
    }

    fn fill_attrs(c: BackendColor) -> String {
        let mut s = format!(" fill=\"{}\" stroke=\"none\"", paint(c));
        if c.alpha < 1.0 {
            let _ = write!(s, " fill-opacity=\"{}\"", num(c.alpha));
        }
        s
    }
}

fn points<I: IntoIterator<Item = BackendCoord>>(path: I) -> String {
    let mut s = String::new();
    for (x, y) in path {
        if !s.is_empty() {
            s.push(' ');
        }
        let _ = write!(s, "{x},{y}");
    }
    s
}

impl DrawingBackend for SvgCanvas {
    type ErrorType = Never;

    fn get_size(&self) -> (u32, u32) {
        self.size
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Never>> {
        Ok(())
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Never>> {
        Ok(())
    }

    fn draw_pixel(
        &mut self,
        (x, y): BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Never>> {
        if color.alpha > 0.0 {
            self.doc.push(&format!(
                "<rect x=\"{x}\" y=\"{y}\" width=\"1\" height=\"1\"{}/>",
                Self::fill_attrs(color)
            ));
        }
        Ok(())
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        (x0, y0): BackendCoord,
        (x1, y1): BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Never>> {
        if style.color().alpha > 0.0 {
            self.doc.push(&format!(
                "<line x1=\"{x0}\" y1=\"{y0}\" x2=\"{x1}\" y2=\"{y1}\"{}/>",
                Self::stroke_attrs(style)
            ));
        }
        Ok(())
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        (x0, y0): BackendCoord,
        (x1, y1): BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Never>> {
        if style.color().alpha == 0.0 {
            return Ok(());
        }
        let paint = if fill {
            Self::fill_attrs(style.color())
        } else {
            Self::stroke_attrs(style)
        };
        self.doc.push(&format!(
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"{paint}/>",
            x0.min(x1),
            y0.min(y1),
            (x1 - x0).abs(),
            (y1 - y0).abs()
        ));
        Ok(())
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Never>> {
        if style.color().alpha > 0.0 {
            self.doc.push(&format!(
                "<polyline points=\"{}\"{}/>",
                points(path),
                Self::stroke_attrs(style)
            ));
        }
        Ok(())
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        (x, y): BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Never>> {
        if style.color().alpha == 0.0 {
            return Ok(());
        }
        let paint = if fill {
            Self::fill_attrs(style.color())
        } else {
            Self::stroke_attrs(style)
        };
        self.doc.push(&format!(
            "<circle cx=\"{x}\" cy=\"{y}\" r=\"{radius}\"{paint}/>"
        ));
        Ok(())
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Never>> {
        if style.color().alpha > 0.0 {
            self.doc.push(&format!(
                "<polygon points=\"{}\"{}/>",
                points(vert),
                Self::fill_attrs(style.color())
            ));
        }
        Ok(())
    }

    fn draw_text<T: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &T,
        (x, y): BackendCoord,
    ) -> Result<(), DrawingErrorKind<Never>> {
        let color = style.color();
        if color.alpha == 0.0 || text.is_empty() {
            return Ok(());
        }
        let anchor = match style.anchor().h_pos {
            HPos::Left => "start",
            HPos::Center => "middle",
            HPos::Right => "end",
        };
        // The baseline below the anchor point: cap height for Top, half of it for Center.
        let dy = match style.anchor().v_pos {
            VPos::Top => "0.74em",
            VPos::Center => "0.36em",
            VPos::Bottom => "-0.26em",
        };
        let mut attrs = format!(
            "<text x=\"{x}\" y=\"{y}\" dy=\"{dy}\" text-anchor=\"{anchor}\" font-size=\"{}\" fill=\"{}\"",
            num(style.size() / self.doc.line_per_em),
            paint(color)
        );
        if color.alpha < 1.0 {
            let _ = write!(attrs, " fill-opacity=\"{}\"", num(color.alpha));
        }
        match style.style() {
            FontStyle::Bold => attrs.push_str(" font-weight=\"bold\""),
            FontStyle::Italic | FontStyle::Oblique => attrs.push_str(" font-style=\"italic\""),
            FontStyle::Normal => {}
        }
        let angle = match style.transform() {
            FontTransform::Rotate90 => Some(90),
            FontTransform::Rotate180 => Some(180),
            FontTransform::Rotate270 => Some(270),
            FontTransform::None => None,
        };
        if let Some(a) = angle {
            let _ = write!(attrs, " transform=\"rotate({a} {x} {y})\"");
        }
        self.doc.push(&format!("{attrs}>{}</text>", escape(text)));
        Ok(())
    }
}
