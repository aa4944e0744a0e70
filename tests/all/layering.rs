//! The architecture's layering, checked from the sources' import graph (the one `build.rs`
//! derives for the code fingerprints): the model and the optimisers import nothing above them,
//! the engine knows no study, and the folders' import graph has no cycle.

use std::collections::{BTreeMap, BTreeSet};
use swimopt::pipeline::code::CodeFingerprints;

/// The folder (first path segment) of a module: `stages::sweep` → `stages`.
fn folder(module: &str) -> &str {
    module.split("::").next().unwrap_or(module)
}

fn imports_outside(prefix: &str, allowed: &[&str]) -> Vec<String> {
    let code = CodeFingerprints::builtin();
    let mut bad = Vec::new();
    for (m, imports) in code.imports() {
        if folder(m) != prefix {
            continue;
        }
        for i in imports {
            if !allowed.contains(&folder(i)) {
                bad.push(format!("{m} imports {i}"));
            }
        }
    }
    bad
}

#[test]
fn the_model_and_the_optimisers_import_nothing_above_them() {
    assert_eq!(imports_outside("model", &["model"]), Vec::<String>::new());
    assert_eq!(imports_outside("optim", &["optim"]), Vec::<String>::new());
}

#[test]
fn the_engine_imports_nothing_of_the_study() {
    assert_eq!(
        imports_outside("pipeline", &["pipeline"]),
        Vec::<String>::new()
    );
}

#[test]
fn the_folders_import_graph_has_no_cycle() {
    let code = CodeFingerprints::builtin();
    let mut graph: BTreeMap<&str, BTreeSet<&str>> = BTreeMap::new();
    for (m, imports) in code.imports() {
        let from = folder(m);
        let entry = graph.entry(from).or_default();
        for i in imports {
            if folder(i) != from {
                entry.insert(folder(i));
            }
        }
    }
    // Depth-first search for a back edge, reporting the cycle it closes.
    fn visit<'a>(
        n: &'a str,
        graph: &BTreeMap<&'a str, BTreeSet<&'a str>>,
        path: &mut Vec<&'a str>,
        done: &mut BTreeSet<&'a str>,
    ) -> Option<Vec<&'a str>> {
        if let Some(k) = path.iter().position(|&p| p == n) {
            let mut cycle = path[k..].to_vec();
            cycle.push(n);
            return Some(cycle);
        }
        if !done.insert(n) {
            return None;
        }
        path.push(n);
        for &next in graph.get(n).into_iter().flatten() {
            if let Some(c) = visit(next, graph, path, done) {
                return Some(c);
            }
        }
        path.pop();
        None
    }
    let mut done = BTreeSet::new();
    for &n in graph.keys() {
        let cycle = visit(n, &graph, &mut Vec::new(), &mut done);
        assert!(cycle.is_none(), "folder import cycle: {cycle:?}");
    }
    // The graph is the one the code fingerprints use: the engine is in it, the study above it.
    assert!(graph["stages"].contains("pipeline"));
    assert!(graph.contains_key("model"));
}
