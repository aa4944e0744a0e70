//! Results people can use (issue 24): `swimopt show`, `swimopt export` read back against the
//! store, the HTML pages' structure (parsed with html5ever: every figure present, every link
//! resolving, no external URL), and, opt-in (`make test-browser`), both pages rendered in a
//! real headless Chromium driven over the DevTools protocol. The tests are in [`show_export`],
//! [`html`] and [`browser`]; what they share is here.
//!
//! The study runs once per test process under the `test` profile in a temporary project (its
//! figures go to that project's `figures/`, never the repository's).

use polars_core::prelude::*;
use serde_json::{json, Value};
use std::cell::RefCell;
use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::OnceLock;
use swimopt::audit::export::export;
use swimopt::pipeline::fingerprint::{sha256_hex, FingerprintParts};
use swimopt::pipeline::record::{
    read_records, write_record, InstanceStatus, RecordEntry, RunRecord,
};
use swimopt::pipeline::stage::{InstanceSpec, Outputs};
use swimopt::pipeline::store::{parquet_metadata, read_parquet, BuildInfo, Store};

const BIN: &str = env!("CARGO_BIN_EXE_swimopt");

/// A fresh directory below the target's temporary directory.
fn scratch(name: &str) -> PathBuf {
    let root = Path::new(env!("CARGO_TARGET_TMPDIR"));
    static CLEAN: OnceLock<()> = OnceLock::new();
    CLEAN.get_or_init(|| {
        // Directories of earlier test processes that have ended.
        for e in fs::read_dir(root).into_iter().flatten().flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if let Some(pid) = name.strip_prefix("results-") {
                if !Path::new("/proc").join(pid).exists() {
                    let _ = fs::remove_dir_all(e.path());
                }
            }
        }
    });
    let d = root
        .join(format!("results-{}", std::process::id()))
        .join(name);
    let _ = fs::remove_dir_all(&d);
    fs::create_dir_all(&d).unwrap();
    d
}

use crate::harness::copy_dir;

/// A project with the repository's pipeline.yaml and data/.
fn project(name: &str) -> PathBuf {
    let d = scratch(name);
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    fs::copy(repo.join("pipeline.yaml"), d.join("pipeline.yaml")).unwrap();
    copy_dir(&repo.join("data"), &d.join("data"));
    d
}

fn swimopt(dir: &Path, args: &[&str]) -> Output {
    Command::new(BIN)
        .current_dir(dir)
        .args(args)
        .env_remove("SWIMOPT_TEST_CODE_SALT")
        .output()
        .unwrap()
}

/// Run and expect exit status `code`; stdout.
fn expect(dir: &Path, args: &[&str], code: i32) -> String {
    let o = swimopt(dir, args);
    crate::harness::expect_code(&o, args, code);
    String::from_utf8(o.stdout).unwrap()
}

/// The whole study under the `test` profile, run once.
fn study() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = project("study");
        expect(&d, &["run", "--profile", "test", "-q"], 0);
        d
    })
}

fn latest(dir: &Path) -> RunRecord {
    let (mut r, _) = read_records(&Store::at(&dir.join(".swimopt")));
    r.retain(|r| r.command == "run");
    r.pop().unwrap()
}

fn entry<'a>(r: &'a RunRecord, id: &str) -> &'a RecordEntry {
    r.instances.iter().find(|e| e.id == id).unwrap()
}

fn stored_frame(dir: &Path, fp: &str, name: &str) -> DataFrame {
    let p = dir
        .join(".swimopt/objects")
        .join(fp)
        .join(format!("{name}.parquet"));
    read_parquet(&fs::read(p).unwrap()).unwrap()
}

/// Column `c` as f64, nulls as `None`.
fn f64_options(df: &DataFrame, c: &str) -> Vec<Option<f64>> {
    df.column(c)
        .unwrap()
        .cast(&DataType::Float64)
        .unwrap()
        .f64()
        .unwrap()
        .iter()
        .collect()
}

fn f64s(df: &DataFrame, c: &str) -> Vec<f64> {
    f64_options(df, c)
        .into_iter()
        .map(|v| v.unwrap_or(f64::NAN))
        .collect()
}

fn strs(df: &DataFrame, c: &str) -> Vec<String> {
    df.column(c)
        .unwrap()
        .str()
        .unwrap()
        .iter()
        .map(|v| v.unwrap_or("").to_string())
        .collect()
}

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

// ---------------------------------------------------------------------------------------------
// swimopt show

mod browser;
mod html;
mod show_export;

// ---------------------------------------------------------------------------------------------
// HTML structure, with html5ever's tokenizer.

#[derive(Debug, Clone)]
struct Element {
    name: String,
    attrs: BTreeMap<String, String>,
    /// (name, id) of every open ancestor, outermost first.
    ancestors: Vec<(String, String)>,
}

#[derive(Debug, Default)]
struct Scan {
    elements: Vec<Element>,
    errors: Vec<String>,
    /// Text inside `<style>`.
    style: String,
}

impl Scan {
    fn all(&self, name: &str) -> Vec<&Element> {
        self.elements.iter().filter(|e| e.name == name).collect()
    }
    fn ids(&self) -> BTreeSet<&str> {
        self.elements
            .iter()
            .filter_map(|e| e.attrs.get("id").map(String::as_str))
            .collect()
    }
    fn inside<'a>(&'a self, name: &str, ancestor_id: &str) -> Vec<&'a Element> {
        self.elements
            .iter()
            .filter(|e| e.name == name && e.ancestors.iter().any(|(_, id)| id == ancestor_id))
            .collect()
    }
}

#[derive(Default)]
struct Sink {
    scan: RefCell<Scan>,
    open: RefCell<Vec<(String, String)>>,
}

const VOID: [&str; 13] = [
    "area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track",
    "wbr",
];

impl html5ever::tokenizer::TokenSink for Sink {
    type Handle = ();
    fn process_token(
        &self,
        token: html5ever::tokenizer::Token,
        line: u64,
    ) -> html5ever::tokenizer::TokenSinkResult<()> {
        use html5ever::tokenizer::{TagKind, Token};
        let mut scan = self.scan.borrow_mut();
        let mut open = self.open.borrow_mut();
        match token {
            Token::TagToken(t) => {
                let name = t.name.to_string();
                match t.kind {
                    TagKind::StartTag => {
                        let attrs: BTreeMap<String, String> = t
                            .attrs
                            .iter()
                            .map(|a| {
                                let n = match &a.name.prefix {
                                    Some(p) => format!("{p}:{}", a.name.local),
                                    None => a.name.local.to_string(),
                                };
                                (n, a.value.to_string())
                            })
                            .collect();
                        let id = attrs.get("id").cloned().unwrap_or_default();
                        scan.elements.push(Element {
                            name: name.clone(),
                            attrs,
                            ancestors: open.clone(),
                        });
                        if !t.self_closing && !VOID.contains(&name.as_str()) {
                            open.push((name, id));
                        }
                    }
                    TagKind::EndTag => match open.pop() {
                        Some((n, _)) if n == name => {}
                        other => scan
                            .errors
                            .push(format!("line {line}: </{name}> closes {other:?}")),
                    },
                }
            }
            Token::CharacterTokens(s) if open.last().is_some_and(|(n, _)| n == "style") => {
                scan.style.push_str(&s);
            }
            Token::ParseError(e) => scan.errors.push(format!("line {line}: {e}")),
            _ => {}
        }
        html5ever::tokenizer::TokenSinkResult::Continue
    }
}

fn scan_html(html: &str) -> Scan {
    use html5ever::tendril::StrTendril;
    use html5ever::tokenizer::{BufferQueue, Tokenizer, TokenizerOpts};
    let input = BufferQueue::default();
    input.push_back(StrTendril::from_slice(html));
    let tok = Tokenizer::new(Sink::default(), TokenizerOpts::default());
    let _ = tok.feed(&input);
    tok.end();
    let mut scan = tok.sink.scan.take();
    let open = tok.sink.open.take();
    if !open.is_empty() {
        scan.errors.push(format!("unclosed at the end: {open:?}"));
    }
    scan
}

/// A self-contained page: parses without an error, every element closed, every local link
/// resolving (anchors to ids, files relative to the page), no external URL, script, frame or
/// style sheet.
fn check_self_contained(page: &Path, scan: &Scan) {
    assert!(
        scan.errors.is_empty(),
        "{}: {:?}",
        page.display(),
        &scan.errors[..scan.errors.len().min(5)]
    );
    let ids = scan.ids();
    assert_eq!(
        ids.len(),
        scan.elements
            .iter()
            .filter(|e| e.attrs.contains_key("id"))
            .count(),
        "duplicate ids"
    );
    for bad in ["script", "iframe", "link", "object", "embed", "base"] {
        assert!(scan.all(bad).is_empty(), "{}: has <{bad}>", page.display());
    }
    assert!(!scan.style.contains("url(") && !scan.style.contains("@import"));
    let dir = page.parent().unwrap();
    for e in &scan.elements {
        for (k, v) in &e.attrs {
            if k == "xmlns" || k.starts_with("xmlns:") {
                continue;
            }
            let lower = v.to_ascii_lowercase();
            assert!(
                !lower.contains("http://")
                    && !lower.contains("https://")
                    && !lower.starts_with("//"),
                "{}: external URL in <{} {k}=\"{v}\">",
                page.display(),
                e.name
            );
            if matches!(k.as_str(), "href" | "src" | "xlink:href") {
                if let Some(anchor) = v.strip_prefix('#') {
                    assert!(ids.contains(anchor), "{}: no id `{anchor}`", page.display());
                } else {
                    assert!(!v.contains(':'), "{}: non-local link {v}", page.display());
                    assert!(
                        dir.join(v).is_file(),
                        "{}: {v} does not resolve",
                        page.display()
                    );
                }
            }
        }
    }
}

/// A second run of the study with the muscle stress F0 lowered (it moves mu_max, so Fig. 2's
/// drawing changes), in a copy of the study's project.
fn changed_study() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = scratch("changed");
        copy_dir(study(), &d);
        let yaml = fs::read_to_string(d.join("pipeline.yaml")).unwrap();
        let changed = yaml.replacen("  F0: 150000.0 ", "  F0: 120000.0 ", 1);
        assert_ne!(yaml, changed);
        fs::write(d.join("pipeline.yaml"), changed).unwrap();
        expect(&d, &["run", "--profile", "test", "-q"], 0);
        d
    })
}
