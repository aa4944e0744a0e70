//! Every figure rendered through the pipeline on the `test` profile, with provenance matching
//! the sidecar; no system font linked.

use super::*;
use crate::harness::copy_dir;
use std::collections::BTreeMap;

/// A temporary project: the repository's pipeline.yaml and a copy of its data/.
fn figure_project() -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    std::fs::copy(root.join("pipeline.yaml"), d.path().join("pipeline.yaml")).unwrap();
    copy_dir(&root.join("data"), &d.path().join("data"));
    d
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
        let (fp, png) = check_published(p.path(), &dir, name, expected.get(name).copied());
        store_fingerprints.insert(name, (fp, sha256(&png)));
    }
    check_fig2_lineage(p.path(), &dir);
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

/// One published figure `name` of the run in `project` (images in `dir`): the sidecar, the
/// PNG's size (`size`, where the layout fixes it) and text chunks, the SVG's metadata, all
/// naming the instance the store holds. Returns its fingerprint and PNG bytes.
fn check_published(
    project: &Path,
    dir: &Path,
    name: &str,
    size: Option<(u32, u32)>,
) -> (String, Vec<u8>) {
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
    if let Some(size) = size {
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
    assert!(project
        .join(format!(".swimopt/objects/{fp}/manifest.json"))
        .exists());
    (fp, png)
}

/// Fig. 2's lineage: every front, alternatives and the allometry, with data hashes of the
/// overlays in the figure's own entry.
fn check_fig2_lineage(project: &Path, dir: &Path) {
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
    let lit = std::fs::read(project.join("data/swimming_literature_summary.csv")).unwrap();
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
}

#[test]
fn no_system_font_is_linked() {
    // The font is compiled in: the dependency tree has no font-kit/fontconfig/freetype.
    let lock = include_str!("../../../Cargo.lock");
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
