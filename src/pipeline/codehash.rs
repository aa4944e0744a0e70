//! Code fingerprints derived from the source, as cargo derives a unit's dependencies from what
//! the compiler read rather than from a list kept by hand.
//!
//! This file is compiled twice: by `build.rs`, which writes the table of the crate's modules
//! into `OUT_DIR` (read by [`super::code`]), and as a test module of the library, so that the
//! rules below are unit-tested on temporary trees. It therefore uses only `std`, `sha2` and
//! `proc-macro2`.
//!
//! * **Modules.** `src/<p>.rs` and `src/<p>/mod.rs` are the module `<p>` with `/` read as `::`
//!   (`stages/sweep.rs` is `stages::sweep`); `lib.rs` and `main.rs` are crate roots.
//! * **Token hash.** A module's own hash is SHA-256 over its file's tokens as `proc-macro2`
//!   lexes them, so comments, formatting and doc comments (which lex as `#[doc]` attributes,
//!   dropped here) change nothing; items under `#[cfg(test)]` are dropped too (tests make no
//!   artefact).
//! * **Imports.** Every path in the tokens that starts with `crate::`, `super::`, `self::` or
//!   the name of a child module the file declares (`mod x;`), in a `use` or in code, names the
//!   longest prefix of it that is a module of the tree: those are the module's direct
//!   dependencies. A child module counts only when a path names it (re-exports are paths).
//! * **Closure.** A stage's code fingerprint covers its own module's dependency closure: every
//!   module reachable through imports, each with its token hash. An edit of a module changes the
//!   fingerprint of exactly the stages whose closure contains it.
//!
//! No mtimes, no absolute paths: the same tree gives the same table on every machine.

use proc_macro2::{Delimiter, Spacing, TokenStream, TokenTree};
use sha2::{Digest, Sha256};
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::str::FromStr;

/// The name of the crate roots in the table. They hold module declarations only, so no path
/// resolves to them.
pub const ROOT: &str = "crate";

/// One module of the source tree.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ModuleCode {
    /// Hex SHA-256 of its tokens (see the module documentation).
    pub hash: String,
    /// Modules its paths name (without itself), sorted.
    pub imports: BTreeSet<String>,
}

/// The module of a source file (path relative to `src/`, `/`-separated), or `None` for a file
/// that is not Rust source. The crate roots (`lib.rs`, `main.rs`) are the module [`ROOT`].
pub fn module_of(rel: &str) -> Option<String> {
    let stem = rel.strip_suffix(".rs")?;
    let stem = stem.strip_suffix("/mod").unwrap_or(stem);
    if stem == "lib" || stem == "main" {
        return Some(ROOT.to_string());
    }
    Some(stem.replace('/', "::"))
}

/// All files under `dir` (recursively), as `/`-separated paths relative to `dir`, sorted.
pub fn list_files(dir: &Path) -> std::io::Result<Vec<String>> {
    let mut out = Vec::new();
    walk(dir, "", &mut out)?;
    out.sort();
    Ok(out)
}

fn walk(dir: &Path, prefix: &str, out: &mut Vec<String>) -> std::io::Result<()> {
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') {
            continue;
        }
        let rel = if prefix.is_empty() {
            name.clone()
        } else {
            format!("{prefix}/{name}")
        };
        let ty = entry.file_type()?;
        if ty.is_dir() {
            walk(&entry.path(), &rel, out)?;
        } else if ty.is_file() {
            out.push(rel);
        }
    }
    Ok(())
}

/// Every module of the tree rooted at `src_dir`, with its token hash and imports. The two crate
/// roots (`lib.rs`, `main.rs`) are merged into the module [`ROOT`].
pub fn scan_tree(src_dir: &Path) -> Result<BTreeMap<String, ModuleCode>, String> {
    let files: Vec<(String, String)> = list_files(src_dir)
        .map_err(|e| format!("{}: {e}", src_dir.display()))?
        .into_iter()
        .filter_map(|rel| module_of(&rel).map(|m| (rel, m)))
        .collect();
    let known: BTreeSet<String> = files.iter().map(|(_, m)| m.clone()).collect();
    let mut out: BTreeMap<String, (Sha256, BTreeSet<String>)> = BTreeMap::new();
    for (rel, module) in &files {
        let text = std::fs::read_to_string(src_dir.join(rel)).map_err(|e| format!("{rel}: {e}"))?;
        let tokens = TokenStream::from_str(&text).map_err(|e| format!("{rel}: {e}"))?;
        let kept = strip(tokens);
        let entry = out.entry(module.clone()).or_default();
        entry.0.update(rel.as_bytes());
        entry.0.update([0u8]);
        entry.0.update(canonical(&kept).as_bytes());
        let mut paths = Vec::new();
        collect_paths(&kept, module, &mut BTreeSet::new(), &mut paths);
        for (scope, children, path) in paths {
            if let Some(dep) = resolve(&scope, &children, &path, &known) {
                if dep != *module {
                    entry.1.insert(dep);
                }
            }
        }
    }
    Ok(out
        .into_iter()
        .map(|(m, (h, imports))| {
            (
                m,
                ModuleCode {
                    hash: hex(&h.finalize()),
                    imports,
                },
            )
        })
        .collect())
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The tokens without doc attributes and without `#[cfg(test)]` items (an inner
/// `#![cfg(test)]` drops everything).
fn strip(tokens: TokenStream) -> Vec<TokenTree> {
    let trees: Vec<TokenTree> = tokens.into_iter().collect();
    let mut out = Vec::with_capacity(trees.len());
    let mut i = 0;
    while i < trees.len() {
        if let Some((attr, len)) = attribute_at(&trees, i) {
            let inner = matches!(&trees[i + 1], TokenTree::Punct(p) if p.as_char() == '!');
            if is_cfg_test(&attr) {
                if inner {
                    return Vec::new();
                }
                i = item_end(&trees, i + len);
                continue;
            }
            if is_doc(&attr) {
                i += len;
                continue;
            }
        }
        out.push(match &trees[i] {
            TokenTree::Group(g) => {
                let inner: TokenStream = strip(g.stream()).into_iter().collect();
                let mut ng = proc_macro2::Group::new(g.delimiter(), inner);
                ng.set_span(g.span());
                TokenTree::Group(ng)
            }
            t => t.clone(),
        });
        i += 1;
    }
    out
}

/// An attribute `#[…]` or `#![…]` starting at `i`: its bracket contents and its length in
/// token trees.
fn attribute_at(trees: &[TokenTree], i: usize) -> Option<(TokenStream, usize)> {
    let TokenTree::Punct(p) = &trees[i] else {
        return None;
    };
    if p.as_char() != '#' {
        return None;
    }
    let (k, len) = match trees.get(i + 1) {
        Some(TokenTree::Punct(b)) if b.as_char() == '!' => (i + 2, 3),
        _ => (i + 1, 2),
    };
    match trees.get(k) {
        Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Bracket => Some((g.stream(), len)),
        _ => None,
    }
}

fn is_doc(attr: &TokenStream) -> bool {
    matches!(attr.clone().into_iter().next(), Some(TokenTree::Ident(i)) if i == "doc")
}

fn is_cfg_test(attr: &TokenStream) -> bool {
    let t: Vec<TokenTree> = attr.clone().into_iter().collect();
    match t.as_slice() {
        [TokenTree::Ident(cfg), TokenTree::Group(g)] if cfg == "cfg" => {
            let inner: Vec<TokenTree> = g.stream().into_iter().collect();
            matches!(inner.as_slice(), [TokenTree::Ident(x)] if x == "test")
        }
        _ => false,
    }
}

/// The index after the item that starts at `i` (after its attributes): the first `;` or brace
/// group at this level, inclusive.
fn item_end(trees: &[TokenTree], mut i: usize) -> usize {
    while let Some((_, len)) = attribute_at(trees, i).filter(|_| i < trees.len()) {
        i += len;
    }
    while i < trees.len() {
        match &trees[i] {
            TokenTree::Punct(p) if p.as_char() == ';' => return i + 1,
            TokenTree::Group(g) if g.delimiter() == Delimiter::Brace => return i + 1,
            _ => i += 1,
        }
    }
    i
}

/// A canonical text of tokens: what the compiler sees, independent of layout.
fn canonical(trees: &[TokenTree]) -> String {
    let mut s = String::new();
    write_canonical(trees, &mut s);
    s
}

fn write_canonical(trees: &[TokenTree], s: &mut String) {
    for t in trees {
        match t {
            TokenTree::Ident(i) => {
                s.push('I');
                s.push_str(&i.to_string());
            }
            TokenTree::Punct(p) => {
                s.push('P');
                s.push(p.as_char());
                s.push(if p.spacing() == Spacing::Joint {
                    'j'
                } else {
                    'a'
                });
            }
            TokenTree::Literal(l) => {
                s.push('L');
                s.push_str(&l.to_string());
            }
            TokenTree::Group(g) => {
                s.push('G');
                s.push(match g.delimiter() {
                    Delimiter::Parenthesis => '(',
                    Delimiter::Brace => '{',
                    Delimiter::Bracket => '[',
                    Delimiter::None => '_',
                });
                let inner: Vec<TokenTree> = g.stream().into_iter().collect();
                write_canonical(&inner, s);
                s.push('E');
            }
        }
        s.push('\0');
    }
}

/// A path found in `scope` (a module, or an inline module inside one) with the child modules
/// declared there: `(scope, children, segments)`.
type FoundPath = (String, BTreeSet<String>, Vec<String>);

/// Every path of `trees` (see [`resolve`] for which name modules). `children` collects the
/// `mod x;` declarations of this scope; inline `mod x { … }` bodies are scanned as the scope
/// `scope::x`.
fn collect_paths(
    trees: &[TokenTree],
    scope: &str,
    children: &mut BTreeSet<String>,
    out: &mut Vec<FoundPath>,
) {
    // Child module declarations first: a path may name a child declared below it.
    for w in trees.windows(3) {
        if let [TokenTree::Ident(m), TokenTree::Ident(name), TokenTree::Punct(p)] = w {
            if m == "mod" && p.as_char() == ';' {
                children.insert(name.to_string());
            }
        }
    }
    let mut found: Vec<Vec<String>> = Vec::new();
    let mut i = 0;
    while i < trees.len() {
        match &trees[i] {
            // `mod x;` declares (not a path); `mod x { … }` is scanned as the scope `scope::x`.
            TokenTree::Ident(m) if m == "mod" => match (trees.get(i + 1), trees.get(i + 2)) {
                (Some(TokenTree::Ident(name)), Some(TokenTree::Group(g)))
                    if g.delimiter() == Delimiter::Brace =>
                {
                    let inner: Vec<TokenTree> = g.stream().into_iter().collect();
                    let sub = join(scope, &name.to_string());
                    collect_paths(&inner, &sub, &mut BTreeSet::new(), out);
                    i += 3;
                }
                (Some(TokenTree::Ident(_)), _) => i += 2,
                _ => i += 1,
            },
            // `pub(crate)`, `pub(super)`: a visibility, not a path.
            TokenTree::Ident(v) if v == "pub" => {
                let restricted = matches!(trees.get(i + 1),
                    Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Parenthesis);
                i += if restricted { 2 } else { 1 };
            }
            TokenTree::Ident(first) if !after_path_sep(trees, i) => {
                let mut segs = vec![first.to_string()];
                i = path_rest(trees, i + 1, &mut segs, &mut found);
                found.push(segs);
            }
            TokenTree::Group(g) => {
                let inner: Vec<TokenTree> = g.stream().into_iter().collect();
                collect_paths(&inner, scope, &mut children.clone(), out);
                i += 1;
            }
            _ => i += 1,
        }
    }
    for segs in found {
        out.push((scope.to_string(), children.clone(), segs));
    }
}

fn join(a: &str, b: &str) -> String {
    if a.is_empty() {
        b.to_string()
    } else {
        format!("{a}::{b}")
    }
}

fn is_sep(trees: &[TokenTree], i: usize) -> bool {
    matches!(
        (trees.get(i), trees.get(i + 1)),
        (Some(TokenTree::Punct(a)), Some(TokenTree::Punct(b)))
            if a.as_char() == ':' && a.spacing() == Spacing::Joint && b.as_char() == ':'
    )
}

/// Whether the identifier at `i` continues a path (`…::ident`).
fn after_path_sep(trees: &[TokenTree], i: usize) -> bool {
    i >= 2 && is_sep(trees, i - 2)
}

/// Reads `::seg::seg…` after `segs` starting at `i`; a `::{…}` use tree adds its paths to
/// `found`. Returns the index after the path.
fn path_rest(
    trees: &[TokenTree],
    mut i: usize,
    segs: &mut Vec<String>,
    found: &mut Vec<Vec<String>>,
) -> usize {
    while is_sep(trees, i) {
        match trees.get(i + 2) {
            Some(TokenTree::Ident(id)) => {
                segs.push(id.to_string());
                i += 3;
            }
            Some(TokenTree::Group(g)) if g.delimiter() == Delimiter::Brace => {
                use_tree(g.stream(), segs, found);
                return i + 3;
            }
            _ => return i + 2,
        }
    }
    i
}

/// The paths of a `use` tree group `{a::b, c::{d, e}, self}` below `prefix`.
fn use_tree(group: TokenStream, prefix: &[String], found: &mut Vec<Vec<String>>) {
    let trees: Vec<TokenTree> = group.into_iter().collect();
    let mut i = 0;
    while i < trees.len() {
        match &trees[i] {
            TokenTree::Ident(id) if id == "self" => {
                found.push(prefix.to_vec());
                i += 1;
            }
            TokenTree::Ident(id) => {
                let mut segs = prefix.to_vec();
                segs.push(id.to_string());
                i = path_rest(&trees, i + 1, &mut segs, found);
                found.push(segs);
            }
            TokenTree::Group(g) if g.delimiter() == Delimiter::Brace => {
                use_tree(g.stream(), prefix, found);
                i += 1;
            }
            _ => i += 1,
        }
    }
}

/// The module a path names, if any: the longest prefix of its absolute form that is a known
/// module. Paths start with `crate`, `super` (repeated), `self`, or a child module of `scope`.
fn resolve(
    scope: &str,
    children: &BTreeSet<String>,
    segs: &[String],
    known: &BTreeSet<String>,
) -> Option<String> {
    let mut base: Vec<&str> = if scope.is_empty() {
        Vec::new()
    } else {
        scope.split("::").collect()
    };
    let mut rest = segs;
    match rest.first().map(String::as_str) {
        Some("crate") => {
            base.clear();
            rest = &rest[1..];
        }
        Some("self") => rest = &rest[1..],
        Some("super") => {
            while rest.first().map(String::as_str) == Some("super") {
                base.pop()?;
                rest = &rest[1..];
            }
        }
        Some(first) if children.contains(first) => {}
        _ => return None,
    }
    let mut abs: Vec<&str> = base;
    abs.extend(rest.iter().map(String::as_str));
    // The crate roots hold only module declarations: never a dependency.
    (1..=abs.len())
        .rev()
        .map(|k| abs[..k].join("::"))
        .find(|m| m != ROOT && known.contains(m))
}

/// Every module reachable from `module` through imports, itself included.
pub fn closure(modules: &BTreeMap<String, ModuleCode>, module: &str) -> BTreeSet<String> {
    let mut seen = BTreeSet::new();
    let mut stack = vec![module.to_string()];
    while let Some(m) = stack.pop() {
        if !seen.insert(m.clone()) {
            continue;
        }
        if let Some(c) = modules.get(&m) {
            stack.extend(c.imports.iter().cloned());
        }
    }
    seen
}

/// The Rust source of the generated tables: `CODE_MODULES: &[(module, token hash, &[imports])]`.
pub fn render_table(modules: &BTreeMap<String, ModuleCode>) -> String {
    let mut s = String::from(
        "/// The crate's modules: (path, token hash, direct imports), computed by build.rs.\n\
         pub static CODE_MODULES: &[(&str, &str, &[&str])] = &[\n",
    );
    for (m, c) in modules {
        let imports: Vec<String> = c.imports.iter().map(|i| format!("{i:?}")).collect();
        s.push_str(&format!(
            "    ({m:?}, {:?}, &[{}]),\n",
            c.hash,
            imports.join(", ")
        ));
    }
    s.push_str("];\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;

    const FILES: &[(&str, &str)] = &[
        ("lib.rs", "pub mod model;\npub mod figures;\npub mod stages;\n"),
        ("model/mod.rs", "mod shape;\npub use shape::d;\n"),
        ("model/shape.rs", "/// Height.\npub fn d() -> f64 { 1.0 }\n"),
        ("figures/mod.rs", "pub mod fig2;\npub mod style;\npub use style::W;\n"),
        (
            "figures/fig2.rs",
            "// Fig. 2\nuse super::style::W;\nuse crate::{model, stages::common::f64s};\n\
             pub fn draw() -> f64 { f64s() * W as f64 * model::d() }\n",
        ),
        ("figures/style.rs", "pub const W: u32 = 1;\n"),
        ("stages/mod.rs", "pub mod common;\npub mod sweep;\n"),
        (
            "stages/common.rs",
            "pub(crate) fn f64s() -> f64 { 2.0 }\npub(super) const K: u8 = 1;\n",
        ),
        (
            "stages/sweep.rs",
            "pub fn run() -> f64 { crate::model::d() }\n\
             #[cfg(test)]\nmod tests { use crate::figures::fig2; #[test] fn t() { fig2::draw(); } }\n",
        ),
    ];

    fn tree() -> tempfile::TempDir {
        let d = tempfile::tempdir().unwrap();
        for (p, body) in FILES {
            let f = d.path().join(p);
            fs::create_dir_all(f.parent().unwrap()).unwrap();
            fs::write(f, body).unwrap();
        }
        d
    }

    fn edit(d: &tempfile::TempDir, rel: &str, body: &str) {
        fs::write(d.path().join(rel), body).unwrap();
    }

    fn changed(a: &BTreeMap<String, ModuleCode>, b: &BTreeMap<String, ModuleCode>) -> Vec<String> {
        a.keys()
            .filter(|m| a.get(*m) != b.get(*m))
            .cloned()
            .collect()
    }

    /// The closure of each module with its hashes (what a stage's fingerprint holds).
    fn fingerprints(t: &BTreeMap<String, ModuleCode>) -> BTreeMap<String, Vec<(String, String)>> {
        t.keys()
            .map(|m| {
                let fp = closure(t, m)
                    .into_iter()
                    .map(|d| (d.clone(), t[&d].hash.clone()))
                    .collect();
                (m.clone(), fp)
            })
            .collect()
    }

    #[test]
    fn files_map_to_modules() {
        assert_eq!(module_of("model/shape.rs").unwrap(), "model::shape");
        assert_eq!(module_of("model/mod.rs").unwrap(), "model");
        assert_eq!(
            module_of("stages/report/checks/mod.rs").unwrap(),
            "stages::report::checks"
        );
        assert_eq!(module_of("lib.rs").unwrap(), ROOT);
        assert_eq!(module_of("fonts/DejaVu.ttf"), None);
    }

    #[test]
    fn imports_are_derived_from_use_and_code_paths() {
        let d = tree();
        let t = scan_tree(d.path()).unwrap();
        let imports = |m: &str| t[m].imports.iter().cloned().collect::<Vec<_>>();
        assert_eq!(
            imports("figures::fig2"),
            ["figures::style", "model", "stages::common"]
        );
        // A re-export is a path to the child module; a declaration is not.
        assert_eq!(imports("model"), ["model::shape"]);
        assert_eq!(imports("figures"), ["figures::style"]);
        // A path in code (no `use`); the test module's import of fig2 does not count.
        assert_eq!(imports("stages::sweep"), ["model"]);
        // `pub(crate)` and `pub(super)` are visibilities, not paths to the root or the parent.
        assert!(imports("stages::common").is_empty());
        assert_eq!(
            closure(&t, "figures::fig2").into_iter().collect::<Vec<_>>(),
            [
                "figures::fig2",
                "figures::style",
                "model",
                "model::shape",
                "stages::common"
            ]
        );
    }

    #[test]
    fn comments_doc_comments_formatting_and_tests_change_no_fingerprint() {
        let d = tree();
        let before = scan_tree(d.path()).unwrap();
        edit(
            &d,
            "model/shape.rs",
            "//! The body shape (eq. 9).\n\n/// Height d(x), reworded.\npub fn d()\n    -> f64 {\n    1.0 // one\n}\n",
        );
        edit(
            &d,
            "stages/sweep.rs",
            "pub fn run() -> f64 { crate::model::d() }\n#[cfg(test)]\nmod tests { #[test] fn other() {} }\n",
        );
        let after = scan_tree(d.path()).unwrap();
        assert_eq!(fingerprints(&before), fingerprints(&after));
    }

    #[test]
    fn a_code_edit_changes_exactly_the_fingerprints_whose_closure_holds_it() {
        let d = tree();
        let before = scan_tree(d.path()).unwrap();
        edit(
            &d,
            "stages/common.rs",
            "pub(crate) fn f64s() -> f64 { 3.0 }\n",
        );
        let after = scan_tree(d.path()).unwrap();
        assert_eq!(changed(&before, &after), ["stages::common"]);
        let (fa, fb) = (fingerprints(&before), fingerprints(&after));
        let moved: Vec<&String> = fa.keys().filter(|m| fa[*m] != fb[*m]).collect();
        // fig2 reads stages::common (the drift the hand-kept lists had); sweep does not.
        assert_eq!(moved, ["figures::fig2", "stages::common"]);
    }

    #[test]
    fn the_table_does_not_depend_on_where_the_tree_is() {
        let (a, b) = (tree(), tree());
        assert_eq!(
            render_table(&scan_tree(a.path()).unwrap()),
            render_table(&scan_tree(b.path()).unwrap())
        );
    }
}
