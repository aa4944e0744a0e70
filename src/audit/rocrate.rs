//! `swimopt provenance --export ro-crate DIR`: a run as a Workflow Run RO-Crate
//! (<https://w3id.org/ro/wfrun/workflow/0.5>, on RO-Crate 1.1): `DIR/ro-crate-metadata.json`
//! (JSON-LD) plus copies of the files it describes:
//!
//! * `pipeline.yaml` (the config): the `ComputationalWorkflow`, the crate's `mainEntity`;
//! * the data files the run read (`data/…`), checked against the hashes in the fingerprints;
//! * every stored artefact as `artefacts/<fingerprint>/<file>`, and every published file
//!   (figures) at its published path, both copied from the store (checked against the manifests);
//! * one `CreateAction` per instance (W3C PROV-style: `instrument` = the stage kind at its code
//!   fingerprints, a `SoftwareApplication`; `object` = the input instances' artefacts, the data
//!   files and its parameters and seed as `PropertyValue`s; `result` = its artefacts), and one
//!   `CreateAction` for the whole run (`instrument` = the workflow, `result` = the published
//!   files). Every `File` carries `sha256` and `contentSize`.

use super::lineage::{Lineage, Resolver};
use super::runs::{is_done, Runs};
use super::{io_err, AuditError, CARGO_LOCK_SHA256};
use crate::pipeline::fingerprint::{canonical_json, sha256_hex};
use crate::pipeline::plan::MISSING_DATA;
use crate::pipeline::record::{iso8601_utc, RunRecord};
use crate::pipeline::store::{write_atomic, ArtefactFormat, Store};
use serde_json::{json, Map, Value};
use std::collections::BTreeMap;
use std::fs;
use std::path::Path;

/// RO-Crate 1.1 JSON-LD context.
pub const CONTEXT: &str = "https://w3id.org/ro/crate/1.1/context";
/// The profiles the crate conforms to.
pub const PROFILES: [(&str, &str, &str); 3] = [
    (
        "https://w3id.org/ro/wfrun/process/0.5",
        "Process Run Crate",
        "0.5",
    ),
    (
        "https://w3id.org/ro/wfrun/workflow/0.5",
        "Workflow Run Crate",
        "0.5",
    ),
    (
        "https://w3id.org/workflowhub/workflow-ro-crate/1.0",
        "Workflow RO-Crate",
        "1.0",
    ),
];

/// What was written.
#[derive(Debug, Clone)]
pub struct CrateSummary {
    /// Files copied into the crate.
    pub files: usize,
    /// `CreateAction`s (instances + the run).
    pub actions: usize,
    /// The metadata file.
    pub metadata: std::path::PathBuf,
}

fn encoding(name: &str) -> &'static str {
    match name.rsplit('.').next().unwrap_or("") {
        "parquet" => "application/vnd.apache.parquet",
        "json" => "application/json",
        "png" => "image/png",
        "svg" => "image/svg+xml",
        "csv" => "text/csv",
        "yaml" | "yml" => "application/yaml",
        "md" => "text/markdown",
        _ => "application/octet-stream",
    }
}

fn id(v: &str) -> Value {
    json!({ "@id": v })
}

/// Builds the crate's graph and copies its files.
struct Builder<'a> {
    dir: &'a Path,
    graph: BTreeMap<String, Value>,
    parts: Vec<String>,
}

impl Builder<'_> {
    /// Copy `bytes` to `DIR/rel` and describe it; `sha256` is the hash the provenance
    /// records, which the bytes must have.
    fn file(&mut self, rel: &str, bytes: &[u8], description: String) -> Result<(), AuditError> {
        let dest = self.dir.join(rel);
        if let Some(p) = dest.parent() {
            fs::create_dir_all(p).map_err(io_err(p))?;
        }
        fs::write(&dest, bytes).map_err(io_err(&dest))?;
        let name = rel.rsplit('/').next().unwrap_or(rel);
        if !self.graph.contains_key(rel) {
            self.parts.push(rel.to_string());
        }
        self.graph.insert(
            rel.to_string(),
            json!({
                "@id": rel, "@type": "File", "name": name, "description": description,
                "encodingFormat": encoding(name), "contentSize": bytes.len().to_string(),
                "sha256": sha256_hex(bytes),
            }),
        );
        Ok(())
    }

    fn entity(&mut self, v: Value) -> String {
        let key = v["@id"].as_str().expect("entities have ids").to_string();
        self.graph.entry(key.clone()).or_insert(v);
        key
    }

    fn property(&mut self, name: &str, value: &Value) -> Value {
        let text = match value {
            Value::String(s) => s.clone(),
            v => canonical_json(v),
        };
        let param = format!("#param-{name}");
        self.entity(json!({
            "@id": param, "@type": "FormalParameter", "name": name,
            "additionalType": "Text", "valueRequired": false,
            "conformsTo": id("https://bioschemas.org/profiles/FormalParameter/1.0-RELEASE"),
        }));
        let pv = format!(
            "#pv-{}",
            &sha256_hex(format!("{name}\0{text}").as_bytes())[..16]
        );
        self.entity(json!({
            "@id": pv, "@type": "PropertyValue", "name": name, "value": text,
            "exampleOfWork": id(&param),
        }));
        id(&pv)
    }
}

fn read_checked(p: &Path, sha256: &str, what: &str) -> Result<Vec<u8>, AuditError> {
    let bytes = fs::read(p).map_err(io_err(p))?;
    if sha256_hex(&bytes) != sha256 {
        return Err(AuditError::Other(format!(
            "{}: {what} does not have the hash the run recorded ({sha256}); run `swimopt verify`",
            p.display()
        )));
    }
    Ok(bytes)
}

/// Export `record` (with its lineage in `store`) into `dir`.
pub fn export(
    store: &Store,
    runs: &Runs,
    record: &RunRecord,
    project_root: &Path,
    config_file: &Path,
    dir: &Path,
) -> Result<CrateSummary, AuditError> {
    let fps: Vec<String> = record
        .instances
        .iter()
        .filter(|e| is_done(e))
        .filter_map(|e| e.fingerprint.clone())
        .collect();
    let lin: Lineage = Resolver::new(store, runs).lineage(&fps, Some(record))?;
    fs::create_dir_all(dir).map_err(io_err(dir))?;
    let mut b = Builder {
        dir,
        graph: BTreeMap::new(),
        parts: Vec::new(),
    };
    let files = b.add_files(store, &lin, project_root, config_file)?;
    let (stages, actions) = b.add_instances(&lin, &files.results, record);
    let run_action = b.add_run(record, &files);
    b.add_workflow(&files.config_name, stages);
    let mut mentions = vec![id(&run_action)];
    mentions.extend(actions.iter().cloned());
    let summary = CrateSummary {
        files: b.parts.len(),
        actions: actions.len() + 1,
        metadata: dir.join("ro-crate-metadata.json"),
    };
    b.write(record, &files.config_name, mentions, &summary.metadata)?;
    Ok(summary)
}

/// What [`Builder::add_files`] added: the config's name, the data files read (with their
/// hashes), each lineage node's result files, and the published files.
struct Files {
    config_name: String,
    data: BTreeMap<String, String>,
    results: Vec<Vec<Value>>,
    published: Vec<Value>,
}

impl Builder<'_> {
    /// The config file (the workflow), the data files and every artefact and published file
    /// of the lineage, each checked against the hash the run recorded.
    fn add_files(
        &mut self,
        store: &Store,
        lin: &Lineage,
        project_root: &Path,
        config_file: &Path,
    ) -> Result<Files, AuditError> {
        let config_name = config_file
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "pipeline.yaml".into());
        let config = fs::read(config_file).map_err(io_err(config_file))?;
        self.file(
            &config_name,
            &config,
            "the study's config; the run resolved it with its profile".into(),
        )?;
        let data = lin.data_files();
        for (rel, h) in &data {
            if h == MISSING_DATA {
                continue;
            }
            let bytes = read_checked(&project_root.join(rel), h, "data file")?;
            self.file(rel, &bytes, "data file read by the run".into())?;
        }
        let mut results: Vec<Vec<Value>> = Vec::new();
        let mut published = Vec::new();
        for n in &lin.nodes {
            let m = &n.manifest;
            let mut res = Vec::new();
            for (name, a) in &m.artefacts {
                let src = store.object_dir(&m.fingerprint).join(name);
                let bytes = read_checked(&src, &a.sha256, "stored artefact")?;
                let rel = match (&a.format, &a.publish_to) {
                    (ArtefactFormat::Published, Some(p)) => {
                        published.push(id(p));
                        p.clone()
                    }
                    _ => format!("artefacts/{}/{name}", m.fingerprint),
                };
                self.file(&rel, &bytes, format!("{name} of {}", m.spec.id))?;
                res.push(id(&rel));
            }
            results.push(res);
        }
        Ok(Files {
            config_name,
            data,
            results,
            published,
        })
    }

    /// The instruments (the engine, one application per stage kind and code fingerprint) and
    /// one `CreateAction` per instance; returns the stage applications and the actions.
    fn add_instances(
        &mut self,
        lin: &Lineage,
        results: &[Vec<Value>],
        record: &RunRecord,
    ) -> (Vec<Value>, Vec<Value>) {
        self.entity(json!({
            "@id": "#swimopt", "@type": "SoftwareApplication", "name": "swimopt",
            "softwareVersion": record.swimopt_version,
            "description": "Optimal shape and motion of undulatory swimmers (Tokić & Yue 2012), reproduced end to end",
        }));
        self.entity(json!({
            "@id": "#swimopt-pipeline", "@type": "ComputerLanguage",
            "name": "swimopt pipeline.yaml", "version": record.swimopt_version,
        }));
        let mut stages = Vec::new();
        let mut actions = Vec::new();
        for (k, n) in lin.nodes.iter().enumerate() {
            let m = &n.manifest;
            let code: Vec<String> = m
                .parts
                .code
                .iter()
                .map(|(g, h)| format!("{g}={h}"))
                .collect();
            let tool = format!(
                "#stage-{}-{}",
                m.spec.kind,
                &sha256_hex(code.join(",").as_bytes())[..12]
            );
            if !self.graph.contains_key(&tool) {
                stages.push(id(&tool));
            }
            self.entity(json!({
                "@id": tool, "@type": "SoftwareApplication",
                "name": format!("swimopt stage {}", m.spec.kind),
                "softwareVersion": m.build.swimopt_version, "identifier": code,
                "isPartOf": id("#swimopt"),
            }));
            let mut object: Vec<Value> =
                n.inputs.iter().flat_map(|&j| results[j].clone()).collect();
            for rel in m.parts.data.keys() {
                if self.graph.contains_key(rel) {
                    object.push(id(rel));
                }
            }
            for (path, v) in &m.parts.params {
                object.push(self.property(path, v));
            }
            if let Some(seed) = m.spec.seed {
                object.push(self.property("seed", &json!(seed)));
            }
            let end = m.build.created_unix;
            let start = end.saturating_sub(m.build.wall_s.ceil() as u64);
            let action = format!("#instance-{}", m.fingerprint);
            self.entity(json!({
                "@id": action, "@type": "CreateAction", "name": m.spec.id,
                "identifier": m.fingerprint, "instrument": id(&tool),
                "object": object, "result": results[k],
                "startTime": iso8601_utc(start), "endTime": iso8601_utc(end),
                "actionStatus": id("http://schema.org/CompletedActionStatus"),
                "description": format!("{} (wall {:.3} s, cpu {:.3} s, {} model evaluations, host {})",
                    m.spec.id, m.build.wall_s, m.build.cpu_s, m.build.evaluations, m.build.host),
            }));
            actions.push(id(&action));
        }
        (stages, actions)
    }

    /// The run's own `CreateAction` (its inputs: data files and the run's settings; its
    /// results: the published files); returns its id.
    fn add_run(&mut self, record: &RunRecord, files: &Files) -> String {
        let mut run_object: Vec<Value> = files
            .data
            .keys()
            .filter(|rel| self.graph.contains_key(*rel))
            .map(|rel| id(rel))
            .collect();
        for (k, v) in [
            ("profile", json!(record.profile)),
            ("config_hash", json!(record.config_hash)),
            ("git_commit", json!(record.git_commit)),
            ("git_dirty", json!(record.git_dirty)),
            ("cargo_lock_sha256", json!(CARGO_LOCK_SHA256)),
        ] {
            if !v.is_null() {
                run_object.push(self.property(k, &v));
            }
        }
        let run_action = format!("#run-{}", record.id);
        self.entity(json!({
            "@id": run_action, "@type": "CreateAction", "name": format!("swimopt run {}", record.id),
            "instrument": id(&files.config_name), "agent": id("#swimopt"),
            "object": run_object, "result": files.published,
            "startTime": record.started_utc, "actionStatus": id(if record.status == "ok" {
                "http://schema.org/CompletedActionStatus" } else { "http://schema.org/FailedActionStatus" }),
            "description": format!("swimopt {} {} on {} ({} instances, status {})",
                record.command, record.id, record.host, record.instances.len(), record.status),
        }));
        run_action
    }

    /// The config file as the `ComputationalWorkflow`, with the stages as its parts and every
    /// parameter as its input.
    fn add_workflow(&mut self, config_name: &str, stages: Vec<Value>) {
        let inputs: Vec<Value> = self
            .graph
            .values()
            .filter(|v| v["@type"] == "FormalParameter")
            .map(|v| id(v["@id"].as_str().expect("id")))
            .collect();
        let wf = self
            .graph
            .get_mut(config_name)
            .expect("the config was added");
        let wf = wf.as_object_mut().expect("object");
        wf.insert(
            "@type".into(),
            json!(["File", "SoftwareSourceCode", "ComputationalWorkflow"]),
        );
        wf.insert("name".into(), json!("swimopt study pipeline"));
        wf.insert("programmingLanguage".into(), id("#swimopt-pipeline"));
        wf.insert("hasPart".into(), json!(stages));
        wf.insert("input".into(), json!(inputs));
    }

    /// The root dataset, the metadata descriptor and the profiles; writes
    /// `ro-crate-metadata.json` atomically.
    fn write(
        mut self,
        record: &RunRecord,
        config_name: &str,
        mentions: Vec<Value>,
        metadata: &Path,
    ) -> Result<(), AuditError> {
        let mut profiles = Vec::new();
        for (uri, name, version) in PROFILES {
            self.entity(
                json!({"@id": uri, "@type": "CreativeWork", "name": name, "version": version}),
            );
            profiles.push(id(uri));
        }
        let root = json!({
            "@id": "./", "@type": "Dataset",
            "name": format!("swimopt run {}", record.id),
            "description": "A swimopt study run: the config, the data files it read, every stage instance's artefacts and the published figures, with each instance as a CreateAction.",
            "datePublished": record.started_utc,
            "conformsTo": profiles,
            "mainEntity": id(config_name),
            "hasPart": self.parts.iter().map(|p| id(p)).collect::<Vec<_>>(),
            "mentions": mentions,
        });
        let descriptor = json!({
            "@id": "ro-crate-metadata.json", "@type": "CreativeWork",
            "conformsTo": [id("https://w3id.org/ro/crate/1.1"), id("https://w3id.org/workflowhub/workflow-ro-crate/1.0")],
            "about": id("./"),
        });
        let mut graph = vec![descriptor, root];
        graph.extend(self.graph.into_values());
        graph.iter_mut().for_each(unpack_singletons);
        let mut doc = Map::new();
        doc.insert("@context".into(), json!(CONTEXT));
        doc.insert("@graph".into(), Value::Array(graph));
        let text = serde_json::to_string_pretty(&Value::Object(doc)).expect("JSON");
        write_atomic(metadata, format!("{text}\n").as_bytes())?;
        Ok(())
    }
}

/// A one-element array property as its single value: the compacted JSON-LD form RO-Crate 1.1
/// recommends (the RO-Crate validator's check `ro-crate-1.1_24.1` warned about every
/// `result` with one artefact). JSON-LD keywords (`@type` …) are left as they are.
fn unpack_singletons(entity: &mut Value) {
    let Some(o) = entity.as_object_mut() else {
        return;
    };
    for (k, v) in o.iter_mut() {
        if k.starts_with('@') {
            continue;
        }
        if let Value::Array(a) = v {
            if a.len() == 1 {
                *v = a.pop().expect("one element");
            }
        }
    }
}
