//! Figures: data-extraction functions on known input, and rendering to PNG and SVG with the
//! provenance embedded and matching the sidecar (issue 6). Only the embedded font is used.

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

// ---------------------------------------------------------------------------------------------
// The figure stages (issue 6): data extraction on synthetic artefacts, and every figure
// rendered through the pipeline on the `test` profile.

use polars::prelude::*;
use std::collections::BTreeMap;
use swimopt::figures::empirical::{EmpiricalPoint, Group, PowerLaw, Relations};
use swimopt::figures::fig2::{
    alternative_optima, mass_axis_data, AlternativeOptima, MassAxisInputs, Transition, FIG2_PANELS,
};
use swimopt::figures::stage::{front_table, FrontTable};
use swimopt::pipeline::{Artefacts, InstanceSpec};

/// A `front[m]` table with the given columns (rows by ascending U).
fn front(m: f64, cols: &[(&str, Vec<f64>)]) -> FrontTable {
    let columns: BTreeMap<String, Vec<f64>> = cols
        .iter()
        .map(|(k, v)| (k.to_string(), v.clone()))
        .collect();
    let u = &columns["U"];
    let cot = &columns["COT"];
    let argmax = (0..u.len()).max_by(|&a, &b| u[a].total_cmp(&u[b]));
    let argmin = (0..cot.len()).min_by(|&a, &b| cot[a].total_cmp(&cot[b]));
    FrontTable {
        m,
        columns,
        u_opt: argmax,
        cot_opt: argmin,
    }
}

fn artefacts(id: &str, kind: &str, m: f64, frames: Vec<(&str, DataFrame)>) -> Artefacts {
    let mut spec = InstanceSpec::new(kind, &[]).value("m", m);
    spec.id = id.to_string();
    Artefacts {
        spec,
        fingerprint: "f".into(),
        frames: frames
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect(),
        json: BTreeMap::new(),
    }
}

#[test]
fn front_table_marks_the_flagged_optima() {
    let df = df!(
        "U" => [0.1, 0.2, 0.3],
        "COT" => [0.5, 0.7, 0.9],
        "Re" => [1e4, 2e4, 3e4],
        "u_opt" => [false, false, true],
        "cot_opt" => [true, false, false],
    )
    .unwrap();
    let a = artefacts("front[m=1]", "front", 1.0, vec![("front", df)]);
    let t = front_table(&a, &["Re"]).unwrap();
    assert_eq!(
        (t.m, t.len(), t.u_opt, t.cot_opt),
        (1.0, 3, Some(2), Some(0))
    );
    assert_eq!(t.at("Re", t.u_opt), 3e4);
    assert!(front_table(&a, &["no_such"]).is_err());
}

#[test]
fn mass_axis_series_are_the_band_the_optima_and_the_overlays() {
    // Two masses; U is not monotone in COT's order, so argmax U ≠ last row of COT.
    let fronts = vec![
        front(
            1.0,
            &[
                ("U", vec![0.2, 0.5, 0.4]),
                ("COT", vec![0.3, 0.6, 0.9]),
                ("Re", vec![2e4, 5e4, 4e4]),
                ("T", vec![1.0, 0.5, 0.7]),
                ("hT_total_over_L", vec![0.1, 0.2, 0.15]),
                ("mu_max", vec![0.3, 0.9, 0.5]),
            ],
        ),
        front(
            100.0,
            &[
                ("U", vec![1.0, 2.0]),
                ("COT", vec![0.1, 0.2]),
                ("Re", vec![1e6, 2e6]),
                ("T", vec![2.0, 1.0]),
                ("hT_total_over_L", vec![0.05, f64::NAN]),
                ("mu_max", vec![0.5, 1.0]),
            ],
        ),
    ];
    let alternatives = vec![AlternativeOptima {
        m: 1.0,
        optima: BTreeMap::from([(
            "C_P_M".to_string(),
            BTreeMap::from([("U".to_string(), 0.33)]),
        )]),
    }];
    let empirical = vec![
        EmpiricalPoint {
            group: Group::Fish,
            species: "a".into(),
            source: "s".into(),
            m: 0.5,
            mass_from_length: false,
            quantity: "U",
            value: 0.7,
        },
        EmpiricalPoint {
            group: Group::Cetacean,
            species: "b".into(),
            source: "s".into(),
            m: 200.0,
            mass_from_length: true,
            quantity: "U",
            value: 2.0,
        },
    ];
    let relations = Relations {
        power: vec![PowerLaw {
            quantity: "U".into(),
            variable: "m".into(),
            prefactor: 0.5,
            exponent: 0.27,
            source: "s".into(),
        }],
        frequency: vec![],
    };
    let rt = Transition {
        m_lo: 1.0,
        m_hi: 10.0,
    };
    let d = mass_axis_data(MassAxisInputs {
        panels: &FIG2_PANELS,
        fronts: &fronts,
        alternatives: &alternatives,
        rt_u: Some(rt),
        rt_cot: None,
        empirical: &empirical,
        relations: &relations,
        m_range: [1e-3, 1e6],
        re_cr: Some(5e5),
    })
    .unwrap();
    let panel = |q: &str| d.panels.iter().find(|p| p.quantity == q).unwrap();
    let u = panel("U");
    assert_eq!(u.band, vec![(1.0, 0.2, 0.5), (100.0, 1.0, 2.0)]);
    assert_eq!(u.u_opt, vec![(1.0, 0.5), (100.0, 2.0)], "argmax U");
    assert_eq!(u.cot_opt, vec![(1.0, 0.2), (100.0, 1.0)], "argmin COT");
    assert_eq!(u.cp_m, vec![(1.0, 0.33)]);
    assert!(u.cp_t.is_empty());
    assert_eq!(u.fish, vec![(0.5, 0.7)]);
    assert_eq!(u.cetacean, vec![(200.0, 2.0)]);
    assert_eq!(u.laws.len(), 1);
    for &(m, v) in &u.laws[0].points {
        assert!(
            (v - 0.5 * m.powf(0.27)).abs() <= 1e-12 * v,
            "U law at m = {m}"
        );
    }
    // The T panel follows the other optimum's row: the U-optimal T is that of argmax U.
    assert_eq!(panel("T").u_opt, vec![(1.0, 0.5), (100.0, 1.0)]);
    // NaN is left out of the band.
    assert_eq!(panel("hT_total_over_L").band[1], (100.0, 0.05, 0.05));
    assert_eq!(panel("Re").reference.as_ref().map(|r| r.0), Some(5e5));
    assert!(panel("U").reference.is_none());
    assert_eq!(d.rt_u, Some(rt));
    // A range that is not a range is an error, not a panic.
    let bad = MassAxisInputs {
        panels: &FIG2_PANELS,
        fronts: &fronts,
        alternatives: &[],
        rt_u: None,
        rt_cot: None,
        empirical: &[],
        relations: &relations,
        m_range: [1.0, 1.0],
        re_cr: None,
    };
    assert!(mass_axis_data(bad).is_err());
}

#[test]
fn alternative_optima_are_read_by_objective() {
    let df = df!(
        "objective" => ["C_P_M", "C_P_T"],
        "U" => [0.1, 0.2],
        "COT" => [1.0, 2.0],
    )
    .unwrap();
    let a = artefacts(
        "alternatives[m=1]",
        "alternatives",
        1.0,
        vec![("optima", df)],
    );
    let o = alternative_optima(&a, &["U", "COT"]).unwrap();
    assert_eq!(o.optima["C_P_T"]["COT"], 2.0);
    assert_eq!(o.optima["C_P_M"]["U"], 0.1);
}

#[test]
fn fig3_envelopes_reach_the_tail_amplitude() {
    use swimopt::figures::fig3::fig3_data;
    let f = front(
        1.0,
        &[
            ("U", vec![0.1, 0.2]),
            ("COT", vec![0.5, 0.9]),
            ("hT_param_over_L", vec![0.1, 0.2]),
            ("R0", vec![0.4, 0.3]),
            ("R1", vec![0.45, 0.25]),
        ],
    );
    let d = fig3_data(&[f], &[1.0]).unwrap();
    let (u, c) = (&d[0].u_opt, &d[0].cot_opt);
    // r(L) = ĥ_T (Σ R_n = 1) and r(0) = ĥ_T (1 − 2 R1) (MODEL.md C3).
    assert!((u.last().unwrap().1 - 0.2).abs() < 1e-12);
    assert!((u[0].1 - 0.2 * (1.0 - 0.5)).abs() < 1e-12);
    assert!((c.last().unwrap().1 - 0.1).abs() < 1e-12);
    assert!((c[0].1 - 0.1 * (1.0 - 0.9)).abs() < 1e-12);
    assert!(fig3_data(&[], &[1.0]).is_err());
}

#[test]
fn fig4_picks_shapes_by_rank_and_scales_them_by_the_allometric_length() {
    use swimopt::figures::fig4::{allometric_length, fig4_data};
    let n = 7;
    let lin = |a: f64, b: f64| (0..n).map(|i| a + b * i as f64).collect::<Vec<f64>>();
    let la = allometric_length(10.0);
    let f = front(
        10.0,
        &[
            ("U", lin(0.1, 0.1)),
            ("COT", lin(0.2, 0.05)),
            ("U_norm", lin(0.5, 0.05)),
            ("L", vec![2.0 * la; n]),
            ("D_over_L", vec![0.1; n]),
            ("B_over_L", vec![0.1; n]),
            ("C0", vec![0.0; n]),
            ("C1", vec![0.0; n]),
            ("C2", vec![0.0; n]),
        ],
    );
    let d = fig4_data(&[f], &[10.0], 3).unwrap();
    let rows: Vec<usize> = d[0].shapes.iter().map(|s| s.row).collect();
    assert_eq!(rows, vec![0, 3, 6], "COT-optimal first, U-optimal last");
    let s = &d[0].shapes[2];
    assert!((s.u - 0.7).abs() < 1e-12);
    assert!((s.length_ratio - 2.0).abs() < 1e-12);
    // d(L) = D = 0.1 L, drawn in units of L_a: 0.2 at x = 2 L_a.
    let tail = s.side.last().unwrap();
    assert!((tail.0 - 2.0).abs() < 1e-12 && (tail.1 - 0.2).abs() < 1e-12);
    assert!(s.top.last().unwrap().1.abs() < 1e-3, "b(L) ≈ 0");
}

#[test]
fn fig5_panels_follow_the_species_filter_and_match_observed_speeds() {
    use swimopt::figures::fig5::{fig5_data, Match};
    let m = |o: &str, sp: &str| Match {
        outline: o.into(),
        species: sp.into(),
        s: 0.9,
        m: 1.0,
        m_lo: 0.3,
        m_hi: 3.0,
        u: 0.5,
    };
    let matches = vec![m("a1", "Skipjack tuna"), m("b1", "Atlantic cod")];
    let profiles = vec![
        ("a1".to_string(), 0.0, 0.0, 0.0),
        ("a1".to_string(), 1.0, 0.1, 0.2),
        ("b1".to_string(), 0.5, 0.3, 0.3),
    ];
    let lit = vec![EmpiricalPoint {
        group: Group::Fish,
        species: "skipjack tuna".into(),
        source: "Yuen".into(),
        m: 3.0,
        mass_from_length: true,
        quantity: "U",
        value: 1.4,
    }];
    let all = fig5_data(&matches, &profiles, &[], &lit).unwrap();
    assert_eq!(all.len(), 2);
    assert_eq!(all[0].outline, vec![(0.0, 0.0), (1.0, 0.1)]);
    assert_eq!(all[0].predicted, vec![(0.0, 0.0), (1.0, 0.2)]);
    assert_eq!(all[0].observed_u, vec![(1.4, "Yuen".to_string())]);
    assert!(all[1].observed_u.is_empty());
    let cod = fig5_data(&matches, &profiles, &["Atlantic cod".into()], &lit).unwrap();
    assert_eq!(cod.len(), 1);
    assert_eq!(cod[0].m.outline, "b1");
    assert!(fig5_data(&matches, &profiles, &["whale".into()], &lit).is_err());
}

#[test]
fn s6_finds_the_ends_and_the_non_convexity() {
    use swimopt::figures::figs6::s6_data;
    let convex = front(
        1.0,
        &[("U", vec![1.0, 2.0, 3.0]), ("COT", vec![1.0, 1.2, 2.0])],
    );
    let d = s6_data(&convex).unwrap();
    assert_eq!((d.cot_opt, d.u_opt), (Some((1.0, 1.0)), Some((3.0, 2.0))));
    assert!(!d.non_convex);
    let bulge = front(
        1.0,
        &[("U", vec![1.0, 2.0, 3.0]), ("COT", vec![1.0, 1.8, 2.0])],
    );
    assert!(s6_data(&bulge).unwrap().non_convex);
}

#[test]
fn s8_keeps_each_generations_feasible_non_dominated_members() {
    use swimopt::figures::figs8::{s8_data, Sample};
    let s = |g, u, cot, feasible| Sample {
        generation: g,
        u,
        cot,
        feasible,
    };
    let samples = [
        s(1, 1.0, 1.0, true),
        s(1, 0.5, 2.0, true),  // dominated
        s(1, 2.0, 0.5, false), // infeasible
        s(10, 2.0, 1.5, true),
        s(10, 1.0, 0.8, true),
        s(4, 1.0, 1.0, false),
    ];
    let hv = BTreeMap::from([(1u64, vec![(0.0, 1.0), (10.0, 2.0)])]);
    let d = s8_data(1.0, &samples, hv.clone());
    assert_eq!(d.fronts.keys().copied().collect::<Vec<_>>(), vec![1, 10]);
    assert_eq!(d.fronts[&1], vec![(1.0, 1.0)]);
    assert_eq!(d.fronts[&10], vec![(1.0, 0.8), (2.0, 1.5)]);
    assert_eq!(d.hypervolume, hv);
}

#[test]
fn s9_organisms_are_the_two_optima_of_each_front() {
    use swimopt::figures::figs9::organisms;
    let f = front(
        1.0,
        &[
            ("U", vec![0.1, 0.2]),
            ("COT", vec![0.5, 0.9]),
            ("Re", vec![1e4, 2e4]),
            ("C_f", vec![0.01, 0.009]),
            ("C_D", vec![0.012, 0.011]),
        ],
    );
    let o = organisms(&[f]);
    assert_eq!(o.len(), 2);
    assert_eq!((o[0].optimum, o[0].re, o[0].c_d), (Optimum::U, 2e4, 0.011));
    assert_eq!((o[1].optimum, o[1].re, o[1].c_f), (Optimum::Cot, 1e4, 0.01));
}

/// A temporary project: the repository's pipeline.yaml and a copy of its data/.
fn figure_project() -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    std::fs::copy(root.join("pipeline.yaml"), d.path().join("pipeline.yaml")).unwrap();
    copy_dir(&root.join("data"), &d.path().join("data"));
    d
}

fn copy_dir(src: &Path, dst: &Path) {
    std::fs::create_dir_all(dst).unwrap();
    for e in std::fs::read_dir(src).unwrap().flatten() {
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &dst.join(e.file_name()));
        } else {
            std::fs::copy(e.path(), dst.join(e.file_name())).unwrap();
        }
    }
}

fn swimopt(dir: &Path, args: &[&str]) {
    crate::harness::ok_in(dir, args);
}

const FIGURES: [&str; 9] = [
    "fig2", "fig3", "fig4", "fig5", "figs12", "figs4", "figs6", "figs8", "figs9",
];

fn sha256(bytes: &[u8]) -> String {
    use sha2::Digest;
    hex::encode(sha2::Sha256::digest(bytes))
}

/// Remove the run-specific timings the sidecar adds to each lineage entry.
fn without_timings(lineage: &Value) -> Value {
    let mut v = lineage.clone();
    for e in v.as_array_mut().unwrap() {
        let o = e.as_object_mut().unwrap();
        o.remove("wall_s");
        o.remove("cpu_s");
    }
    v
}

#[test]
fn every_figure_renders_through_the_pipeline_with_provenance_matching_the_sidecar() {
    use swimopt::figures::style::{grid_size, legend_strip_height};
    let p = figure_project();
    swimopt(p.path(), &["run", "--profile", "test", "-q"]);
    let dir = p.path().join("figures/test");
    let expected: BTreeMap<&str, (u32, u32)> = BTreeMap::from([
        ("fig2", {
            let (w, h) = grid_size(3, 2);
            (w, h + legend_strip_height(2))
        }),
        ("figs12", {
            let (w, h) = grid_size(3, 2);
            (w, h + legend_strip_height(2))
        }),
        ("fig3", {
            // Two masses in the test profile: one row.
            let (w, h) = grid_size(1, 2);
            (w, h + legend_strip_height(1))
        }),
        // figures.width_px × height_px of pipeline.yaml.
        ("figs4", (2400, 1600)),
        ("figs6", (2400, 1600)),
        ("figs9", (2400, 1600)),
        ("figs8", (4800, 1800)),
    ]);
    let mut store_fingerprints = BTreeMap::new();
    for name in FIGURES {
        let sidecar: Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join(format!("{name}.provenance.json"))).unwrap(),
        )
        .unwrap();
        let fp = sidecar["fingerprint"].as_str().unwrap().to_string();
        assert_eq!(sidecar["instance"], name);
        assert_eq!(sidecar["figure"], name);
        assert_eq!(sidecar["profile"], "test");
        assert!(sidecar["run_id"].as_str().is_some_and(|r| !r.is_empty()));
        for key in [
            "config_hash",
            "cargo_lock_sha256",
            "code_fingerprint",
            "swimopt_version",
        ] {
            assert!(
                sidecar[key].as_str().is_some_and(|v| !v.is_empty()),
                "{name}: {key}"
            );
        }
        let png = std::fs::read(dir.join(format!("{name}.png"))).unwrap();
        let svg = std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap();
        assert_eq!(sidecar["files"][format!("{name}.png")], sha256(&png));
        assert_eq!(
            sidecar["files"][format!("{name}.svg")],
            sha256(svg.as_bytes())
        );

        let (dims, text, itxt) = decode_png(&png);
        assert!(dims.0 >= 2000, "{name}: print quality ({dims:?})");
        if let Some(&size) = expected.get(name) {
            assert_eq!(dims, size, "{name}.png size");
        }
        assert_eq!(lookup(&text, KEY_FINGERPRINT), Some(fp.as_str()), "{name}");
        assert_eq!(lookup(&text, KEY_INSTANCE), Some(name));
        assert!(
            lookup(&text, "swimopt:run_id").is_none(),
            "no run id in the image"
        );
        let embedded: Value = serde_json::from_str(lookup(&itxt, KEY_PROVENANCE).unwrap()).unwrap();
        assert_eq!(embedded["fingerprint"], sidecar["fingerprint"]);
        assert_eq!(embedded["code_fingerprint"], sidecar["code_fingerprint"]);
        assert_eq!(
            embedded["lineage"],
            without_timings(&sidecar["lineage"]),
            "{name}"
        );
        assert!(!embedded["lineage"].as_array().unwrap().is_empty() || name == "figs4");

        let doc = roxmltree::Document::parse(&svg).expect("SVG is well-formed XML");
        let root = doc.root_element();
        assert_eq!(root.attribute("width"), Some(dims.0.to_string().as_str()));
        assert_eq!(root.attribute("height"), Some(dims.1.to_string().as_str()));
        let prov = root
            .first_element_child()
            .and_then(|m| m.first_element_child())
            .unwrap();
        assert_eq!(prov.tag_name().namespace(), Some(SVG_NAMESPACE));
        assert_eq!(prov.attribute("fingerprint"), Some(fp.as_str()));
        assert_eq!(prov.attribute("instance"), Some(name));
        let in_svg: Value = serde_json::from_str(prov.text().unwrap()).unwrap();
        assert_eq!(
            in_svg, embedded,
            "{name}: PNG and SVG carry the same provenance"
        );
        // The store holds the instance under the fingerprint the image names.
        assert!(p
            .path()
            .join(format!(".swimopt/objects/{fp}/manifest.json"))
            .exists());
        store_fingerprints.insert(name, (fp, sha256(&png)));
    }
    // Lineage of fig2: every front, alternatives and the allometry, with data hashes of the
    // overlays in the figure's own entry.
    let fig2: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("fig2.provenance.json")).unwrap())
            .unwrap();
    let ids: Vec<&str> = fig2["lineage"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["id"].as_str().unwrap())
        .collect();
    for id in [
        "front[m=0.01]",
        "front[m=1]",
        "alternatives[m=1]",
        "allometry",
        "sweep[m=1,seed=1]",
    ] {
        assert!(ids.contains(&id), "{id} in {ids:?}");
    }
    let lit = std::fs::read(p.path().join("data/swimming_literature_summary.csv")).unwrap();
    assert_eq!(
        fig2["data"]["data/swimming_literature_summary.csv"],
        sha256(&lit)
    );

    // The generated README lists every figure.
    let readme = std::fs::read_to_string(dir.join("README.md")).unwrap();
    for name in FIGURES {
        assert!(
            readme.contains(&format!("({name}.png)")),
            "{name} in README"
        );
    }
    assert!(readme.contains("Where our data differ from the paper's"));

    // A fresh project gives bit-identical images (nothing run-specific inside them), and a
    // data change reruns exactly the figures that read it.
    let q = figure_project();
    swimopt(q.path(), &["run", "--profile", "test", "-q"]);
    for name in FIGURES {
        let png = std::fs::read(q.path().join(format!("figures/test/{name}.png"))).unwrap();
        assert_eq!(
            sha256(&png),
            store_fingerprints[name].1,
            "{name}.png is deterministic"
        );
    }
    let rel = q.path().join("data/empirical_relations.csv");
    let mut text = std::fs::read_to_string(&rel).unwrap();
    text.push('\n');
    std::fs::write(&rel, text).unwrap();
    swimopt(q.path(), &["run", "--profile", "test", "-q"]);
    for name in FIGURES {
        let sidecar: Value = serde_json::from_str(
            &std::fs::read_to_string(
                q.path()
                    .join(format!("figures/test/{name}.provenance.json")),
            )
            .unwrap(),
        )
        .unwrap();
        let changed = sidecar["fingerprint"].as_str().unwrap() != store_fingerprints[name].0;
        assert_eq!(changed, name == "fig2" || name == "figs12", "{name}");
    }
}

#[test]
fn no_system_font_is_linked() {
    // The font is compiled in: the dependency tree has no font-kit/fontconfig/freetype.
    let lock = include_str!("../../Cargo.lock");
    for forbidden in [
        "font-kit",
        "yeslogic-fontconfig",
        "freetype",
        "servo-fontconfig",
    ] {
        assert!(
            !lock.contains(&format!("name = \"{forbidden}")),
            "{forbidden} in Cargo.lock"
        );
    }
}
