//! The lineage of a stored instance: it and every instance upstream of it, found through the
//! manifests (module docs of [`super`]).

use super::runs::{is_done, Runs};
use super::AuditError;
use crate::pipeline::record::{RecordEntry, RunRecord};
use crate::pipeline::store::{Manifest, Store};
use std::cell::OnceCell;
use std::collections::BTreeMap;

/// One instance of a lineage.
#[derive(Debug, Clone)]
pub struct Node {
    /// Its manifest.
    pub manifest: Manifest,
    /// Indices (in [`Lineage::nodes`]) of its inputs, in the manifest's input order.
    pub inputs: Vec<usize>,
}

impl Node {
    /// Instance id.
    pub fn id(&self) -> &str {
        &self.manifest.spec.id
    }
    /// Fingerprint.
    pub fn fingerprint(&self) -> &str {
        &self.manifest.fingerprint
    }
}

/// Instances in topological order (inputs before dependants); the roots are listed last.
#[derive(Debug, Clone, Default)]
pub struct Lineage {
    /// The instances.
    pub nodes: Vec<Node>,
    /// Indices of the roots asked for.
    pub roots: Vec<usize>,
}

impl Lineage {
    /// The node with fingerprint `fp`.
    pub fn find(&self, fp: &str) -> Option<usize> {
        self.nodes.iter().position(|n| n.fingerprint() == fp)
    }

    /// Every data file (path → SHA-256 recorded in the fingerprint) the lineage read.
    pub fn data_files(&self) -> BTreeMap<String, String> {
        let mut m = BTreeMap::new();
        for n in &self.nodes {
            for (k, v) in &n.manifest.parts.data {
                m.insert(k.clone(), v.clone());
            }
        }
        m
    }

    /// Indices of every node upstream of `i` (not `i` itself), topologically ordered.
    pub fn ancestors(&self, i: usize) -> Vec<usize> {
        let mut seen = vec![false; self.nodes.len()];
        let mut stack = self.nodes[i].inputs.clone();
        while let Some(j) = stack.pop() {
            if !seen[j] {
                seen[j] = true;
                stack.extend(self.nodes[j].inputs.iter().copied());
            }
        }
        (0..self.nodes.len()).filter(|&j| seen[j]).collect()
    }
}

/// Stored instances by id: (artefact content hashes, fingerprint).
type ById = BTreeMap<String, Vec<(BTreeMap<String, String>, String)>>;

/// Resolves manifests' inputs to stored instances.
pub struct Resolver<'a> {
    store: &'a Store,
    runs: &'a Runs,
    /// Every stored manifest, read on first need: (id → [(content hashes, fingerprint)]).
    all: OnceCell<ById>,
    /// The same from the run records, newest first.
    recorded: OnceCell<ById>,
}

impl<'a> Resolver<'a> {
    /// Over `store` with its run records.
    pub fn new(store: &'a Store, runs: &'a Runs) -> Self {
        Self {
            store,
            runs,
            all: OnceCell::new(),
            recorded: OnceCell::new(),
        }
    }

    /// The fingerprint of the stored instance `id` whose artefacts have the content hashes
    /// `hashes`; `prefer` (a run record) is searched first, then every record (newest first),
    /// then the store.
    fn input_fingerprint(
        &self,
        id: &str,
        hashes: &BTreeMap<String, String>,
        prefer: Option<&RunRecord>,
    ) -> Result<Option<String>, AuditError> {
        let stored = |fp: &String| self.store.object_dir(fp).join("manifest.json").exists();
        let hashes_of = |e: &RecordEntry| -> BTreeMap<String, String> {
            e.artefacts
                .iter()
                .map(|(k, a)| (k.clone(), a.content_hash.clone()))
                .collect()
        };
        if let Some(r) = prefer {
            for e in r.instances.iter().filter(|e| e.id == id && is_done(e)) {
                if let Some(fp) = e.fingerprint.as_ref().filter(|fp| stored(fp)) {
                    if &hashes_of(e) == hashes {
                        return Ok(Some(fp.clone()));
                    }
                }
            }
        }
        let recorded = self.recorded.get_or_init(|| {
            let mut m = ById::new();
            for r in self.runs.records.iter().rev() {
                for e in r.instances.iter().filter(|e| is_done(e)) {
                    if let Some(fp) = &e.fingerprint {
                        m.entry(e.id.clone())
                            .or_default()
                            .push((hashes_of(e), fp.clone()));
                    }
                }
            }
            m
        });
        if let Some(v) = recorded.get(id) {
            if let Some((_, fp)) = v.iter().find(|(h, fp)| h == hashes && stored(fp)) {
                return Ok(Some(fp.clone()));
            }
        }
        let all = match self.all.get() {
            Some(a) => a,
            None => {
                let mut m = ById::new();
                for fp in self.store.objects_list()? {
                    if let Ok(man) = self.store.read_manifest(&fp) {
                        m.entry(man.spec.id.clone())
                            .or_default()
                            .push((man.content_hashes(), fp));
                    }
                }
                let _ = self.all.set(m);
                self.all.get().expect("just set")
            }
        };
        Ok(all
            .get(id)
            .and_then(|v| v.iter().find(|(h, _)| h == hashes))
            .map(|(_, fp)| fp.clone()))
    }

    /// The lineage of the stored instances `roots` (fingerprints).
    pub fn lineage(
        &self,
        roots: &[String],
        prefer: Option<&RunRecord>,
    ) -> Result<Lineage, AuditError> {
        let mut lin = Lineage::default();
        let mut index: BTreeMap<String, usize> = BTreeMap::new();
        for fp in roots {
            let i = self
                .visit(fp, prefer, &mut lin, &mut index, &mut Vec::new(), &mut None)?
                .expect("strict visits find every instance or fail");
            if !lin.roots.contains(&i) {
                lin.roots.push(i);
            }
        }
        Ok(lin)
    }

    /// Like [`Resolver::lineage`], but an instance that cannot be read (its object is gone, its
    /// manifest is garbage) or an input not in the store is listed as a problem (file, message)
    /// and left out, and the rest of the lineage is still found: `verify` reports every one.
    pub fn lineage_checked(
        &self,
        roots: &[String],
        prefer: Option<&RunRecord>,
    ) -> Result<(Lineage, Vec<(String, String)>), AuditError> {
        let mut lin = Lineage::default();
        let mut index: BTreeMap<String, usize> = BTreeMap::new();
        let mut problems = Vec::new();
        for fp in roots {
            let found = self.visit(
                fp,
                prefer,
                &mut lin,
                &mut index,
                &mut Vec::new(),
                &mut Some(&mut problems),
            )?;
            if let Some(i) = found.filter(|i| !lin.roots.contains(i)) {
                lin.roots.push(i);
            }
        }
        Ok((lin, problems))
    }

    /// The fingerprint a run record gives input `id` with these content hashes (stored or not).
    fn recorded_fingerprint(
        &self,
        id: &str,
        hashes: &BTreeMap<String, String>,
        prefer: Option<&RunRecord>,
    ) -> Option<String> {
        prefer
            .into_iter()
            .chain(self.runs.records.iter().rev())
            .flat_map(|r| r.instances.iter())
            .filter(|e| e.id == id && is_done(e))
            .find(|e| {
                e.artefacts
                    .iter()
                    .map(|(k, a)| (k.clone(), a.content_hash.clone()))
                    .collect::<BTreeMap<_, _>>()
                    == *hashes
            })
            .and_then(|e| e.fingerprint.clone())
    }

    fn visit(
        &self,
        fp: &str,
        prefer: Option<&RunRecord>,
        lin: &mut Lineage,
        index: &mut BTreeMap<String, usize>,
        path: &mut Vec<String>,
        lenient: &mut Option<&mut Vec<(String, String)>>,
    ) -> Result<Option<usize>, AuditError> {
        if let Some(&i) = index.get(fp) {
            return Ok(Some(i));
        }
        if path.iter().any(|p| p == fp) {
            return Err(AuditError::Lineage(format!(
                "the manifests form a cycle at {fp}"
            )));
        }
        let manifest = match self.store.read_manifest(fp) {
            Ok(m) => m,
            Err(e) => {
                let msg = format!("instance {fp} is not in the store: {e}");
                return match lenient {
                    Some(p) => {
                        if !p.iter().any(|(f, _)| f.ends_with(fp)) {
                            p.push((self.store.object_dir(fp).display().to_string(), msg));
                        }
                        Ok(None)
                    }
                    None => Err(AuditError::Lineage(msg)),
                };
            }
        };
        path.push(fp.to_string());
        let mut inputs = Vec::new();
        let mut missing = 0;
        for (id, hashes) in &manifest.parts.inputs {
            let Some(ifp) = self.input_fingerprint(id, hashes, prefer)? else {
                let recorded = self
                    .recorded_fingerprint(id, hashes, prefer)
                    .map(|f| format!(", fingerprint {f} in the run records"))
                    .unwrap_or_default();
                let msg = format!(
                    "input {id} of {} (fingerprint {fp}) is not in the store with the artefacts \
                     it read{recorded} (removed by gc?)",
                    manifest.spec.id
                );
                match lenient {
                    Some(p) => {
                        let file = self.store.object_dir(fp).join("manifest.json");
                        p.push((file.display().to_string(), msg));
                        missing += 1;
                        inputs.push(None);
                        continue;
                    }
                    None => return Err(AuditError::Lineage(msg)),
                }
            };
            let found = self.visit(&ifp, prefer, lin, index, path, lenient)?;
            missing += usize::from(found.is_none());
            inputs.push(found);
        }
        path.pop();
        // The manifest's input order follows the spec's declaration order.
        let order: Vec<usize> = manifest
            .spec
            .inputs
            .iter()
            .filter_map(|id| {
                manifest
                    .parts
                    .inputs
                    .keys()
                    .position(|k| k == id)
                    .and_then(|p| inputs[p])
            })
            .collect();
        let found: Vec<usize> = inputs.into_iter().flatten().collect();
        let i = lin.nodes.len();
        lin.nodes.push(Node {
            manifest,
            inputs: if order.len() == found.len() || missing > 0 {
                order
            } else {
                found
            },
        });
        index.insert(fp.to_string(), i);
        Ok(Some(i))
    }
}
