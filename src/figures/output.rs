//! Rendering a [`Figure`] to PNG and SVG with embedded provenance, and writing the files.
//!
//! * PNG: the figure is drawn into an RGB8 buffer by plotters' bitmap backend and encoded here
//!   with the `png` crate, so that text chunks can be added: `tEXt` `swimopt:fingerprint` and
//!   `swimopt:instance`, and `iTXt` `swimopt:provenance` holding the full provenance JSON
//!   (compact). A `pHYs` chunk declares 300 dpi.
//! * SVG: the same drawing through plotters' SVG backend; a `<metadata>` element is inserted
//!   right after the opening `<svg …>` tag, holding a
//!   `<swimopt:provenance instance=… fingerprint=…>` element whose text is the same JSON.
//! * Sidecar `<name>.provenance.json` ([`FigureOutput::write`] only, for figures drawn outside
//!   the pipeline): the caller's JSON, pretty-printed. In the pipeline the executor writes the
//!   sidecar (`pipeline::sidecar`), with the run-specific fields the images must not hold.
//!
//! The embedded stamp holds nothing that changes from run to run (no run id, time or git
//! commit), so the image bytes are a pure function of the figure instance's fingerprint.
//!
//! Every file is written to a temporary name in the target directory and renamed into place,
//! so a reader never sees a half-written figure.

use super::style::{self, register_fonts};
use super::{Figure, FigureError};
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// PNG text-chunk keyword of the figure instance's id (e.g. `fig2`).
pub const KEY_INSTANCE: &str = "swimopt:instance";
/// PNG text-chunk keyword of the figure instance's fingerprint.
pub const KEY_FINGERPRINT: &str = "swimopt:fingerprint";
/// PNG iTXt keyword of the full provenance JSON.
pub const KEY_PROVENANCE: &str = "swimopt:provenance";
/// XML namespace of the SVG provenance element.
pub const SVG_NAMESPACE: &str = "urn:swimopt:provenance";

/// The part of the provenance that is stamped into the images, taken from the caller's JSON.
#[derive(Debug, Clone, PartialEq)]
pub struct ProvenanceStamp {
    /// The figure instance's id (`instance` in the JSON).
    pub instance: String,
    /// Fingerprint of this figure instance (`fingerprint` in the JSON).
    pub fingerprint: String,
    /// The whole provenance value, compact JSON.
    pub json: String,
}

impl ProvenanceStamp {
    /// Read `instance` and `fingerprint` (strings of printable ASCII, as PNG `tEXt` needs) from a
    /// provenance object. Nothing is computed: the values are the caller's.
    pub fn from_value(value: &serde_json::Value) -> Result<Self, FigureError> {
        let field = |key: &str| -> Result<String, FigureError> {
            let s = value
                .get(key)
                .and_then(|v| v.as_str())
                .ok_or_else(|| FigureError::Provenance(format!("missing string field `{key}`")))?;
            if s.is_empty() || !s.chars().all(|c| c.is_ascii_graphic() || c == ' ') {
                return Err(FigureError::Provenance(format!(
                    "`{key}` must be non-empty printable ASCII, got {s:?}"
                )));
            }
            Ok(s.to_string())
        };
        Ok(Self {
            instance: field("instance")?,
            fingerprint: field("fingerprint")?,
            json: serde_json::to_string(value)?,
        })
    }
}

/// Render `fig` to PNG bytes with the provenance chunks.
pub fn render_png<F: Figure>(fig: &F, stamp: &ProvenanceStamp) -> Result<Vec<u8>, FigureError> {
    register_fonts()?;
    let (w, h) = fig.size();
    let mut rgb = vec![255u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        root.fill(&WHITE)?;
        fig.draw(&root)?;
        root.present()?;
    }
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let ppm = (style::DPI as f64 / 0.0254).round() as u32;
        enc.set_pixel_dims(Some(png::PixelDimensions {
            xppu: ppm,
            yppu: ppm,
            unit: png::Unit::Meter,
        }));
        enc.add_text_chunk(KEY_FINGERPRINT.to_string(), stamp.fingerprint.clone())?;
        enc.add_text_chunk(KEY_INSTANCE.to_string(), stamp.instance.clone())?;
        enc.add_itxt_chunk(KEY_PROVENANCE.to_string(), stamp.json.clone())?;
        enc.add_text_chunk(
            "Software".to_string(),
            format!("swimopt {}", env!("CARGO_PKG_VERSION")),
        )?;
        let mut writer = enc.write_header()?;
        writer.write_image_data(&rgb)?;
        writer.finish()?;
    }
    Ok(bytes)
}

/// Render `fig` to an SVG document with the provenance `<metadata>` element.
pub fn render_svg<F: Figure>(fig: &F, stamp: &ProvenanceStamp) -> Result<String, FigureError> {
    register_fonts()?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, fig.size()).into_drawing_area();
        root.fill(&WHITE)?;
        fig.draw(&root)?;
        root.present()?;
    }
    insert_metadata(&svg, stamp)
}

/// Insert the provenance `<metadata>` right after the opening `<svg …>` tag.
fn insert_metadata(svg: &str, stamp: &ProvenanceStamp) -> Result<String, FigureError> {
    let open = svg
        .find("<svg")
        .and_then(|i| svg[i..].find('>').map(|j| i + j + 1))
        .ok_or_else(|| FigureError::Draw("SVG backend produced no <svg> tag".into()))?;
    let meta = format!(
        "\n<metadata><swimopt:provenance xmlns:swimopt=\"{SVG_NAMESPACE}\" instance=\"{}\" \
         fingerprint=\"{}\">{}</swimopt:provenance></metadata>",
        xml_escape(&stamp.instance),
        xml_escape(&stamp.fingerprint),
        xml_escape(&stamp.json)
    );
    let mut out = String::with_capacity(svg.len() + meta.len());
    out.push_str(&svg[..open]);
    out.push_str(&meta);
    out.push_str(&svg[open..]);
    Ok(out)
}

fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// Paths of one written figure.
#[derive(Debug, Clone, PartialEq)]
pub struct WrittenFigure {
    pub png: PathBuf,
    pub svg: PathBuf,
    pub provenance: PathBuf,
}

/// Writes figures into one directory.
#[derive(Debug, Clone)]
pub struct FigureOutput {
    dir: PathBuf,
}

impl FigureOutput {
    /// Output into `dir` (created on first write).
    pub fn new(dir: &Path) -> Self {
        Self {
            dir: dir.to_path_buf(),
        }
    }

    /// The output directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Render `fig` and write `<name>.png`, `<name>.svg` and `<name>.provenance.json`
    /// atomically. Both images are rendered before anything is written.
    pub fn write<F: Figure>(
        &self,
        fig: &F,
        provenance: &serde_json::Value,
    ) -> Result<WrittenFigure, FigureError> {
        let stamp = ProvenanceStamp::from_value(provenance)?;
        let png = render_png(fig, &stamp)?;
        let svg = render_svg(fig, &stamp)?;
        let mut sidecar = serde_json::to_string_pretty(provenance)?;
        sidecar.push('\n');
        std::fs::create_dir_all(&self.dir).map_err(|source| FigureError::Io {
            path: self.dir.clone(),
            source,
        })?;
        let name = fig.name();
        let written = WrittenFigure {
            png: self.dir.join(format!("{name}.png")),
            svg: self.dir.join(format!("{name}.svg")),
            provenance: self.dir.join(format!("{name}.provenance.json")),
        };
        write_atomic(&written.png, &png)?;
        write_atomic(&written.svg, svg.as_bytes())?;
        write_atomic(&written.provenance, sidecar.as_bytes())?;
        Ok(written)
    }
}

/// [`write_atomic`](crate::pipeline::atomic::write_atomic) with the path in the error.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FigureError> {
    crate::pipeline::atomic::write_atomic(path, bytes).map_err(|source| FigureError::Io {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn stamp_takes_the_callers_fields_and_rejects_missing_ones() {
        let v = json!({"instance": "fig2", "fingerprint": "abc", "lineage": [1, 2]});
        let s = ProvenanceStamp::from_value(&v).unwrap();
        assert_eq!(s.instance, "fig2");
        assert_eq!(s.fingerprint, "abc");
        assert_eq!(
            serde_json::from_str::<serde_json::Value>(&s.json).unwrap(),
            v
        );
        for bad in [
            json!({"fingerprint": "abc"}),
            json!({"instance": "fig2", "fingerprint": 3}),
            json!({"instance": "ü", "fingerprint": "abc"}),
            json!({"instance": "", "fingerprint": "abc"}),
        ] {
            assert!(matches!(
                ProvenanceStamp::from_value(&bad),
                Err(FigureError::Provenance(_))
            ));
        }
    }

    #[test]
    fn metadata_goes_right_after_the_svg_tag_and_is_escaped() {
        let stamp = ProvenanceStamp {
            instance: "a<b".into(),
            fingerprint: "f".into(),
            json: "{\"k\":\"<&>\"}".into(),
        };
        let svg = "<?xml version=\"1.0\"?>\n<svg width=\"1\" height=\"1\">\n<rect/>\n</svg>\n";
        let out = insert_metadata(svg, &stamp).unwrap();
        assert!(out.contains("height=\"1\">\n<metadata><swimopt:provenance"));
        assert!(out.contains("instance=\"a&lt;b\""));
        assert!(out.contains("{&quot;k&quot;:&quot;&lt;&amp;&gt;&quot;}"));
        assert!(out.ends_with("<rect/>\n</svg>\n"));
        assert!(insert_metadata("<rect/>", &stamp).is_err());
    }
}
