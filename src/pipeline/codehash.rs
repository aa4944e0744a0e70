//! Code fingerprints: a SHA-256 per *module group* of the source tree.
//!
//! This file is compiled twice: by `build.rs` (which writes the table of the crate's own groups
//! into `OUT_DIR`) and as `swimopt::pipeline::codehash` (so the grouping and hashing rules are
//! unit-tested on temporary trees). It therefore uses only `std` and `sha2`.
//!
//! Grouping rule, for a file at `src/<path>` (paths relative to `src/`, `/`-separated):
//! * `model/**` → `model`, `optim/**` → `optim`: the physics and the optimisers are one unit
//!   each (their modules call each other);
//! * `<dir>/<file>.rs` → `<dir>/<file>` (e.g. `figures/fig2`, `figures/style`, `stages/sweep`);
//! * `<dir>/<sub>/**` → `<dir>/<sub>`;
//! * a top-level file `<file>.rs` → `<file>` (e.g. `lib`, `main`).
//!
//! A group's fingerprint is SHA-256 over, for each file in the group sorted by relative path,
//! the path, a NUL, the length as 8 little-endian bytes and the raw contents. No mtimes, no
//! absolute paths: the same tree gives the same fingerprints on every machine.

use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::Path;

/// Directories whose whole subtree is one group.
pub const WHOLE_DIR_GROUPS: &[&str] = &["model", "optim"];

/// The group a source file (path relative to `src/`, `/`-separated) belongs to.
pub fn group_of(rel: &str) -> String {
    let parts: Vec<&str> = rel.split('/').collect();
    if parts.len() > 1 && WHOLE_DIR_GROUPS.contains(&parts[0]) {
        return parts[0].to_string();
    }
    match parts.len() {
        1 => strip_rs(parts[0]).to_string(),
        2 => format!("{}/{}", parts[0], strip_rs(parts[1])),
        _ => format!("{}/{}", parts[0], parts[1]),
    }
}

fn strip_rs(name: &str) -> &str {
    name.strip_suffix(".rs").unwrap_or(name)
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

/// Code fingerprints (hex SHA-256) of every group of the source tree rooted at `src_dir`.
pub fn fingerprint_tree(src_dir: &Path) -> std::io::Result<BTreeMap<String, String>> {
    let mut groups: BTreeMap<String, Sha256> = BTreeMap::new();
    for rel in list_files(src_dir)? {
        let bytes = std::fs::read(src_dir.join(&rel))?;
        let h = groups.entry(group_of(&rel)).or_default();
        h.update(rel.as_bytes());
        h.update([0u8]);
        h.update((bytes.len() as u64).to_le_bytes());
        h.update(&bytes);
    }
    Ok(groups
        .into_iter()
        .map(|(g, h)| {
            let digest = h.finalize();
            let mut hex = String::with_capacity(64);
            for b in digest.iter() {
                hex.push_str(&format!("{b:02x}"));
            }
            (g, hex)
        })
        .collect())
}

/// The Rust source of the generated table (`CODE_FINGERPRINTS: &[(&str, &str)]`).
pub fn render_table(fps: &BTreeMap<String, String>) -> String {
    let mut s = String::from(
        "/// Code fingerprints of the crate's module groups, computed by build.rs.\n\
         pub static CODE_FINGERPRINTS: &[(&str, &str)] = &[\n",
    );
    for (g, h) in fps {
        s.push_str(&format!("    ({g:?}, {h:?}),\n"));
    }
    s.push_str("];\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;

    fn tree() -> tempfile::TempDir {
        let d = tempfile::tempdir().unwrap();
        let src = d.path();
        for (p, body) in [
            ("lib.rs", "pub mod model;\n"),
            ("model/mod.rs", "pub mod shape;\n"),
            ("model/shape.rs", "pub fn d() {}\n"),
            ("figures/fig2.rs", "// Fig. 2\npub fn draw() {}\n"),
            ("figures/fig3.rs", "pub fn draw() {}\n"),
            ("figures/style.rs", "pub const W: u32 = 1;\n"),
            ("stages/sweep.rs", "pub fn run() {}\n"),
            ("pipeline/store/mod.rs", "\n"),
        ] {
            let f = src.join(p);
            fs::create_dir_all(f.parent().unwrap()).unwrap();
            fs::write(f, body).unwrap();
        }
        d
    }

    #[test]
    fn files_are_grouped_by_module() {
        assert_eq!(group_of("model/shape.rs"), "model");
        assert_eq!(group_of("model/sub/x.rs"), "model");
        assert_eq!(group_of("figures/fig2.rs"), "figures/fig2");
        assert_eq!(group_of("pipeline/store/mod.rs"), "pipeline/store");
        assert_eq!(group_of("lib.rs"), "lib");
    }

    #[test]
    fn editing_a_comment_in_one_figure_changes_only_that_figure() {
        let d = tree();
        let before = fingerprint_tree(d.path()).unwrap();
        fs::write(
            d.path().join("figures/fig2.rs"),
            "// Fig. 2, restyled\npub fn draw() {}\n",
        )
        .unwrap();
        let after = fingerprint_tree(d.path()).unwrap();
        let changed: Vec<&String> = before
            .keys()
            .filter(|g| before.get(*g) != after.get(*g))
            .collect();
        assert_eq!(changed, vec!["figures/fig2"]);
    }

    #[test]
    fn editing_the_model_changes_the_model_group_only() {
        let d = tree();
        let before = fingerprint_tree(d.path()).unwrap();
        fs::write(d.path().join("model/shape.rs"), "pub fn d() { }\n").unwrap();
        let after = fingerprint_tree(d.path()).unwrap();
        let changed: Vec<&String> = before
            .keys()
            .filter(|g| before.get(*g) != after.get(*g))
            .collect();
        assert_eq!(changed, vec!["model"]);
    }

    #[test]
    fn fingerprints_do_not_depend_on_where_the_tree_is_or_its_mtimes() {
        let a = tree();
        let b = tree();
        assert_eq!(
            fingerprint_tree(a.path()).unwrap(),
            fingerprint_tree(b.path()).unwrap()
        );
    }
}
