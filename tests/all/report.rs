//! The `report` stage through the built binary on the `test` profile of the real
//! `pipeline.yaml`: it runs after the study's stages, publishes `figures/REPORT.md` and
//! `figures/report.json`, both parse and list every claim of `figures::report::checks` with a
//! computed verdict.

use serde_json::Value;
use std::collections::BTreeSet;
use std::fs;
use swimopt::figures::report::checks::{self, Study};

use crate::harness::{copy_dir, ok_in, repo_root, study_project};

/// A temporary project: the repository's pipeline.yaml and a copy of its whole data/ (the
/// report reads the measured periods and speeds besides the outlines).
fn project() -> tempfile::TempDir {
    let d = study_project();
    copy_dir(&repo_root().join("data"), &d.path().join("data"));
    d
}

fn claim_ids() -> Vec<&'static str> {
    checks::all(&Study::default())
        .iter()
        .map(|c| c.id)
        .collect()
}

#[test]
fn the_report_lists_every_claim_with_a_computed_verdict() {
    let dir = project();
    ok_in(
        dir.path(),
        &["run", "--profile", "test", "--only", "report", "-q"],
    );
    let ids = claim_ids();
    assert_eq!(
        ids.iter().collect::<BTreeSet<_>>().len(),
        ids.len(),
        "claim ids must be unique: {ids:?}"
    );
    assert!(ids.len() >= 38, "{} claims", ids.len());

    let doc: Value = serde_json::from_str(
        &fs::read_to_string(dir.path().join("figures/test/report.json")).unwrap(),
    )
    .unwrap();
    let claims = doc["claims"].as_array().unwrap();
    let listed: Vec<&str> = claims.iter().map(|c| c["id"].as_str().unwrap()).collect();
    assert_eq!(listed, ids);
    let labels = ["reproduced", "partly", "not_reproduced", "not_testable"];
    for c in claims {
        let v = c["verdict"].as_str().unwrap();
        assert!(labels.contains(&v), "{}: verdict {v}", c["id"]);
        for key in ["section", "statement", "rule", "measured"] {
            assert!(
                !c[key].as_str().unwrap().is_empty(),
                "{}: empty {key}",
                c["id"]
            );
        }
        assert!(c["numbers"].is_object());
        let differs = v == "partly" || v == "not_reproduced";
        assert_eq!(
            c.get("why_differs").is_some(),
            differs,
            "{}: why_differs",
            c["id"]
        );
        if differs {
            let cause = c["why_differs"]["cause"].as_str().unwrap();
            assert!(
                ["model", "convergence", "range", "unknown"].contains(&cause),
                "{cause}"
            );
            assert!(!c["why_differs"]["evidence"].as_str().unwrap().is_empty());
        }
    }
    // The CMA-ES check per mass (interface 4).
    let check = doc["cmaes_check"].as_array().unwrap();
    assert_eq!(check.len(), 2);
    for row in check {
        for key in [
            "m",
            "pi_U_max",
            "cmaes_U_max",
            "pi_COT_min",
            "cmaes_COT_min",
        ] {
            assert!(row.get(key).is_some(), "cmaes_check lacks {key}: {row}");
        }
    }
    let summary = doc["summary"].as_object().unwrap();
    let total: u64 = summary.values().map(|v| v.as_u64().unwrap()).sum();
    assert_eq!(total as usize, ids.len());
    assert_eq!(doc["masses"].as_array().unwrap().len(), 2);

    let md = fs::read_to_string(dir.path().join("figures/test/REPORT.md")).unwrap();
    assert!(md.starts_with("# Reproduction report"));
    let table_rows = md
        .lines()
        .filter(|l| l.starts_with("| ") && l.contains("| **"))
        .count();
    assert_eq!(table_rows, ids.len());
    for (c, id) in claims.iter().zip(&ids) {
        let heading = md
            .lines()
            .find(|l| l.starts_with("## ") && l.contains(&format!("`{id}`")))
            .unwrap_or_else(|| panic!("no section for {id}"));
        assert!(heading.len() > id.len());
        let label = c["verdict"].as_str().unwrap().replace('_', " ");
        let row = md
            .lines()
            .find(|l| l.starts_with("| ") && l.contains(&format!("`{id}`")))
            .unwrap();
        assert!(row.contains(&format!("**{label}**")), "{row}");
    }
    for (label, key) in [
        ("reproduced", "reproduced"),
        ("partly", "partly"),
        ("not reproduced", "not_reproduced"),
        ("not testable", "not_testable"),
    ] {
        let n = summary[key].as_u64().unwrap();
        assert!(md.contains(&format!("{n} {label}")), "summary of {label}");
    }
    let differing = claims
        .iter()
        .filter(|c| c.get("why_differs").is_some())
        .count();
    assert_eq!(md.matches("**Why it differs — ").count(), differing);

    // A second run is fresh and republishes nothing different.
    let before = fs::read(dir.path().join("figures/test/REPORT.md")).unwrap();
    ok_in(
        dir.path(),
        &["run", "--profile", "test", "--only", "report", "-q"],
    );
    assert_eq!(
        fs::read(dir.path().join("figures/test/REPORT.md")).unwrap(),
        before
    );
}
