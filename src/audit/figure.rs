//! The instance fingerprint embedded in a figure file (the provenance contract, docs/audit.md):
//! PNG `tEXt` (or `iTXt`) chunk `swimopt:fingerprint`, read with the `png` crate; SVG element
//! `<swimopt:provenance xmlns:swimopt="urn:swimopt:provenance" fingerprint="…">` inside
//! `<metadata>`, read with `roxmltree` (a `<metadata>` whose text is a JSON object with a
//! `fingerprint` field is accepted too).

use super::AuditError;
use std::path::Path;

/// PNG text keyword of the figure instance's fingerprint.
pub const KEY_FINGERPRINT: &str = "swimopt:fingerprint";
/// PNG text keyword of the figure instance's id.
pub const KEY_INSTANCE: &str = "swimopt:instance";
/// XML namespace of the SVG provenance element.
pub const SVG_NAMESPACE: &str = "urn:swimopt:provenance";

/// What a figure file says about itself.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FigureStamp {
    /// The figure instance's fingerprint.
    pub fingerprint: String,
    /// Its instance id, when embedded.
    pub instance: Option<String>,
}

/// Largest SVG file read for its stamp \[bytes\] (the study's figures are below 1 MB).
pub const MAX_SVG_BYTES: u64 = 64 << 20;

/// Read the stamp of a PNG or SVG file (by content, not by extension). Only a PNG's chunks up to
/// its image data are read, and an SVG only if it starts like XML and is at most
/// [`MAX_SVG_BYTES`]: `provenance` of a 3 GB file that is neither reads a few bytes of it.
pub fn read_stamp(path: &Path) -> Result<FigureStamp, AuditError> {
    use std::io::Read;
    let io = super::io_err(path);
    let err = |message: String| AuditError::Figure {
        path: path.display().to_string(),
        message,
    };
    let mut file = std::fs::File::open(path).map_err(super::io_err(path))?;
    let mut head = Vec::with_capacity(512);
    (&mut file)
        .take(512)
        .read_to_end(&mut head)
        .map_err(super::io_err(path))?;
    let not_figure = || err("not a figure file (neither a PNG nor an SVG)".into());
    let stamp = if head.starts_with(b"\x89PNG\r\n\x1a\n") {
        let file = std::fs::File::open(path).map_err(super::io_err(path))?;
        png_stamp_from(std::io::BufReader::new(file)).map_err(err)?
    } else {
        let start = String::from_utf8_lossy(&head);
        let start = start.trim_start_matches('\u{feff}').trim_start();
        if !start.starts_with('<') {
            return Err(not_figure());
        }
        let len = file.metadata().map_err(super::io_err(path))?.len();
        if len > MAX_SVG_BYTES {
            return Err(err(format!(
                "not a figure file: {len} bytes, more than any SVG figure ({MAX_SVG_BYTES})"
            )));
        }
        let mut bytes = head;
        file.read_to_end(&mut bytes).map_err(io)?;
        let text = std::str::from_utf8(&bytes).map_err(|_| not_figure())?;
        svg_stamp(text).map_err(err)?
    };
    if !is_hex(&stamp.fingerprint) {
        return Err(AuditError::Figure {
            path: path.display().to_string(),
            message: format!("embedded fingerprint {:?} is not hex", stamp.fingerprint),
        });
    }
    Ok(stamp)
}

fn is_hex(s: &str) -> bool {
    !s.is_empty() && s.chars().all(|c| c.is_ascii_hexdigit())
}

/// The stamp of PNG bytes.
pub fn png_stamp(bytes: &[u8]) -> Result<FigureStamp, String> {
    png_stamp_from(std::io::Cursor::new(bytes))
}

/// The stamp of a PNG read from `r` (only up to its image data).
fn png_stamp_from<R: std::io::BufRead + std::io::Seek>(r: R) -> Result<FigureStamp, String> {
    let dec = png::Decoder::new(r);
    let reader = dec
        .read_info()
        .map_err(|e| format!("not a readable PNG: {e}"))?;
    let info = reader.info();
    let mut fields: Vec<(String, String)> = info
        .uncompressed_latin1_text
        .iter()
        .map(|c| (c.keyword.clone(), c.text.clone()))
        .collect();
    for c in &info.utf8_text {
        if let Ok(t) = c.get_text() {
            fields.push((c.keyword.clone(), t));
        }
    }
    let get = |k: &str| {
        fields
            .iter()
            .find(|(key, _)| key == k)
            .map(|(_, v)| v.clone())
    };
    let fingerprint = get(KEY_FINGERPRINT).ok_or_else(|| {
        format!(
            "the PNG has no `{KEY_FINGERPRINT}` text chunk (not written by a swimopt figure stage)"
        )
    })?;
    Ok(FigureStamp {
        fingerprint: fingerprint.trim().to_string(),
        instance: get(KEY_INSTANCE),
    })
}

/// The stamp of an SVG document.
pub fn svg_stamp(text: &str) -> Result<FigureStamp, String> {
    let doc = roxmltree::Document::parse(text).map_err(|e| format!("not a readable SVG: {e}"))?;
    for n in doc.descendants().filter(|n| n.is_element()) {
        if n.tag_name().name() == "provenance" && n.tag_name().namespace() == Some(SVG_NAMESPACE) {
            let fp = n
                .attribute("fingerprint")
                .ok_or("the swimopt:provenance element has no `fingerprint` attribute")?;
            return Ok(FigureStamp {
                fingerprint: fp.to_string(),
                instance: n.attribute("instance").map(str::to_string),
            });
        }
    }
    for n in doc
        .descendants()
        .filter(|n| n.is_element() && n.tag_name().name() == "metadata")
    {
        let t: String = n
            .descendants()
            .filter(|d| d.is_text())
            .filter_map(|d| d.text())
            .collect();
        if let Ok(v) = serde_json::from_str::<serde_json::Value>(t.trim()) {
            if let Some(fp) = v.get("fingerprint").and_then(|f| f.as_str()) {
                return Ok(FigureStamp {
                    fingerprint: fp.to_string(),
                    instance: v
                        .get("instance")
                        .and_then(|i| i.as_str())
                        .map(str::to_string),
                });
            }
        }
    }
    Err(format!(
        "the SVG has no <swimopt:provenance fingerprint=…> element in namespace {SVG_NAMESPACE}"
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn png_with(chunks: &[(&str, &str)]) -> Vec<u8> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, 1, 1);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            for (k, v) in chunks {
                enc.add_text_chunk(k.to_string(), v.to_string()).unwrap();
            }
            enc.add_itxt_chunk("swimopt:provenance".into(), "{}".into())
                .unwrap();
            let mut w = enc.write_header().unwrap();
            w.write_image_data(&[1, 2, 3]).unwrap();
        }
        out
    }

    #[test]
    fn a_png_text_chunk_gives_the_fingerprint() {
        let b = png_with(&[(KEY_FINGERPRINT, "ab12"), (KEY_INSTANCE, "fig2")]);
        let s = png_stamp(&b).unwrap();
        assert_eq!(s.fingerprint, "ab12");
        assert_eq!(s.instance.as_deref(), Some("fig2"));
        let e = png_stamp(&png_with(&[("Software", "x")])).unwrap_err();
        assert!(e.contains(KEY_FINGERPRINT), "{e}");
    }

    #[test]
    fn the_svg_provenance_element_gives_the_fingerprint() {
        let svg = format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\"><metadata><swimopt:provenance \
             xmlns:swimopt=\"{SVG_NAMESPACE}\" instance=\"fig2\" fingerprint=\"cd34\">\
             {{&quot;a&quot;:1}}</swimopt:provenance></metadata><rect/></svg>"
        );
        let s = svg_stamp(&svg).unwrap();
        assert_eq!(s.fingerprint, "cd34");
        assert_eq!(s.instance.as_deref(), Some("fig2"));
        // The same element in another namespace is not ours.
        let other = svg.replace(SVG_NAMESPACE, "urn:other");
        assert!(svg_stamp(&other).is_err());
        let json = "<svg><metadata>{\"fingerprint\":\"ef56\"}</metadata></svg>";
        assert_eq!(svg_stamp(json).unwrap().fingerprint, "ef56");
        assert!(svg_stamp("<svg><rect/></svg>").is_err());
    }
}
