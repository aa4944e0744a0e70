//! The code fingerprints of this build: every module's token hash and imports, computed by
//! `build.rs` ([`super::codehash`]), and the dependency closure a stage's fingerprint covers.

use std::collections::{BTreeMap, BTreeSet};

include!(concat!(env!("OUT_DIR"), "/code_fingerprints.rs"));

/// SHA-256 of the Cargo.lock the binary was built with (computed by `build.rs`).
pub const CARGO_LOCK_SHA256: &str = env!("SWIMOPT_CARGO_LOCK_SHA256");

/// The fingerprint recorded for a module that has no source file.
pub const ABSENT: &str = "absent";

/// Code fingerprints by module (`stages::sweep`, `model::muscle` …, without the crate name).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CodeFingerprints {
    hashes: BTreeMap<String, String>,
    imports: BTreeMap<String, Vec<String>>,
}

impl CodeFingerprints {
    /// The fingerprints compiled into this binary.
    pub fn builtin() -> Self {
        Self {
            hashes: CODE_MODULES
                .iter()
                .map(|(m, h, _)| (m.to_string(), h.to_string()))
                .collect(),
            imports: CODE_MODULES
                .iter()
                .map(|(m, _, i)| (m.to_string(), i.iter().map(|s| s.to_string()).collect()))
                .collect(),
        }
    }

    /// Test hook: `spec` is `module=salt[,module=salt…]`; each named module's hash is replaced by
    /// a hash of (hash, salt), as if its source had been edited. The CLI reads it from
    /// `SWIMOPT_TEST_CODE_SALT`.
    pub fn with_salt(mut self, spec: &str) -> Self {
        for item in spec.split(',').filter(|s| !s.is_empty()) {
            if let Some((m, salt)) = item.split_once('=') {
                let old = self.get(m);
                self.hashes.insert(
                    m.to_string(),
                    super::fingerprint::sha256_hex(format!("{old}:{salt}").as_bytes()),
                );
            }
        }
        self
    }

    /// The token hash of a module ([`ABSENT`] if there is no such module).
    pub fn get(&self, module: &str) -> String {
        self.hashes
            .get(module)
            .cloned()
            .unwrap_or_else(|| ABSENT.to_string())
    }

    /// Every module with its token hash.
    pub fn all(&self) -> &BTreeMap<String, String> {
        &self.hashes
    }

    /// Every module with the modules its paths name (the import graph of the sources).
    pub fn imports(&self) -> &BTreeMap<String, Vec<String>> {
        &self.imports
    }

    /// The code part of a fingerprint for the module `module_path` (as `module_path!()` gives
    /// it, the crate name first): every module of its import closure with its token hash.
    pub fn closure(&self, module_path: &str) -> BTreeMap<String, String> {
        let start = crate_relative(module_path);
        let mut seen = BTreeSet::new();
        let mut stack = vec![start.to_string()];
        while let Some(m) = stack.pop() {
            if seen.insert(m.clone()) {
                stack.extend(self.imports.get(&m).into_iter().flatten().cloned());
            }
        }
        seen.into_iter()
            .map(|m| (m.clone(), self.get(&m)))
            .collect()
    }
}

/// `swimopt::stages::sweep` → `stages::sweep`.
pub fn crate_relative(module_path: &str) -> &str {
    module_path.split_once("::").map_or("", |(_, rest)| rest)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_builtin_table_has_the_study_and_a_figure_closure_holds_what_it_imports() {
        let c = CodeFingerprints::builtin();
        assert_ne!(c.get("pipeline::code"), ABSENT);
        assert_ne!(c.get("model::swimmer"), ABSENT);
        assert_eq!(c.get("figures::no_such_figure"), ABSENT);
        let sweep = c.closure("swimopt::stages::sweep");
        for m in [
            "stages::sweep",
            "stages::common",
            "model::swimmer",
            "optim::mocmaes",
        ] {
            assert!(sweep.contains_key(m), "{m} in {:?}", sweep.keys());
        }
        assert!(!sweep.keys().any(|m| m.starts_with("figures")));
        // The drift of the hand-kept lists: fig2 reads frames through stages::common.
        let fig2 = c.closure("swimopt::figures::fig2");
        assert!(fig2.contains_key("figures::style"));
    }

    #[test]
    fn a_salted_module_changes_the_closures_that_hold_it() {
        let c = CodeFingerprints::builtin();
        let salted = c.clone().with_salt("figures::style=edited");
        assert_ne!(
            c.closure("swimopt::figures::fig2"),
            salted.closure("swimopt::figures::fig2")
        );
        assert_eq!(
            c.closure("swimopt::stages::sweep"),
            salted.closure("swimopt::stages::sweep")
        );
    }
}
