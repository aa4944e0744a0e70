//! The DAG of a run as an inline SVG: one box per stage kind (with its instance count and how
//! many were executed in the run), in layers by longest path from the sources, and an arrow
//! from each kind to every kind that reads it.

use super::index::DagNode;
use super::{attr, text};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write;

const BOX_W: f64 = 150.0;
const BOX_H: f64 = 46.0;
const GAP_X: f64 = 18.0;
const GAP_Y: f64 = 56.0;
const MARGIN: f64 = 10.0;

/// The kinds in order of first appearance, their layers and the kind edges (from, to).
pub fn kind_layers(nodes: &[DagNode]) -> (Vec<Vec<String>>, BTreeSet<(String, String)>) {
    let kind_of: BTreeMap<&str, &str> = nodes
        .iter()
        .map(|n| (n.id.as_str(), n.kind.as_str()))
        .collect();
    let mut order: Vec<String> = Vec::new();
    let mut edges = BTreeSet::new();
    for n in nodes {
        if !order.contains(&n.kind) {
            order.push(n.kind.clone());
        }
        for i in &n.inputs {
            if let Some(k) = kind_of.get(i.as_str()) {
                if *k != n.kind {
                    edges.insert((k.to_string(), n.kind.clone()));
                }
            }
        }
    }
    // Longest path from a source; the record is in topological order, so one pass in that
    // order suffices (repeated until stable for safety).
    let mut layer: BTreeMap<&str, usize> = order.iter().map(|k| (k.as_str(), 0)).collect();
    for _ in 0..order.len() {
        let mut moved = false;
        for (a, b) in &edges {
            let want = layer[a.as_str()] + 1;
            if layer[b.as_str()] < want && want < order.len() {
                layer.insert(b.as_str(), want);
                moved = true;
            }
        }
        if !moved {
            break;
        }
    }
    let depth = layer.values().copied().max().map_or(0, |d| d + 1);
    let mut layers = vec![Vec::new(); depth];
    for k in &order {
        layers[layer[k.as_str()]].push(k.clone());
    }
    (layers, edges)
}

/// The SVG (an empty string for an empty run).
pub fn kind_graph_svg(nodes: &[DagNode]) -> String {
    if nodes.is_empty() {
        return String::new();
    }
    let (layers, edges) = kind_layers(nodes);
    let widest = layers.iter().map(Vec::len).max().unwrap_or(1) as f64;
    let width = 2.0 * MARGIN + widest * BOX_W + (widest - 1.0) * GAP_X;
    let height = 2.0 * MARGIN + layers.len() as f64 * BOX_H + (layers.len() as f64 - 1.0) * GAP_Y;
    let mut pos: BTreeMap<&str, (f64, f64)> = BTreeMap::new();
    for (l, kinds) in layers.iter().enumerate() {
        let row = kinds.len() as f64 * BOX_W + (kinds.len() as f64 - 1.0) * GAP_X;
        let x0 = (width - row) / 2.0;
        for (j, k) in kinds.iter().enumerate() {
            let x = x0 + j as f64 * (BOX_W + GAP_X);
            let y = MARGIN + l as f64 * (BOX_H + GAP_Y);
            pos.insert(k.as_str(), (x, y));
        }
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg class=\"dag\" xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {width:.0} {height:.0}\" \
         width=\"{width:.0}\" height=\"{height:.0}\" role=\"img\" aria-label=\"the run's stage kinds and \
         what each reads\">\n<defs><marker id=\"dag-arrow\" viewBox=\"0 0 10 10\" refX=\"10\" refY=\"5\" \
         markerWidth=\"7\" markerHeight=\"7\" orient=\"auto-start-reverse\"><path d=\"M 0 0 L 10 5 L 0 10 z\" \
         fill=\"#777\"/></marker></defs>"
    );
    for (a, b) in &edges {
        let ((xa, ya), (xb, yb)) = (pos[a.as_str()], pos[b.as_str()]);
        let _ = writeln!(
            s,
            "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#999\" \
             stroke-width=\"1.2\" marker-end=\"url(#dag-arrow)\"/>",
            xa + BOX_W / 2.0,
            ya + BOX_H,
            xb + BOX_W / 2.0,
            yb
        );
    }
    for kinds in &layers {
        for k in kinds {
            let (x, y) = pos[k.as_str()];
            let of: Vec<&DagNode> = nodes.iter().filter(|n| &n.kind == k).collect();
            let executed = of.iter().filter(|n| n.status == "executed").count();
            let failed = of
                .iter()
                .any(|n| !matches!(n.status.as_str(), "executed" | "fresh"));
            let fill = if failed {
                "#f8d3d3"
            } else if executed > 0 {
                "#dbe9f7"
            } else {
                "#eeeeee"
            };
            let target = of
                .first()
                .map(|n| super::anchor("i-", &n.id))
                .unwrap_or_default();
            let _ = writeln!(
                s,
                "<a href=\"#{}\"><rect x=\"{x:.1}\" y=\"{y:.1}\" width=\"{BOX_W}\" height=\"{BOX_H}\" \
                 rx=\"6\" fill=\"{fill}\" stroke=\"#555\"/><text x=\"{:.1}\" y=\"{:.1}\" \
                 text-anchor=\"middle\" font-family=\"sans-serif\" font-size=\"15\">{}</text>\
                 <text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" font-family=\"sans-serif\" \
                 font-size=\"11\" fill=\"#444\">×{} ({} executed)</text></a>",
                attr(&target),
                x + BOX_W / 2.0,
                y + 19.0,
                text(k),
                x + BOX_W / 2.0,
                y + 36.0,
                of.len(),
                executed
            );
        }
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn node(id: &str, kind: &str, inputs: &[&str]) -> DagNode {
        DagNode {
            id: id.into(),
            kind: kind.into(),
            status: "executed".into(),
            fingerprint: None,
            inputs: inputs.iter().map(|s| s.to_string()).collect(),
            wall_s: 0.0,
            evaluations: 0,
        }
    }

    #[test]
    fn kinds_are_layered_by_longest_path() {
        let nodes = vec![
            node("sweep[m=1,seed=1]", "sweep", &[]),
            node("merge[m=1]", "merge", &["sweep[m=1,seed=1]"]),
            node("front[m=1]", "front", &["merge[m=1]"]),
            node("allometry", "allometry", &["front[m=1]"]),
            node("figs4", "figs4", &[]),
            node(
                "report",
                "report",
                &["allometry", "front[m=1]", "sweep[m=1,seed=1]"],
            ),
        ];
        let (layers, edges) = kind_layers(&nodes);
        assert_eq!(
            layers,
            vec![
                vec!["sweep".to_string(), "figs4".into()],
                vec!["merge".into()],
                vec!["front".into()],
                vec!["allometry".into()],
                vec!["report".into()],
            ]
        );
        assert!(edges.contains(&("sweep".into(), "report".into())));
        let svg = kind_graph_svg(&nodes);
        assert_eq!(svg.matches("<rect").count(), 6);
        assert_eq!(svg.matches("<line").count(), edges.len());
    }
}
