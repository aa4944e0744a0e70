//! Self-contained HTML pages of a run's results (issue 24): `index.html` beside the figures'
//! `README.md` ([`write_index_html`]); the pieces the page of `swimopt diff --format html` (`audit::diff_page`) shares.
//!
//! A page is one file that needs no network: the CSS is inline, there is no script and no
//! font but the reader's own sans-serif, every figure's SVG is inlined (its `<metadata>`
//! dropped: the page states the provenance in the open), and the PNGs, provenance sidecars,
//! README and REPORT are linked relatively (they sit beside `index.html`).
//!
//! Like the figures' provenance sidecars (`pipeline::sidecar`), `index.html` carries what is
//! particular to a run (its id, times, commit), so it is written after the run, not as a stage
//! artefact: nothing of it enters a fingerprint. The store is read here ([`mod@extract`]); the
//! pages are rendered from the extracted data alone ([`index`], [`dag`]).

pub mod dag;
pub mod extract;
pub mod index;

pub use extract::{write_index_html, INDEX_HTML_OBSERVER};

use std::path::{Component, Path};

/// An error writing a page.
#[derive(Debug, thiserror::Error)]
pub enum HtmlError {
    /// The store failed.
    #[error(transparent)]
    Store(#[from] crate::pipeline::store::StoreError),
    /// A stored document is not what the page expects.
    #[error("{0}")]
    Invalid(String),
}

/// Text content, escaped.
pub fn text(s: &str) -> String {
    html_escape::encode_text(s).into_owned()
}

/// An attribute value (to be written between double quotes), escaped.
pub fn attr(s: &str) -> String {
    html_escape::encode_double_quoted_attribute(s).into_owned()
}

/// An anchor id for an instance id or a figure name (`front[m=1]` → `i-front-m-1`).
pub fn anchor(prefix: &str, id: &str) -> String {
    let mut s = String::from(prefix);
    for c in id.chars() {
        if c.is_ascii_alphanumeric() || c == '_' || c == '.' {
            s.push(c);
        } else if !s.ends_with('-') {
            s.push('-');
        }
    }
    s.trim_end_matches('-').to_string()
}

/// An SVG document made ready to sit inside HTML: without an XML declaration, doctype or
/// `<metadata>` element, and with `attrs` (already escaped `name="value"` pairs) added to the
/// root element.
pub fn inline_svg(svg: &str, attrs: &str) -> Result<String, HtmlError> {
    let start = svg
        .find("<svg")
        .ok_or_else(|| HtmlError::Invalid("not an SVG document: no <svg> element".into()))?;
    let mut body = svg[start..].to_string();
    while let Some(a) = body.find("<metadata") {
        let Some(len) = body[a..].find("</metadata>") else {
            return Err(HtmlError::Invalid(
                "SVG <metadata> element is not closed".into(),
            ));
        };
        body.replace_range(a..a + len + "</metadata>".len(), "");
    }
    body.insert_str(4, &format!(" {attrs}"));
    Ok(body)
}

/// `to` (a path relative to the project root) as a link from a page in directory `from_dir`
/// (also relative to the project root), with `/` separators.
pub fn relative_href(from_dir: &Path, to: &Path) -> String {
    let norm = |p: &Path| -> Vec<String> {
        p.components()
            .filter_map(|c| match c {
                Component::Normal(s) => Some(s.to_string_lossy().into_owned()),
                _ => None,
            })
            .collect()
    };
    let (a, b) = (norm(from_dir), norm(to));
    let common = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let mut parts: Vec<String> = vec!["..".to_string(); a.len() - common];
    parts.extend(b[common..].iter().cloned());
    parts
        .iter()
        .map(|p| {
            p.bytes()
                .map(|c| match c {
                    b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'_' | b'.' | b'~' => {
                        (c as char).to_string()
                    }
                    _ => format!("%{c:02X}"),
                })
                .collect::<String>()
        })
        .collect::<Vec<_>>()
        .join("/")
}

/// The page skeleton: doctype, head with the title and the inline style sheet, and `body`.
pub fn page(title: &str, body: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n{body}</body>\n</html>\n",
        text(title)
    )
}

/// A number for the pages: 6 significant digits (as `swimopt diff` prints them).
pub fn num(v: f64) -> String {
    match v {
        x if x.is_nan() => "NaN".into(),
        0.0 => "0".into(),
        x if (1e-3..1e6).contains(&x.abs()) => {
            let decimals = (5 - x.abs().log10().floor() as i32).max(0) as usize;
            format!("{x:.decimals$}")
        }
        x => format!("{x:.5e}"),
    }
}

/// The pages' style sheet.
const STYLE: &str = "\
body { font-family: sans-serif; margin: 0 auto; max-width: 1200px; padding: 0 1.5em 3em; \
color: #1a1a1a; line-height: 1.45; }
header { border-bottom: 2px solid #444; margin-bottom: 1em; }
nav a { margin-right: 1.2em; }
h1 { font-size: 1.6em; margin: 0.8em 0 0.2em; }
h2 { font-size: 1.3em; margin-top: 2em; border-bottom: 1px solid #bbb; }
h3 { font-size: 1.1em; margin: 1.5em 0 0.4em; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.92em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.5em; text-align: left; vertical-align: top; }
th { background: #f0f0f0; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
code, pre { font-family: monospace; font-size: 0.9em; }
pre { background: #f6f6f6; padding: 0.5em; overflow-x: auto; }
figure { margin: 1em 0 2.5em; }
figure svg.figure { width: 100%; height: auto; border: 1px solid #ddd; background: #fff;
box-sizing: border-box; }
figcaption { margin-top: 0.5em; }
.files a { margin-right: 1em; }
.verdict { font-weight: bold; white-space: nowrap; padding: 0 0.3em; border-radius: 3px; }
.v-reproduced { background: #d7f0d7; color: #135e13; }
.v-partly { background: #fbecc7; color: #7a5200; }
.v-not_reproduced { background: #f8d3d3; color: #8a1414; }
.v-not_testable { background: #e6e6e6; color: #444; }
.beyond { background: #fff1d6; }
.only { background: #e8eef6; }
.scroll { overflow-x: auto; }
table.metrics { font-size: 0.85em; }
.grid3 { display: grid; grid-template-columns: 1fr 1fr 1fr; gap: 0.8em; align-items: start; }
.grid3 > div { min-width: 0; }
.grid3 svg { width: 100%; height: auto; border: 1px solid #ddd; background: #fff;
box-sizing: border-box; }
.overlay-stack { filter: invert(1); background: #000; }
svg.dag { width: 100%; height: auto; }
details > summary { cursor: pointer; }
.muted { color: #666; }
";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inline_svg_drops_metadata_and_adds_attributes() {
        let svg = "<?xml version=\"1.0\"?>\n<svg width=\"2\" xmlns=\"http://www.w3.org/2000/svg\">\
                   <metadata><x:p xmlns:x=\"urn:x\">{&quot;a&quot;:1}</x:p></metadata><rect/></svg>";
        let out = inline_svg(svg, "class=\"figure\"").unwrap();
        assert_eq!(
            out,
            "<svg class=\"figure\" width=\"2\" xmlns=\"http://www.w3.org/2000/svg\"><rect/></svg>"
        );
        assert!(inline_svg("<p>no</p>", "").is_err());
    }

    #[test]
    fn links_are_relative_to_the_page() {
        let d = Path::new("figures/quick");
        assert_eq!(
            relative_href(d, Path::new("figures/quick/fig2.png")),
            "fig2.png"
        );
        assert_eq!(
            relative_href(d, Path::new("figures/fig2.png")),
            "../fig2.png"
        );
        assert_eq!(
            relative_href(Path::new(""), Path::new("a b/c.png")),
            "a%20b/c.png"
        );
        assert_eq!(anchor("i-", "front[m=0.01]"), "i-front-m-0.01");
    }

    #[test]
    fn text_and_attributes_are_escaped() {
        assert_eq!(text("a < b & c"), "a &lt; b &amp; c");
        assert_eq!(attr("say \"x\""), "say &quot;x&quot;");
    }
}
