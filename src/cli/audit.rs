//! `swimopt provenance`, `swimopt verify`, `swimopt diff`: audits over the store
//! (`swimopt::audit`). Outcomes: success when all is well or nothing changed, failure for a
//! mismatch or a change (exit statuses: [`super::exit`]).

use super::exit::{Outcome, Usage};
use super::GlobalArgs;
use clap::Args;
use std::path::{Path, PathBuf};
use swimopt::audit::provenance::{provenance, resolve_figure};
use swimopt::audit::runs::Runs;
use swimopt::audit::verify::{self, RecomputeSetup};
use swimopt::audit::AuditError;
use swimopt::pipeline::code::CodeFingerprints;
use swimopt::pipeline::record::RunRecord;
use swimopt::pipeline::store::Store;

/// The project root (the config file's directory; empty for the current directory, so that
/// reported paths read `figures/fig2.png`) and the store.
pub(super) fn locate(g: &GlobalArgs) -> (PathBuf, Store) {
    let root = g.config.parent().map(Path::to_path_buf).unwrap_or_default();
    let store = g.store.clone().unwrap_or_else(|| root.join(".swimopt"));
    (root, Store::at(&store))
}

/// A store path that is a file or a dangling symlink: a usage error, before any work.
pub(super) fn check_store(store: &Store) -> anyhow::Result<()> {
    swimopt::pipeline::ops::check_store_path(store.root())
        .map_err(|e| anyhow::Error::new(Usage(e.to_string())))
}

/// The store (checked) and its run named `run` (`latest`, `latest~N`, a run id or prefix, a git
/// revision): what `show` and `export` start from.
pub(super) fn open_run(g: &GlobalArgs, run: &str) -> anyhow::Result<(Store, RunRecord)> {
    let (root, store) = locate(g);
    check_store(&store)?;
    let record = read_runs(&store).resolve(&store, run, &root)?.clone();
    Ok((store, record))
}

pub(super) fn read_runs(store: &Store) -> Runs {
    let runs = Runs::read(store);
    for w in &runs.warnings {
        eprintln!("swimopt: warning: unreadable run record skipped: {w}");
    }
    runs
}

#[derive(Args, Debug)]
pub struct ProvenanceArgs {
    /// A figure file (PNG or SVG written by a figure stage) or a figure name (instance id,
    /// stage kind or published file name of the latest run).
    #[arg(required_unless_present = "export")]
    pub figure: Option<String>,
    /// Print one JSON object instead of the tree.
    #[arg(long)]
    pub json: bool,
    /// Export a whole run instead: `--export ro-crate DIR` writes a Workflow Run RO-Crate.
    #[arg(long, num_args = 2, value_names = ["FORMAT", "DIR"])]
    pub export: Vec<String>,
    /// The run to export (latest, latest~N, an id or a git revision).
    #[arg(long, value_name = "RUN", default_value = "latest")]
    pub run: String,
}

pub fn provenance_cmd(g: &GlobalArgs, a: ProvenanceArgs) -> anyhow::Result<Outcome> {
    let (_root, store) = locate(g);
    check_store(&store)?;
    let runs = read_runs(&store);
    if let [format, dir] = a.export.as_slice() {
        if format != "ro-crate" {
            return Err(Usage(format!("--export {format}: the only format is `ro-crate`")).into());
        }
        let (root, _) = locate(g);
        let done = runs.resolve(&store, &a.run, &root).and_then(|record| {
            swimopt::audit::rocrate::export(&store, &runs, record, &root, &g.config, dir.as_ref())
                .map(|s| (record.id.clone(), s))
        });
        let (run, s) = done?;
        eprintln!(
            "swimopt: run {run} exported as a Workflow Run RO-Crate: {} ({} files, {} actions)",
            s.metadata.display(),
            s.files,
            s.actions
        );
        return Ok(Outcome::Success);
    }
    let figure = a.figure.expect("clap requires FIGURE without --export");
    let p = resolve_figure(&store, &runs, &figure).and_then(|t| provenance(&store, &runs, t))?;
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&p.to_json())?);
    } else {
        out!("{}", p.to_text());
    }
    Ok(Outcome::Success)
}

#[derive(Args, Debug)]
pub struct VerifyArgs {
    /// Figure files or names; none = every instance of the latest run.
    pub figures: Vec<String>,
    /// Also re-run K randomly chosen upstream instances in a temporary store and check that
    /// they reproduce bit for bit.
    #[arg(long, value_name = "K", default_value_t = 0)]
    pub recompute: usize,
    /// Seed of the choice of instances to recompute.
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// Profile to recompute with [default: the run record's].
    #[arg(long, value_name = "P")]
    pub profile: Option<String>,
}

pub fn verify_cmd(g: &GlobalArgs, a: VerifyArgs) -> anyhow::Result<Outcome> {
    let (root, store) = locate(g);
    check_store(&store)?;
    // An unknown profile is a usage error, found before any work.
    if let Some(p) = &a.profile {
        let registry = swimopt::study::registry();
        swimopt::config::load(&g.config, Some(p), &registry.kinds())?;
    }
    let runs = read_runs(&store);
    let resolver = swimopt::audit::lineage::Resolver::new(&store, &runs);
    let mut given = Vec::new();
    // Instances that cannot be read are mismatches too, listed with the rest.
    let mut unreadable: Vec<(String, String)> = Vec::new();
    let (lin, record) = if a.figures.is_empty() {
        let latest = runs.latest(&store)?;
        let fps: Vec<String> = latest
            .instances
            .iter()
            .filter(|e| swimopt::audit::runs::is_done(e))
            .filter_map(|e| e.fingerprint.clone())
            .collect();
        match resolver.lineage_checked(&fps, Some(latest)) {
            Ok((l, problems)) => {
                unreadable = problems;
                (l, Some(latest))
            }
            Err(e) => return Err(e.into()),
        }
    } else {
        let mut fps = Vec::new();
        for f in &a.figures {
            match resolve_figure(&store, &runs, f) {
                Ok(t) => {
                    if let Some(file) = t.file {
                        given.push(file);
                    }
                    fps.push(t.fingerprint);
                }
                // A figure file whose instance is gone from the store: a mismatch.
                Err(AuditError::Figure { path, message })
                    if Path::new(f).is_file() && message.contains("is not in the store") =>
                {
                    unreadable.push((path, message));
                }
                Err(e) => return Err(e.into()),
            }
        }
        let record = fps.first().and_then(|fp| runs.latest_with(fp));
        match resolver.lineage_checked(&fps, record) {
            Ok((l, problems)) => {
                unreadable.extend(problems);
                (l, record)
            }
            Err(e) => return Err(e.into()),
        }
    };
    let mut report = verify::check(&store, &root, &lin, &given);
    let mut problems: Vec<verify::Problem> = unreadable
        .into_iter()
        .map(|(file, message)| verify::Problem { file, message })
        .collect();
    problems.append(&mut report.problems);
    report.problems = problems;
    for p in &report.problems {
        outln!("MISMATCH {}: {}", p.file, p.message);
    }
    let mut bad = !report.problems.is_empty();
    outln!(
        "{} {} instances, {} files checked, {} mismatches",
        if bad { "FAILED" } else { "ok" },
        report.instances,
        report.files,
        report.problems.len()
    );
    if a.recompute > 0 {
        let mut code = CodeFingerprints::builtin();
        if let Ok(spec) = std::env::var("SWIMOPT_TEST_CODE_SALT") {
            code = code.with_salt(&spec);
        }
        let profile = a
            .profile
            .clone()
            .or_else(|| record.and_then(|r| r.profile.clone()));
        let setup = RecomputeSetup {
            config: &g.config,
            profile: profile.as_deref(),
            code,
            project_root: &root,
        };
        for i in verify::choose(&lin, a.recompute, a.seed) {
            let r = verify::recompute(&store, &lin, i, &setup)?;
            match &r.outcome {
                Ok(()) => outln!(
                    "recomputed {} ({}): {} artefacts bit-identical",
                    r.id,
                    short(&r.fingerprint),
                    r.artefacts
                ),
                Err(why) => {
                    bad = true;
                    outln!("NOT REPRODUCED {} ({}): {why}", r.id, short(&r.fingerprint));
                }
            }
        }
    }
    Ok(Outcome::failed_if(bad))
}

fn short(h: &str) -> &str {
    &h[..h.len().min(12)]
}

/// Output formats of `diff`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DiffFormat {
    Table,
    Json,
    Markdown,
    /// One self-contained HTML page, written to `--output` (stdout stays empty).
    Html,
}

#[derive(Args, Debug)]
pub struct DiffArgs {
    /// The old run: `latest~1` (default), `latest`, a run id (or unique prefix), or a git
    /// revision whose commit a run record holds.
    pub run_a: Option<String>,
    /// The new run [default: latest].
    pub run_b: Option<String>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = DiffFormat::Table)]
    pub format: DiffFormat,
    /// Relative change below which a metric counts as unchanged.
    #[arg(long, value_name = "REL", default_value_t = 0.0)]
    pub tolerance: f64,
    /// Where the overlay figures go [default: figures/diff beside the config].
    #[arg(long, value_name = "DIR")]
    pub figures_dir: Option<PathBuf>,
    /// Do not draw the overlay figures.
    #[arg(long)]
    pub no_figures: bool,
    /// List only the metrics that changed beyond the tolerance.
    #[arg(long)]
    pub only_changed: bool,
    /// Where `--format html` writes its page [default: diff.html in the overlay directory].
    #[arg(long, short = 'o', value_name = "FILE")]
    pub output: Option<PathBuf>,
}

pub fn diff_cmd(g: &GlobalArgs, a: DiffArgs) -> anyhow::Result<Outcome> {
    let (root, store) = locate(g);
    check_store(&store)?;
    if !(a.tolerance >= 0.0 && a.tolerance.is_finite()) {
        return Err(Usage(format!(
            "--tolerance {} must be finite and ≥ 0",
            a.tolerance
        ))
        .into());
    }
    let runs = read_runs(&store);
    let (name_a, name_b) = match (&a.run_a, &a.run_b) {
        (None, _) => ("latest~1".to_string(), "latest".to_string()),
        (Some(x), None) => (x.clone(), "latest".to_string()),
        (Some(x), Some(y)) => (x.clone(), y.clone()),
    };
    let resolved = runs
        .resolve(&store, &name_a, &root)
        .and_then(|ra| Ok((ra, runs.resolve(&store, &name_b, &root)?)));
    let (ra, rb) = resolved?;
    let mut d = swimopt::audit::diff::diff(&store, ra, rb, a.tolerance)?;
    d.only_changed = a.only_changed;
    match a.format {
        DiffFormat::Table => out!("{}", d.to_table()),
        DiffFormat::Markdown => out!("{}", d.to_markdown()),
        DiffFormat::Json => outln!("{}", serde_json::to_string_pretty(&d.to_json())?),
        DiffFormat::Html => {}
    }
    let dir = a
        .figures_dir
        .clone()
        .unwrap_or_else(|| root.join("figures/diff"));
    // Not a store instance: the stamp names the two runs.
    let stamp = serde_json::json!({
        "run_id": format!("{}..{}", ra.id, rb.id),
        "instance": "diff",
        "fingerprint": swimopt::pipeline::fingerprint::sha256_hex(
            format!("{}\0{}", ra.id, rb.id).as_bytes()),
        "runs": {"a": d.run_a, "b": d.run_b},
    });
    if a.format == DiffFormat::Html {
        let page = a.output.clone().unwrap_or_else(|| dir.join("diff.html"));
        super::diff_html::write(&store, &d, &stamp, &page)?;
        eprintln!("swimopt: diff page {}", page.display());
    }
    if !a.no_figures {
        if let Some(fig) = d.overlay() {
            match swimopt::figures::FigureOutput::new(&dir).write(&fig, &stamp) {
                Ok(w) => eprintln!(
                    "swimopt: overlay {} and {}",
                    w.png.display(),
                    w.svg.display()
                ),
                Err(e) => return Err(anyhow::Error::new(e).context("overlay figure")),
            }
        }
    }
    Ok(Outcome::failed_if(d.changed))
}
