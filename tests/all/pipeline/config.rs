//! `pipeline.yaml`: the project's is valid in every profile; malformed configs exit 2 naming the
//! field; typos get the closest valid key.

use super::*;

#[test]
fn the_projects_pipeline_yaml_is_valid_in_every_profile() {
    let cfg = Path::new(env!("CARGO_MANIFEST_DIR")).join("pipeline.yaml");
    let store = tempfile::tempdir().unwrap();
    for profile in [None, Some("paper"), Some("quick"), Some("test")] {
        let mut args = vec!["dag", "--config", cfg.to_str().unwrap()];
        if let Some(p) = profile {
            args.extend(["--profile", p]);
        }
        let o = Command::new(BIN).args(&args).output().unwrap();
        assert_eq!(
            o.status.code(),
            Some(0),
            "{profile:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let text = String::from_utf8(o.stdout).unwrap();
        assert!(text.contains("fig2\n"), "{text}");
    }
    let o = Command::new(BIN)
        .args([
            "status",
            "--config",
            cfg.to_str().unwrap(),
            "--profile",
            "paper",
        ])
        .args(["--store", store.path().to_str().unwrap()])
        .output()
        .unwrap();
    let text = String::from_utf8(o.stdout).unwrap();
    // 40 masses × 4 seeds sweeps.
    let sweeps = text
        .lines()
        .filter(|l| {
            l.split_whitespace()
                .nth(1)
                .is_some_and(|id| id.starts_with("sweep["))
        })
        .count();
    assert_eq!(sweeps, 160, "{text}");
}

/// (variant of the toy config, field path the message must name)
const MALFORMED: &[(&str, &str)] = &[
    ("modle: {}\n", "modle"),
    ("model: {F00: 1.0}\n", "model.F00"),
    ("model: {rho: -1.0}\n", "model.rho"),
    ("model: {mu0: 1.5}\n", "model.mu0"),
    ("model: {N: many}\n", "model.N"),
    ("model: {root_choice: biggest}\n", "model.root_choice"),
    ("bounds: {log10_Re: [8.5, 2.0]}\n", "bounds.log10_Re"),
    ("bounds: {hT_over_L: [0.0, 0.4]}\n", "bounds.hT_over_L"),
    ("bounds: {C3: [0.0, 1.0]}\n", "bounds.C3"),
    ("optimiser: {population: 1}\n", "optimiser.population"),
    (
        "optimiser: {population: \"many\"}\n",
        "optimiser.population",
    ),
    ("optimiser: {sigma0: 0.0}\n", "optimiser.sigma0"),
    (
        "optimiser: {success_rule: sometimes}\n",
        "optimiser.success_rule",
    ),
    (
        "optimiser: {covariance_update: rank_one}\n",
        "optimiser.covariance_update",
    ),
    (
        "optimiser: {reference_point: {polcy: fixed}}\n",
        "optimiser.reference_point.polcy",
    ),
    (
        "stages: {sweep: {log_every: 0}}\n",
        "stages.sweep.log_every",
    ),
    (
        "stages: {allometry: {confidence: 1.5}}\n",
        "stages.allometry.confidence",
    ),
    (
        "stages: {alternatives: {objectives: [C_P_X]}}\n",
        "stages.alternatives.objectives[0]",
    ),
    (
        "stages: {sensitivity: {subsets: {shape: [D_over_L, C9]}}}\n",
        "stages.sensitivity.subsets.shape[1]",
    ),
    (
        "stages: {sensitivity: {subsets: {kin: [R0, R0]}}}\n",
        "stages.sensitivity.subsets.kin[1]",
    ),
    (
        "stages: {sensitivity: {objectives: [U, C_P_M]}}\n",
        "stages.sensitivity.objectives[1]",
    ),
    (
        "stages: {sensitivity: {sigma0: 0.0}}\n",
        "stages.sensitivity.sigma0",
    ),
    (
        "stages: {sensitivity: {generations: 2000000}}\n",
        "stages.sensitivity.generations",
    ),
    (
        "stages: {alternatives: {restart_rule: lpop}}\n",
        "stages.alternatives.restart_rule",
    ),
    (
        "stages: {alternatives: {budget: 0}}\n",
        "stages.alternatives.budget",
    ),
    (
        "stages: {alternatives: {restarts: 31}}\n",
        "stages.alternatives.restarts",
    ),
    (
        "stages: {alternatives: {population: 1}}\n",
        "stages.alternatives.population",
    ),
    (
        "stages: {alternatives: {box_penalty: 0.0}}\n",
        "stages.alternatives.box_penalty",
    ),
    ("figures: {width_px: 10}\n", "figures.width_px"),
    ("figures: {out_dir: /tmp/x}\n", "figures.out_dir"),
    (
        "figures: {toy_fig: {scale: -1.0}}\n",
        "figures.toy_fig.scale",
    ),
    ("toy: {rows: 0}\n", "toy.rows"),
    ("executor: {jobz: 2}\n", "executor.jobz"),
    (
        "profiles:\n  quick:\n    optimiser:\n      populaton: 40\n",
        "profiles.quick.optimiser.populaton",
    ),
    (
        "profiles:\n  quick:\n    optimiser:\n      population: 0\n",
        "profiles.quick.optimiser.population",
    ),
    (
        "profiles:\n  quick:\n    seeds: []\n",
        "profiles.quick.seeds",
    ),
    (
        "profiles:\n  quick:\n    masses: {list: [-1.0]}\n",
        "profiles.quick.masses.list[0]",
    ),
];

#[test]
fn malformed_configs_exit_2_naming_the_field() {
    let p = Project::new(TOY);
    for (extra, path) in MALFORMED {
        // Replace a top-level section of the base config rather than duplicating it.
        let base: String = TOY
            .lines()
            .filter(|l| !extra.starts_with(&l[..l.find(':').unwrap() + 1]))
            .map(|l| format!("{l}\n"))
            .collect();
        p.write(&format!("{base}{extra}"));
        let o = p.run(&["status"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {err}");
        assert!(
            err.contains(&format!(": {path}:")),
            "{extra:?} should name {path}: {err}"
        );
        assert!(
            err.contains("pipeline.yaml: line "),
            "{extra:?} should name the line: {err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
    // Those that replace sections: these ones list the rest.
    p.write(&TOY.replace("seeds: [1, 2]", "seeds: [1, 1]"));
    let err = String::from_utf8_lossy(&p.run(&["status"]).stderr).to_string();
    assert!(err.contains("seeds[1]: listed twice (got 1)"), "{err}");
    p.write(&TOY.replace("toy_merge,", "toy_marge,"));
    let o = p.run(&["status"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("did you mean `toy_merge`"));
    p.write(&TOY.replace("seeds: [1, 2]", "seeds: [1, 2"));
    assert_eq!(p.run(&["status"]).status.code(), Some(2));
}

#[test]
fn typos_get_the_closest_valid_key_and_unknown_profiles_are_named() {
    let p = Project::new(&format!(
        "{TOY}model: {{F00: 1.0}}\nprofiles: {{quick: {{}}}}\n"
    ));
    let err = String::from_utf8_lossy(&p.run(&["status"]).stderr).to_string();
    assert!(err.contains("did you mean `F0`?"), "{err}");
    p.write(&format!("{TOY}profiles: {{quick: {{}}}}\n"));
    let o = p.run(&["run", "--profile", "qiuck"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no profile `qiuck`") && err.contains("did you mean `quick`"),
        "{err}"
    );
}
