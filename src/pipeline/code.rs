//! The code fingerprints of this build (computed by `build.rs`, see [`super::codehash`]).

use std::collections::BTreeMap;

include!(concat!(env!("OUT_DIR"), "/code_fingerprints.rs"));

/// The fingerprint recorded for a group that has no source files (yet).
pub const ABSENT: &str = "absent";

/// Code fingerprints by module group.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CodeFingerprints {
    table: BTreeMap<String, String>,
}

impl CodeFingerprints {
    /// The fingerprints compiled into this binary.
    pub fn builtin() -> Self {
        Self {
            table: CODE_FINGERPRINTS
                .iter()
                .map(|(g, h)| (g.to_string(), h.to_string()))
                .collect(),
        }
    }

    /// Test hook: `spec` is `group=salt[,group=salt…]`; each named group's fingerprint is
    /// replaced by a hash of (fingerprint, salt), as if its source had been edited. The CLI
    /// reads it from `SWIMOPT_TEST_CODE_SALT`.
    pub fn with_salt(mut self, spec: &str) -> Self {
        for item in spec.split(',').filter(|s| !s.is_empty()) {
            if let Some((g, salt)) = item.split_once('=') {
                let old = self.get(g);
                self.table.insert(
                    g.to_string(),
                    super::fingerprint::sha256_hex(format!("{old}:{salt}").as_bytes()),
                );
            }
        }
        self
    }

    /// The fingerprint of a group ([`ABSENT`] if the group has no files).
    pub fn get(&self, group: &str) -> String {
        self.table
            .get(group)
            .cloned()
            .unwrap_or_else(|| ABSENT.to_string())
    }

    /// All groups.
    pub fn all(&self) -> &BTreeMap<String, String> {
        &self.table
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_builtin_table_has_the_engine_groups() {
        let c = CodeFingerprints::builtin();
        assert_ne!(c.get("pipeline/code"), ABSENT);
        assert_ne!(c.get("model"), ABSENT);
        assert_eq!(c.get("figures/no_such_figure"), ABSENT);
    }
}
