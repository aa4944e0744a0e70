//! Text: the embedded DejaVu Sans (registered as plotters' `sans-serif`), the text sizes,
//! number labels (`10⁻³`, `5·10⁵`) and the light markup of labels (`_{…}` subscripts, `^{…}`
//! superscripts, stacked as in C_P^M), laid out run by run.

use crate::figures::FigureError;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::register_font;
use std::sync::OnceLock;

/// Font family name under which DejaVu Sans is registered.
pub const FONT_FAMILY: &str = "sans-serif";
/// Tick labels (10 pt).
pub const FONT_TICK: f64 = 42.0;
/// Axis labels (12 pt).
pub const FONT_LABEL: f64 = 50.0;
/// Legend entries and annotations (9.5 pt).
pub const FONT_LEGEND: f64 = 40.0;
/// Panel tags "(a)" (13 pt, bold).
pub const FONT_TAG: f64 = 54.0;

/// Register DejaVu Sans (regular, bold, oblique) as the `sans-serif` family. Idempotent.
pub fn register_fonts() -> Result<(), FigureError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        register_font(FONT_FAMILY, FontStyle::Normal, dejavu::sans::regular()).is_ok()
            && register_font(FONT_FAMILY, FontStyle::Bold, dejavu::sans::bold()).is_ok()
            && register_font(FONT_FAMILY, FontStyle::Italic, dejavu::sans::oblique()).is_ok()
            && register_font(FONT_FAMILY, FontStyle::Oblique, dejavu::sans::oblique()).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(FigureError::Font)
    }
}

/// Characters of `text` (markup removed) that the embedded font has no glyph for; a figure's
/// labels should give an empty list (tested per figure), else they show as boxes.
pub fn missing_glyphs(text: &str) -> Vec<char> {
    use ab_glyph::Font;
    let Ok(f) = ab_glyph::FontRef::try_from_slice(dejavu::sans::regular()) else {
        return plain_text(text).chars().collect();
    };
    let mut missing: Vec<char> = plain_text(text)
        .chars()
        .filter(|&c| !c.is_whitespace() && f.glyph_id(c).0 == 0)
        .collect();
    missing.dedup();
    missing
}

/// A text style of the embedded family at `size` pixels.
pub fn font(size: f64) -> TextStyle<'static> {
    (FONT_FAMILY, size).into_font().into()
}

/// `n` written with Unicode superscript digits (`-3` → `⁻³`).
pub fn superscript(n: i32) -> String {
    // `n` has only digits and a sign, all of which have superscripts.
    unicode_script(Script::Super, &n.to_string()).unwrap_or_default()
}

/// The label of the decade `10^k`: `10⁻³`, `10⁰`, `10⁶`.
pub fn decade_label(k: i32) -> String {
    format!("10{}", superscript(k))
}

/// `a·10ᵏ` for annotations (`5e5` → `5·10⁵`); plain decimal for 0.01 ≤ |v| < 1e4.
pub fn scientific(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let k = v.abs().log10().floor() as i32;
    if (-2..4).contains(&k) {
        return format!("{}", (v * 1e6).round() / 1e6);
    }
    let a = v / 10f64.powi(k);
    let a_round = (a * 100.0).round() / 100.0;
    if (a_round - 1.0).abs() < 1e-9 {
        decade_label(k)
    } else {
        format!("{a_round}·{}", decade_label(k))
    }
}

/// Vertical position of a run of text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Script {
    Normal,
    Sub,
    Super,
}

/// Split light markup into runs: `_{…}` is a subscript, `^{…}` a superscript, everything else
/// normal text (`"C_{P}^{M}"` → C, P below, M above). Unbalanced braces are kept as text.
pub fn parse_markup(text: &str) -> Vec<(Script, String)> {
    let mut runs: Vec<(Script, String)> = Vec::new();
    let mut push = |script: Script, s: &str| {
        if s.is_empty() {
            return;
        }
        match runs.last_mut() {
            Some((sc, t)) if *sc == script => t.push_str(s),
            _ => runs.push((script, s.to_string())),
        }
    };
    let mut rest = text;
    while !rest.is_empty() {
        let next = rest.find(['_', '^']);
        let Some(i) = next else {
            push(Script::Normal, rest);
            break;
        };
        let script = if rest[i..].starts_with('_') {
            Script::Sub
        } else {
            Script::Super
        };
        let after = &rest[i + 1..];
        match (after.starts_with('{'), after.find('}')) {
            (true, Some(close)) => {
                push(Script::Normal, &rest[..i]);
                let inner = &after[1..close];
                // Digits and signs have real Unicode sub/superscripts, which kern better.
                match unicode_script(script, inner) {
                    Some(u) => push(Script::Normal, &u),
                    None => push(script, inner),
                }
                rest = &after[close + 1..];
            }
            _ => {
                push(Script::Normal, &rest[..i + 1]);
                rest = after;
            }
        }
    }
    runs
}

/// `text` in Unicode sub- or superscript characters, if it has only digits, `+`, `-`, `−`.
fn unicode_script(script: Script, text: &str) -> Option<String> {
    const SUP: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    const SUB: [char; 10] = ['₀', '₁', '₂', '₃', '₄', '₅', '₆', '₇', '₈', '₉'];
    let (digits, minus, plus) = match script {
        Script::Super => (SUP, '⁻', '⁺'),
        Script::Sub => (SUB, '₋', '₊'),
        Script::Normal => return None,
    };
    if text.is_empty() {
        return None;
    }
    text.chars()
        .map(|c| match c {
            '0'..='9' => c.to_digit(10).map(|d| digits[d as usize]),
            '-' | '−' => Some(minus),
            '+' => Some(plus),
            _ => None,
        })
        .collect()
}

/// Text without its markup (what a reader of the SVG source or a test sees).
pub fn plain_text(text: &str) -> String {
    parse_markup(text).into_iter().map(|(_, t)| t).collect()
}

const SCRIPT_SCALE: f64 = 0.7;

fn run_style(script: Script, size: f64, vertical: bool) -> TextStyle<'static> {
    let s = match script {
        Script::Normal => size,
        _ => size * SCRIPT_SCALE,
    };
    let style = font(s);
    if vertical {
        style.transform(FontTransform::Rotate270)
    } else {
        style
    }
}

/// Downward shift of a run's top; stacked scripts (C_P^M) are pulled further apart.
fn run_shift(script: Script, size: f64, stacked: bool) -> i32 {
    let f = match (script, stacked) {
        (Script::Normal, _) => 0.0,
        (Script::Sub, false) => 0.35,
        (Script::Super, false) => -0.05,
        (Script::Sub, true) => 0.42,
        (Script::Super, true) => -0.14,
    };
    (f * size).round() as i32
}

/// Advance of one run; sub- and superscripts get a little space after them, as small glyphs
/// such as `f` otherwise touch the next normal-size glyph.
fn run_advance<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    script: Script,
    run: &str,
    size: f64,
) -> Result<i32, FigureError> {
    let w = area
        .estimate_text_size(run, &run_style(script, size, false))?
        .0 as i32;
    let gap = match script {
        Script::Normal => 0,
        _ => (0.05 * size).round() as i32,
    };
    Ok(w + gap)
}

/// A run of text: script, text, offset along the line, stacked with its neighbour.
type PlacedRun = (Script, String, i32, bool);

/// Place the runs of marked-up `text`: (script, run, offset along the text), and the total
/// advance. A subscript directly followed by a superscript (or the reverse) is stacked, as in
/// C_P^M.
fn layout_runs<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    size: f64,
) -> Result<(Vec<PlacedRun>, i32), FigureError> {
    let mut placed: Vec<PlacedRun> = Vec::new();
    let mut along = 0i32;
    let mut last_script: Option<(Script, i32, i32)> = None;
    for (script, run) in parse_markup(text) {
        let w = run_advance(area, script, &run, size)?;
        match (script, last_script) {
            (Script::Sub | Script::Super, Some((prev, start, pw))) if prev != script => {
                if let Some(last) = placed.last_mut() {
                    last.3 = true;
                }
                placed.push((script, run, start, true));
                along = start + pw.max(w);
                last_script = None;
            }
            (Script::Normal, _) => {
                placed.push((script, run, along, false));
                along += w;
                last_script = None;
            }
            _ => {
                placed.push((script, run, along, false));
                last_script = Some((script, along, w));
                along += w;
            }
        }
    }
    Ok((placed, along))
}

/// Width in pixels of marked-up `text` at `size`.
pub fn rich_width<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    size: f64,
) -> Result<u32, FigureError> {
    Ok(layout_runs(area, text, size)?.1.max(0) as u32)
}

/// Draw marked-up `text` ([`parse_markup`]) with the top-left corner of its first letter at
/// `pos` (area pixels). `vertical` writes it bottom to top, starting at `pos`.
pub fn draw_rich<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pos: (i32, i32),
    text: &str,
    size: f64,
    vertical: bool,
) -> Result<(), FigureError> {
    for (script, run, along, stacked) in layout_runs(area, text, size)?.0 {
        let style = run_style(script, size, vertical);
        let shift = run_shift(script, size, stacked);
        let at = if vertical {
            (pos.0 + shift, pos.1 - along)
        } else {
            (pos.0 + along, pos.1 + shift)
        };
        area.draw(&Text::new(keep_edge_spaces(&run), at, style))?;
    }
    Ok(())
}

/// Leading and trailing spaces as no-break spaces: SVG viewers drop them at the ends of a
/// `<text>` element, which would glue a run to the subscript before it ("D_L= 0.1").
fn keep_edge_spaces(run: &str) -> String {
    let core = run.trim_matches(' ');
    let lead = run.len() - run.trim_start_matches(' ').len();
    let trail = run.len() - run.trim_end_matches(' ').len();
    if core.is_empty() {
        return "\u{a0}".repeat(run.len());
    }
    format!("{}{core}{}", "\u{a0}".repeat(lead), "\u{a0}".repeat(trail))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decade_labels_use_superscripts() {
        assert_eq!(decade_label(-3), "10⁻³");
        assert_eq!(decade_label(0), "10⁰");
        assert_eq!(decade_label(12), "10¹²");
        assert_eq!(superscript(-120), "⁻¹²⁰");
        assert_eq!(superscript(i32::MIN), "⁻²¹⁴⁷⁴⁸³⁶⁴⁸");
        assert_eq!(scientific(5e5), "5·10⁵");
        assert_eq!(scientific(1e-6), "10⁻⁶");
        assert_eq!(scientific(0.25), "0.25");
    }

    #[test]
    fn markup_splits_sub_and_superscripts() {
        let runs = parse_markup("C_{P}^{M} [–]");
        assert_eq!(
            runs,
            vec![
                (Script::Normal, "C".to_string()),
                (Script::Sub, "P".to_string()),
                (Script::Super, "M".to_string()),
                (Script::Normal, " [–]".to_string()),
            ]
        );
        assert_eq!(plain_text("(R_{T})_{U-opt}"), "(RT)U-opt");
        assert_eq!(plain_text("U [m s^{-1}], x_{2}"), "U [m s⁻¹], x₂");
        assert_eq!(
            parse_markup("a_b"),
            vec![(Script::Normal, "a_b".to_string())]
        );
        assert_eq!(
            parse_markup("x^{2"),
            vec![(Script::Normal, "x^{2".to_string())]
        );
    }

    #[test]
    fn edge_spaces_survive_svg() {
        assert_eq!(keep_edge_spaces(" = 0.1"), "\u{a0}= 0.1");
        assert_eq!(keep_edge_spaces("a b "), "a b\u{a0}");
        assert_eq!(keep_edge_spaces("  "), "\u{a0}\u{a0}");
    }
}
