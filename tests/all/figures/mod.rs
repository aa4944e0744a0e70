//! Figures: data-extraction functions on known input, and rendering to PNG and SVG with the
//! provenance embedded and matching the sidecar (issue 6). Only the embedded font is used.
//! Here: the model-only figures (S4, S9) and the renderer; [`data`]: the figure stages' data
//! extraction on synthetic artefacts; [`pipeline`]: every figure through the pipeline.

mod data;
mod pipeline;

use serde_json::{json, Value};
use std::io::Cursor;
use std::path::{Path, PathBuf};
use swimopt::figures::figs4::{s4_data, FigS4, S4Params};
use swimopt::figures::figs9::{s9_data, FigS9, Optimum, OrganismPoint, S9Params};
use swimopt::figures::output::{KEY_FINGERPRINT, KEY_INSTANCE, KEY_PROVENANCE, SVG_NAMESPACE};
use swimopt::figures::style::SINGLE_PANEL;
use swimopt::figures::{
    model_figures::render_model_figures, render_png, render_svg, Figure, FigureError, FigureOutput,
    ProvenanceStamp,
};

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("swimopt-figures-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn provenance() -> Value {
    json!({
        "instance": "figs4",
        "run_id": "run-20260101-abc",
        "fingerprint": "0123456789abcdef",
        "upstream": [{"stage": "sweep", "fingerprint": "feed"}],
        "note": "ünïcode & <markup> survive"
    })
}

/// The PNG's size, its tEXt chunks and its iTXt chunks as (keyword, text).
type PngText = Vec<(String, String)>;

fn decode_png(bytes: &[u8]) -> ((u32, u32), PngText, PngText) {
    let decoder = png::Decoder::new(Cursor::new(bytes));
    let mut reader = decoder.read_info().expect("PNG header");
    let mut buf = vec![0; reader.output_buffer_size().expect("buffer size")];
    reader.next_frame(&mut buf).expect("PNG image data");
    let info = reader.info();
    let text = info
        .uncompressed_latin1_text
        .iter()
        .map(|c| (c.keyword.clone(), c.text.clone()))
        .collect();
    let itxt = info
        .utf8_text
        .iter()
        .map(|c| (c.keyword.clone(), c.get_text().expect("iTXt text")))
        .collect();
    ((info.width, info.height), text, itxt)
}

fn lookup<'a>(chunks: &'a PngText, key: &str) -> Option<&'a str> {
    chunks
        .iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v.as_str())
}

/// Check one written figure: PNG and SVG valid, of the expected size, with provenance equal to
/// the sidecar's.
fn check_written(dir: &Path, name: &str, size: (u32, u32)) {
    let sidecar: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join(format!("{name}.provenance.json"))).unwrap(),
    )
    .unwrap();
    let instance = sidecar["instance"].as_str().unwrap();
    let fingerprint = sidecar["fingerprint"].as_str().unwrap();

    let png_bytes = std::fs::read(dir.join(format!("{name}.png"))).unwrap();
    let (dims, text, itxt) = decode_png(&png_bytes);
    assert_eq!(dims, size, "{name}.png size");
    assert!(size.0 >= 2000, "print quality");
    assert_eq!(lookup(&text, KEY_INSTANCE), Some(instance));
    assert_eq!(lookup(&text, KEY_FINGERPRINT), Some(fingerprint));
    let embedded: Value = serde_json::from_str(lookup(&itxt, KEY_PROVENANCE).unwrap()).unwrap();
    assert_eq!(embedded, sidecar);

    let svg = std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap();
    let doc = roxmltree::Document::parse(&svg).expect("SVG is well-formed XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    assert_eq!(root.attribute("width"), Some(size.0.to_string().as_str()));
    let first = root.first_element_child().unwrap();
    assert_eq!(first.tag_name().name(), "metadata", "metadata comes first");
    let prov = first.first_element_child().unwrap();
    assert_eq!(prov.tag_name().name(), "provenance");
    assert_eq!(prov.tag_name().namespace(), Some(SVG_NAMESPACE));
    assert_eq!(prov.attribute("instance"), Some(instance));
    assert_eq!(prov.attribute("fingerprint"), Some(fingerprint));
    let embedded: Value = serde_json::from_str(prov.text().unwrap()).unwrap();
    assert_eq!(embedded, sidecar);
    assert!(
        root.descendants()
            .filter(|n| n.has_tag_name("text"))
            .count()
            > 10,
        "{name}.svg has its labels as text"
    );
}

#[test]
fn s4_converges_exponentially_to_round_off() {
    let d = s4_data(&S4Params::default()).unwrap();
    assert_eq!(d.orders.first(), Some(&5));
    assert_eq!(d.orders.last(), Some(&60));
    assert_eq!(d.delta.len(), 5);
    for series in d.delta.iter().chain(&d.maxima) {
        assert_eq!(series.len(), d.orders.len());
        assert!(series.iter().all(|v| v.is_finite() && *v >= 0.0));
    }
    let at = |n: usize| d.orders.iter().position(|&o| o == n).unwrap();
    // Not converged at small N: the fourth derivative still changes by more than 1 %.
    assert!(d.delta[4][at(5)] > 1e-2, "{}", d.delta[4][at(5)]);
    // The first N from which every Δ_χ (χ = ĥ … d⁴ĥ/ds⁴) stays below 1e-6: we find N = 27,
    // i.e. N = 50 of the paper is well converged.
    let converged_from = d
        .orders
        .iter()
        .enumerate()
        .find(|&(i, _)| d.delta.iter().all(|s| s[i..].iter().all(|&v| v < 1e-6)))
        .map(|(_, &n)| n)
        .unwrap();
    assert!((25..=35).contains(&converged_from), "{converged_from}");
    // Round-off floor beyond: ĥ itself stays below 1e-9 for N ≥ 35.
    assert!(d.delta[0][at(35)..].iter().all(|&v| v < 1e-9));
    // max |ĥ|/ĥ_T of the corrected motion at N = 60 is close to the envelope's maximum, 1.
    let m0 = d.maxima[0][at(60)];
    assert!((0.8..1.3).contains(&m0), "{m0}");
    // The derivatives grow with the wavenumber 2π/(λ_b/L): max|ĥ'| ≈ 2π max r.
    assert!(d.maxima[1][at(60)] > 3.0 && d.maxima[4][at(60)] > d.maxima[3][at(60)]);
}

/// A U-optimal organism at Re 3e4 and a COT-optimal one at 2e6 (Fig. S9's overlay points).
fn two_organisms() -> [OrganismPoint; 2] {
    [
        OrganismPoint {
            optimum: Optimum::U,
            re: 3e4,
            c_f: 7.7e-3,
            c_d: 8.5e-3,
        },
        OrganismPoint {
            optimum: Optimum::Cot,
            re: 2e6,
            c_f: 3.9e-3,
            c_d: 4.4e-3,
        },
    ]
}

#[test]
fn s9_series_follow_eq_s11() {
    let [a, b] = two_organisms();
    let organisms = [
        a,
        b,
        OrganismPoint {
            optimum: Optimum::U,
            re: 1e7,
            c_f: 2.9e-3,
            c_d: 3.2e-3,
        },
    ];
    let d = s9_data(&S9Params::default(), &organisms).unwrap();
    let near = |pts: &[(f64, f64)], re: f64| {
        pts.iter()
            .find(|p| (p.0.log10() - re.log10()).abs() < 1e-9)
            .map(|p| p.1)
    };
    let cf = near(&d.friction.laminar, 1e4).unwrap();
    assert!((cf - 1.33e-2).abs() < 1e-15, "{cf}");
    let cf7 = near(&d.friction.turbulent, 1e7).unwrap();
    assert!((cf7 - 0.072 * 1e7f64.powf(-0.2)).abs() < 1e-15);
    // The jump at Re_cr: laminar left limit and turbulent value, both at Re = 5e5.
    let l = *d.friction.laminar.last().unwrap();
    let t = d.friction.turbulent[0];
    assert_eq!((l.0, t.0), (5e5, 5e5));
    assert!((l.1 - 1.33 / 5e5f64.sqrt()).abs() < 1e-15);
    assert!((t.1 - 0.072 * 5e5f64.powf(-0.2)).abs() < 1e-15);
    assert!(
        t.1 > 2.0 * l.1,
        "the turbulent value is about 2.8 times the laminar one"
    );
    assert!(d.friction.laminar.iter().all(|p| p.0 <= 5e5));
    assert!(d.friction.turbulent.iter().all(|p| p.0 >= 5e5));
    assert_eq!(d.friction.laminar[0].0, 1e2);
    assert!((d.friction.turbulent.last().unwrap().0 / 1e9 - 1.0).abs() < 1e-12);
    // C_D for D_L = 0.1 at Re = 1e4.
    let (dl, b) = &d.drag[0];
    assert_eq!(*dl, 0.1);
    let cd = near(&b.laminar, 1e4).unwrap();
    let factor = 1.0 + 1.5 * 0.1f64.powf(1.5) + 7.0 * 0.1f64.powi(3);
    assert!((cd - 1.33e-2 * factor).abs() < 1e-15);
    assert_eq!(d.drag.len(), 3);
    // Organisms are split by optimum, order kept.
    assert_eq!(d.u_opt.len(), 2);
    assert_eq!(d.cot_opt, vec![organisms[1]]);
    assert_eq!(d.u_opt[1].re, 1e7);
    // The lines widen to whole decades around organisms outside the default range.
    let small = OrganismPoint {
        optimum: Optimum::Cot,
        re: 27.0,
        c_f: 0.25,
        c_d: 0.28,
    };
    let w = s9_data(&S9Params::default(), &[small]).unwrap();
    assert_eq!(w.params.re_min, 10.0);
    assert_eq!(w.friction.laminar[0].0, 10.0);
    assert_eq!(w.params.re_max, 1e9);
}

#[test]
fn model_figures_render_with_provenance_matching_the_sidecar() {
    let dir = temp_dir("model");
    let written = render_model_figures(&dir, &provenance()).unwrap();
    let names: Vec<String> = written
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "figs4.png",
            "figs4.svg",
            "figs4.provenance.json",
            "figs9.png",
            "figs9.svg",
            "figs9.provenance.json"
        ]
    );
    for name in ["figs4", "figs9"] {
        check_written(&dir, name, SINGLE_PANEL);
    }
    // Atomic writes leave no temporary files behind.
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn s9_with_organisms_renders_in_memory_and_bad_provenance_writes_nothing() {
    let organisms = two_organisms();
    let fig = FigS9::new(s9_data(&S9Params::default(), &organisms).unwrap());
    let stamp = ProvenanceStamp::from_value(&provenance()).unwrap();
    let png_bytes = render_png(&fig, &stamp).unwrap();
    let (dims, text, _) = decode_png(&png_bytes);
    assert_eq!(dims, SINGLE_PANEL);
    assert_eq!(lookup(&text, KEY_INSTANCE), Some("figs4"));
    let svg = render_svg(&fig, &stamp).unwrap();
    roxmltree::Document::parse(&svg).unwrap();
    // Two more legend rows per optimum than without organisms.
    let plain = render_svg(
        &FigS9::new(s9_data(&S9Params::default(), &[]).unwrap()),
        &stamp,
    )
    .unwrap();
    assert!(svg.matches("<text").count() > plain.matches("<text").count());

    let dir = temp_dir("bad");
    let fig4 = FigS4::new(s4_data(&S4Params::default()).unwrap());
    let err = FigureOutput::new(&dir)
        .write(&fig4, &json!({"instance": "r"}))
        .unwrap_err();
    assert!(matches!(err, FigureError::Provenance(_)), "{err}");
    assert!(!dir.exists(), "nothing is written for a bad provenance");
}

/// A synthetic 3 × 2 panel figure in the style of Fig. 2, exercising every style helper that
/// the later figure modules use (band, circles, stars, dashed and thin lines, tags, legends).
struct GridDemo;

impl swimopt::figures::Figure for GridDemo {
    fn name(&self) -> &str {
        "grid_demo"
    }
    fn size(&self) -> (u32, u32) {
        let (w, h) = swimopt::figures::style::grid_size(3, 2);
        (w, h + swimopt::figures::style::legend_strip_height(2))
    }
    fn draw<DB: plotters::prelude::DrawingBackend>(
        &self,
        root: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), FigureError> {
        use swimopt::figures::style::*;
        let masses: Vec<f64> = (0..=36)
            .map(|i| 10f64.powf(-3.0 + 0.25 * i as f64))
            .collect();
        let labels = [
            "Re",
            "U [m s^{-1}]",
            "COT [J kg^{-1} m^{-1}]",
            "T [s]",
            "h_{T}/L",
            "μ_{max}",
        ];
        let (strip, grid) = root.split_vertically(legend_strip_height(2));
        let mut entries = Vec::new();
        for (i, area) in panel_grid(&grid, 3, 2).iter().enumerate() {
            let law = |a: f64, b: f64| -> Vec<(f64, f64)> {
                masses.iter().map(|&m| (m, a * m.powf(b))).collect()
            };
            let (lo, hi) = (
                law(0.5, 0.25 + 0.05 * i as f64),
                law(1.0, 0.25 + 0.05 * i as f64),
            );
            let x = Axis::log_decades("m [kg]", -3, 6)?;
            let y = Axis::log_covering(labels[i], lo.iter().chain(&hi).map(|p| p.1))?;
            let mut p = Panel::new(area, x, y)?;
            p.band(&lo, &hi, PARETO_BAND, Some("range of Π(m)"))?;
            p.markers(
                &hi,
                Marker::new(MarkerShape::FilledCircle, U_OPT),
                Some("U-opt"),
            )?;
            p.markers(
                &lo,
                Marker::new(MarkerShape::FilledCircle, COT_OPT),
                Some("COT-opt"),
            )?;
            p.line(
                &law(0.7, 0.3),
                LineStyle::solid(CP_M),
                Some("C_{P}^{M}-opt"),
            )?;
            p.line(
                &law(0.6, 0.3),
                LineStyle::solid(CP_T),
                Some("C_{P}^{T}-opt"),
            )?;
            p.vline(1.0, LineStyle::dashed(U_OPT), Some("(R_{T})_{U-opt}"))?;
            p.markers(
                &law(0.8, 0.3)[4..8],
                Marker::new(MarkerShape::Star, FISH),
                Some("fish"),
            )?;
            p.markers(
                &law(0.8, 0.3)[28..32],
                Marker::new(MarkerShape::Star, CETACEAN),
                Some("cetaceans"),
            )?;
            if i == 0 {
                entries = p.legend_entries().to_vec();
            }
            panel_tag(area, i)?;
        }
        legend_strip(&strip, &entries)
    }
}

#[test]
fn a_multi_panel_figure_renders_at_its_grid_size() {
    let stamp = ProvenanceStamp::from_value(&provenance()).unwrap();
    let (dims, _, itxt) = decode_png(&render_png(&GridDemo, &stamp).unwrap());
    assert_eq!(dims, GridDemo.size());
    assert!(lookup(&itxt, KEY_PROVENANCE).is_some());
    let svg = render_svg(&GridDemo, &stamp).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let texts: Vec<String> = doc
        .descendants()
        .filter(|n| n.has_tag_name("text"))
        .filter_map(|n| n.text().map(str::to_string))
        .collect();
    for tag in ["(a)", "(f)", "10⁻³", "10⁶", "μ", "fish"] {
        assert!(texts.iter().any(|t| t.contains(tag)), "{tag} in {texts:?}");
    }
    // To look at it: SWIMOPT_FIGURE_DUMP=<dir> cargo test --release --test figures multi_panel
    if let Some(dir) = std::env::var_os("SWIMOPT_FIGURE_DUMP") {
        FigureOutput::new(Path::new(&dir))
            .write(&GridDemo, &provenance())
            .unwrap();
    }
}
