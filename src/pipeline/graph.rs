//! The DAG of stage instances, built from the config's `pipeline:` kinds and their declared
//! inputs, and its text, DOT and Mermaid renderings.

use super::registry::{Registry, StudyConfig};
use super::stage::InstanceSpec;
use std::collections::{BTreeSet, HashMap};
use std::fmt::Write;

/// A DAG error: always a bug in a stage's declarations or a `pipeline:` list missing a kind.
#[derive(Debug, thiserror::Error)]
pub enum GraphError {
    /// Two instances share an id.
    #[error("two instances have the id `{0}`")]
    DuplicateId(String),
    /// An input names no instance.
    #[error("instance `{instance}` reads `{input}`, which is not an instance of the pipeline (is its kind missing from `pipeline:`?)")]
    UnknownInput { instance: String, input: String },
    /// The inputs form a cycle.
    #[error("the inputs form a cycle through `{0}`")]
    Cycle(String),
    /// A kind of `pipeline:` is not registered.
    #[error("stage kind `{0}` is not registered")]
    UnknownKind(String),
    /// An instance declared a parameter path the config does not have.
    #[error(
        "instance `{instance}` reads the config path `{path}`, which the config does not have"
    )]
    UnknownParam { instance: String, path: String },
}

/// One instance in the DAG.
#[derive(Debug, Clone)]
pub struct Node {
    /// Its declaration.
    pub spec: InstanceSpec,
    /// Indices of its inputs.
    pub inputs: Vec<usize>,
    /// Indices of the instances that read it.
    pub dependants: Vec<usize>,
}

/// The instance DAG, nodes in a deterministic topological order (inputs first).
#[derive(Debug, Clone)]
pub struct Dag {
    /// The nodes, topologically ordered.
    pub nodes: Vec<Node>,
    index: HashMap<String, usize>,
}

impl Dag {
    /// Build the DAG of `cfg`'s pipeline.
    pub fn build<C: StudyConfig>(cfg: &C, registry: &Registry<C>) -> Result<Dag, GraphError> {
        let mut specs = Vec::new();
        for kind in cfg.stage_kinds() {
            let stage = registry
                .get(kind)
                .ok_or_else(|| GraphError::UnknownKind(kind.clone()))?;
            specs.extend(stage.instances(cfg));
        }
        if let Some(s) = specs.iter().find(|s| !s.missing_params.is_empty()) {
            return Err(GraphError::UnknownParam {
                instance: s.id.clone(),
                path: s.missing_params[0].clone(),
            });
        }
        Self::from_specs(specs)
    }

    /// Build from declarations (any order).
    pub fn from_specs(specs: Vec<InstanceSpec>) -> Result<Dag, GraphError> {
        let mut pos = HashMap::new();
        for (i, s) in specs.iter().enumerate() {
            if pos.insert(s.id.clone(), i).is_some() {
                return Err(GraphError::DuplicateId(s.id.clone()));
            }
        }
        let mut indeg = vec![0usize; specs.len()];
        let mut deps: Vec<Vec<usize>> = vec![Vec::new(); specs.len()];
        for (i, s) in specs.iter().enumerate() {
            for inp in &s.inputs {
                let j = *pos.get(inp).ok_or_else(|| GraphError::UnknownInput {
                    instance: s.id.clone(),
                    input: inp.clone(),
                })?;
                indeg[i] += 1;
                deps[j].push(i);
            }
        }
        // Kahn's algorithm, always taking the lowest declaration index: deterministic.
        let mut ready: BTreeSet<usize> = (0..specs.len()).filter(|&i| indeg[i] == 0).collect();
        let mut order = Vec::with_capacity(specs.len());
        while let Some(i) = ready.pop_first() {
            order.push(i);
            for &d in &deps[i] {
                indeg[d] -= 1;
                if indeg[d] == 0 {
                    ready.insert(d);
                }
            }
        }
        if order.len() != specs.len() {
            let stuck = (0..specs.len()).find(|&i| indeg[i] > 0).unwrap_or(0);
            return Err(GraphError::Cycle(specs[stuck].id.clone()));
        }
        let new_pos: HashMap<usize, usize> =
            order.iter().enumerate().map(|(n, &o)| (o, n)).collect();
        let mut nodes: Vec<Node> = order
            .iter()
            .map(|&o| Node {
                spec: specs[o].clone(),
                inputs: specs[o].inputs.iter().map(|id| new_pos[&pos[id]]).collect(),
                dependants: Vec::new(),
            })
            .collect();
        for i in 0..nodes.len() {
            for j in nodes[i].inputs.clone() {
                nodes[j].dependants.push(i);
            }
        }
        let index = nodes
            .iter()
            .enumerate()
            .map(|(i, n)| (n.spec.id.clone(), i))
            .collect();
        Ok(Dag { nodes, index })
    }

    /// A node index by instance id.
    pub fn find(&self, id: &str) -> Option<usize> {
        self.index.get(id).copied()
    }

    /// The nodes selected by `only` (stage kinds or instance ids) and everything upstream of
    /// them; every node when `only` is empty. Unknown names are returned as `Err`.
    pub fn select(&self, only: &[String]) -> Result<Vec<bool>, String> {
        if only.is_empty() {
            return Ok(vec![true; self.nodes.len()]);
        }
        let mut sel = vec![false; self.nodes.len()];
        for name in only {
            let hits: Vec<usize> = (0..self.nodes.len())
                .filter(|&i| self.nodes[i].spec.kind == *name || self.nodes[i].spec.id == *name)
                .collect();
            if hits.is_empty() {
                return Err(name.clone());
            }
            for h in hits {
                sel[h] = true;
            }
        }
        for i in (0..self.nodes.len()).rev() {
            if sel[i] {
                for &j in &self.nodes[i].inputs {
                    sel[j] = true;
                }
            }
        }
        Ok(sel)
    }

    /// Every node upstream of `i` (transitively), in topological order. Costs O(k log k) for
    /// k ancestors, not O(nodes): the executor asks it for every instance it dispatches.
    pub fn ancestors(&self, i: usize) -> Vec<usize> {
        let mut seen = std::collections::HashSet::new();
        let mut stack = self.nodes[i].inputs.clone();
        let mut out = Vec::new();
        while let Some(j) = stack.pop() {
            if seen.insert(j) {
                out.push(j);
                stack.extend(self.nodes[j].inputs.iter().copied());
            }
        }
        // Node indices are a topological order.
        out.sort_unstable();
        out
    }

    /// A text tree from each sink down to its inputs; a subtree already shown is marked `(*)`.
    pub fn render_text(&self) -> String {
        let mut out = String::new();
        let mut shown = vec![false; self.nodes.len()];
        for i in (0..self.nodes.len()).rev() {
            if self.nodes[i].dependants.is_empty() {
                self.tree(i, "", "", &mut shown, &mut out);
            }
        }
        out
    }

    fn tree(&self, i: usize, first: &str, rest: &str, shown: &mut [bool], out: &mut String) {
        let n = &self.nodes[i];
        let again = shown[i] && !n.inputs.is_empty();
        let _ = writeln!(
            out,
            "{first}{}{}",
            n.spec.id,
            if again { " (*)" } else { "" }
        );
        if again {
            return;
        }
        shown[i] = true;
        let k = n.inputs.len();
        for (c, &j) in n.inputs.iter().enumerate() {
            let last = c + 1 == k;
            let (f, r) = if last {
                ("└── ", "    ")
            } else {
                ("├── ", "│   ")
            };
            self.tree(j, &format!("{rest}{f}"), &format!("{rest}{r}"), shown, out);
        }
    }

    /// Graphviz DOT (edges from input to dependant).
    pub fn render_dot(&self) -> String {
        let mut out = String::from("digraph swimopt {\n  rankdir=LR;\n  node [shape=box];\n");
        for n in &self.nodes {
            let _ = writeln!(out, "  {:?};", n.spec.id);
        }
        for n in &self.nodes {
            for &j in &n.inputs {
                let _ = writeln!(out, "  {:?} -> {:?};", self.nodes[j].spec.id, n.spec.id);
            }
        }
        out.push_str("}\n");
        out
    }

    /// Mermaid flowchart (edges from input to dependant).
    pub fn render_mermaid(&self) -> String {
        let mut out = String::from("flowchart LR\n");
        for (i, n) in self.nodes.iter().enumerate() {
            let _ = writeln!(out, "  n{i}[\"{}\"]", n.spec.id.replace('"', "#quot;"));
        }
        for (i, n) in self.nodes.iter().enumerate() {
            for &j in &n.inputs {
                let _ = writeln!(out, "  n{j} --> n{i}");
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(id: &str, inputs: &[&str]) -> InstanceSpec {
        let mut s = InstanceSpec::new(id, &[]);
        for i in inputs {
            s = s.input(*i);
        }
        s
    }

    #[test]
    fn nodes_come_inputs_first_and_cycles_are_refused() {
        let d =
            Dag::from_specs(vec![spec("c", &["b"]), spec("b", &["a"]), spec("a", &[])]).unwrap();
        let ids: Vec<&str> = d.nodes.iter().map(|n| n.spec.id.as_str()).collect();
        assert_eq!(ids, ["a", "b", "c"]);
        assert!(matches!(
            Dag::from_specs(vec![spec("a", &["b"]), spec("b", &["a"])]),
            Err(GraphError::Cycle(_))
        ));
        assert!(matches!(
            Dag::from_specs(vec![spec("a", &["zz"])]),
            Err(GraphError::UnknownInput { .. })
        ));
    }

    #[test]
    fn only_selects_upstream_too() {
        let d = Dag::from_specs(vec![
            spec("a", &[]),
            spec("b", &["a"]),
            spec("c", &["b"]),
            spec("x", &[]),
        ])
        .unwrap();
        let sel = d.select(&["b".into()]).unwrap();
        assert_eq!(sel, vec![true, true, false, false]);
        assert!(d.select(&["nope".into()]).is_err());
        let text = d.render_text();
        assert!(text.contains("c\n└── b\n    └── a\n"), "{text}");
    }
}
