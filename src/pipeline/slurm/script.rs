//! The Slurm executor's job scripts and the list file of a submission ([`super`]).

use super::{Invocation, Plan, SlurmSettings};
use std::fmt::Write as _;
use std::path::Path;

/// Slurm's `--array` list of `indices` (ascending) with runs folded into ranges, and the
/// `%limit` of tasks running at once (0 = none): `[0, 1, 2, 5, 7, 8]`, 2 → `0-2,5,7-8%2`.
pub fn array_spec(indices: &[usize], limit: usize) -> String {
    let mut out = String::new();
    let mut k = 0;
    while k < indices.len() {
        let start = indices[k];
        let mut end = start;
        while k + 1 < indices.len() && indices[k + 1] == end + 1 {
            k += 1;
            end = indices[k];
        }
        if !out.is_empty() {
            out.push(',');
        }
        if end == start {
            let _ = write!(out, "{start}");
        } else {
            let _ = write!(out, "{start}-{end}");
        }
        k += 1;
    }
    if limit > 0 {
        let _ = write!(out, "%{limit}");
    }
    out
}

/// The inverse of [`array_spec`] (the `%limit` ignored): `0-2,5` → `[0, 1, 2, 5]`. `None` for
/// anything else.
pub fn parse_array_spec(spec: &str) -> Option<Vec<usize>> {
    let list = spec.split('%').next()?;
    let mut out = Vec::new();
    for part in list.split(',') {
        match part.split_once('-') {
            Some((a, b)) => {
                let (a, b): (usize, usize) = (a.parse().ok()?, b.parse().ok()?);
                if b < a {
                    return None;
                }
                out.extend(a..=b);
            }
            None => out.push(part.parse().ok()?),
        }
    }
    Some(out)
}

/// A word quoted for the shell.
fn sh(word: &str) -> String {
    if !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "/._-=+:,@%".contains(c))
    {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', r"'\''"))
    }
}

fn swimopt_words(inv: &Invocation) -> Vec<String> {
    vec![
        inv.exe.display().to_string(),
        "--config".into(),
        inv.config.display().to_string(),
        "--store".into(),
        inv.store.display().to_string(),
    ]
}

fn header(
    out: &mut String,
    name: &str,
    settings: &SlurmSettings,
    inv: &Invocation,
    log: &Path,
    extra: &[String],
) {
    out.push_str("#!/bin/bash\n");
    let mut directive = |d: String| {
        let _ = writeln!(out, "#SBATCH {d}");
    };
    directive(format!("--job-name={name}"));
    for e in extra {
        directive(e.clone());
    }
    if !settings.partition.is_empty() {
        directive(format!("--partition={}", settings.partition));
    }
    if !settings.time.is_empty() {
        directive(format!("--time={}", settings.time));
    }
    if settings.cpus_per_task > 0 {
        directive(format!("--cpus-per-task={}", settings.cpus_per_task));
    }
    // #SBATCH lines are not shell: sbatch takes the rest of the line as the value.
    directive(format!("--chdir={}", inv.workdir.display()));
    directive(format!("--output={}", log.display()));
}

/// The list file's text: `index<TAB>fingerprint<TAB>id` per source instance.
pub fn list_file(plan: &Plan) -> String {
    let mut s = String::new();
    for t in &plan.sources {
        let _ = writeln!(s, "{}\t{}\t{}", t.index, t.fingerprint, t.id);
    }
    s
}

/// The job-array script of `plan` for submission directory `dir`; `None` when no source is
/// missing.
pub fn array_script(
    plan: &Plan,
    inv: &Invocation,
    settings: &SlurmSettings,
    dir: &Path,
) -> Option<String> {
    if plan.missing.is_empty() {
        return None;
    }
    let mut s = String::new();
    let array = format!(
        "--array={}",
        array_spec(&plan.missing, settings.array_limit)
    );
    header(
        &mut s,
        "swimopt-sources",
        settings,
        inv,
        &dir.join("logs").join("%A_%a.out"),
        &[array],
    );
    let list = dir.join("instances.tsv");
    let _ = writeln!(
        s,
        "# swimopt: {} of the {} source instances of the selection are missing from the store;\n\
         # array task i runs `swimopt run-instance` on the fingerprint of line `i` of the list.",
        plan.missing.len(),
        plan.sources.len()
    );
    s.push_str("set -euo pipefail\n");
    let _ = writeln!(
        s,
        "fp=$(awk -F '\\t' -v i=\"$SLURM_ARRAY_TASK_ID\" '$1 == i {{ print $2 }}' {})",
        sh(&list.display().to_string())
    );
    s.push_str(
        "if [ -z \"$fp\" ]; then\n  echo \"swimopt: no instance for array task $SLURM_ARRAY_TASK_ID\" >&2\n  exit 2\nfi\n",
    );
    let mut words = swimopt_words(inv);
    words.push("run-instance".into());
    if let Some(p) = &inv.profile {
        words.extend(["--profile".into(), p.clone()]);
    }
    let words: Vec<String> = words.iter().map(|w| sh(w)).collect();
    let _ = writeln!(s, "exec {} \"$fp\"", words.join(" "));
    Some(s)
}

/// The downstream job's script: a local `swimopt run` of the selection after the array
/// (`array_job`; `None` when there is no array). `None` when nothing downstream is missing.
pub fn downstream_script(
    plan: &Plan,
    inv: &Invocation,
    settings: &SlurmSettings,
    dir: &Path,
    array_job: Option<&str>,
) -> Option<String> {
    if plan.downstream.is_empty() {
        return None;
    }
    let mut extra = Vec::new();
    if let Some(id) = array_job {
        extra.push(format!("--dependency=afterok:{id}"));
        // A failed array task makes the dependency unsatisfiable: drop the job instead of
        // leaving it pending forever.
        extra.push("--kill-on-invalid-dep=yes".into());
    }
    let mut s = String::new();
    header(
        &mut s,
        "swimopt-downstream",
        settings,
        inv,
        &dir.join("logs").join("downstream-%j.out"),
        &extra,
    );
    let _ = writeln!(
        s,
        "# swimopt: the {} instances downstream of the sources, run locally on one node.",
        plan.downstream.len()
    );
    s.push_str("set -euo pipefail\n");
    let mut words = swimopt_words(inv);
    words.extend(["run".into(), "--executor".into(), "local".into()]);
    if let Some(p) = &inv.profile {
        words.extend(["--profile".into(), p.clone()]);
    }
    if inv.jobs > 0 {
        words.extend(["--jobs".into(), inv.jobs.to_string()]);
    }
    if !inv.only.is_empty() {
        words.push("--only".into());
        words.extend(inv.only.iter().cloned());
    }
    let words: Vec<String> = words.iter().map(|w| sh(w)).collect();
    let _ = writeln!(s, "exec {}", words.join(" "));
    Some(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn array_specs_fold_runs_and_parse_back() {
        assert_eq!(array_spec(&[0, 1, 2, 5, 7, 8], 2), "0-2,5,7-8%2");
        assert_eq!(array_spec(&[3], 0), "3");
        for v in [
            vec![0, 1, 2, 5, 7, 8],
            vec![3],
            vec![0, 2, 4],
            (0..100).collect(),
        ] {
            assert_eq!(parse_array_spec(&array_spec(&v, 7)), Some(v));
        }
        assert_eq!(parse_array_spec("5-3"), None);
        assert_eq!(parse_array_spec("x"), None);
    }

    #[test]
    fn shell_words_are_quoted_only_when_needed() {
        assert_eq!(sh("/a/b-c.yaml"), "/a/b-c.yaml");
        assert_eq!(sh("a b"), "'a b'");
        assert_eq!(sh("it's"), r"'it'\''s'");
        assert_eq!(sh("sweep[m=1,seed=1]"), "'sweep[m=1,seed=1]'");
    }
}
