//! The page `index.html` of a run, rendered from extracted data ([`IndexData`]; pure): the run's
//! summary, every figure (inline SVG, linked PNG) with its caption and provenance, the
//! reproduction report's claims, and the DAG.

use super::{anchor, attr, num, page, text};
use crate::config::mass_label;
use crate::figures::stage::Caption;
use serde_json::Value;
use std::collections::BTreeMap;
use std::fmt::Write;

/// The run, as the page's summary shows it.
#[derive(Debug, Clone, Default)]
pub struct RunInfo {
    pub id: String,
    pub started_utc: String,
    pub status: String,
    pub profile: Option<String>,
    pub config_hash: String,
    pub git_commit: Option<String>,
    pub git_dirty: Option<bool>,
    pub swimopt_version: String,
    pub host: String,
    pub jobs: usize,
    /// Wall time of the run \[s\].
    pub wall_s: f64,
    /// CPU time (user + system, all threads) of the process that ran it \[s\], when known.
    pub cpu_s: Option<f64>,
    /// The study's masses \[kg\], ascending.
    pub masses: Vec<f64>,
    /// Instances of the run: all, executed in it, fresh (reused from the store).
    pub n_instances: usize,
    pub n_executed: usize,
    pub n_fresh: usize,
    /// Model evaluations made in this run, and behind all its results (each instance's
    /// evaluations when it was computed, in this run or an earlier one).
    pub evaluations_run: u64,
    pub evaluations_total: u64,
    /// Sum over the instances of the wall time of their computation \[s\].
    pub compute_wall_s: f64,
}

/// One figure of the run.
#[derive(Debug, Clone)]
pub struct FigureInfo {
    /// File stem (`fig2`).
    pub name: String,
    pub instance: String,
    pub fingerprint: String,
    pub caption: Option<Caption>,
    /// The SVG, ready to inline ([`super::inline_svg`]).
    pub svg: String,
    /// Links (relative to the page) to the PNG, the SVG and the provenance sidecar.
    pub png_href: String,
    pub svg_href: String,
    pub sidecar_href: String,
    /// The figure's own parameters.
    pub params: Value,
    /// The seeds of its lineage.
    pub seeds: Vec<u64>,
    /// Data files read by its lineage: path → SHA-256.
    pub data: BTreeMap<String, String>,
    /// Upstream instances.
    pub lineage: usize,
    pub code_fingerprint: Option<String>,
}

/// The reproduction report of the run.
#[derive(Debug, Clone)]
pub struct ClaimsInfo {
    pub instance: String,
    pub fingerprint: String,
    /// Count per verdict key.
    pub summary: BTreeMap<String, u64>,
    /// `report.json`'s claims (`id`, `section`, `statement`, `rule`, `measured`, `numbers`,
    /// `verdict`).
    pub claims: Vec<Value>,
    /// Statements the run cannot check (`section`, `statement`, `why`).
    pub not_checked: Vec<Value>,
    /// Link to `REPORT.md`, when published beside the page.
    pub report_href: Option<String>,
}

/// One instance of the DAG.
#[derive(Debug, Clone)]
pub struct DagNode {
    pub id: String,
    pub kind: String,
    /// `executed`, `fresh`, `failed`, …
    pub status: String,
    pub fingerprint: Option<String>,
    pub inputs: Vec<String>,
    pub wall_s: f64,
    pub evaluations: u64,
}

/// Everything the page shows.
#[derive(Debug, Clone)]
pub struct IndexData {
    pub run: RunInfo,
    pub figures: Vec<FigureInfo>,
    pub claims: Option<ClaimsInfo>,
    pub dag: Vec<DagNode>,
    /// Link to the figures' `README.md`.
    pub readme_href: Option<String>,
}

/// The verdict keys in the report's order, with their labels.
pub const VERDICTS: [(&str, &str); 4] = [
    ("reproduced", "reproduced"),
    ("partly", "partly"),
    ("not_reproduced", "not reproduced"),
    ("not_testable", "not testable"),
];

fn verdict_label(key: &str) -> &str {
    VERDICTS
        .iter()
        .find(|(k, _)| *k == key)
        .map(|(_, l)| *l)
        .unwrap_or(key)
}

/// A verdict as a coloured tag.
pub fn verdict_tag(key: &str) -> String {
    format!(
        "<span class=\"verdict v-{}\">{}</span>",
        attr(key),
        text(verdict_label(key))
    )
}

fn short(h: &str) -> &str {
    &h[..h.len().min(12)]
}

fn duration(s: f64) -> String {
    if s >= 60.0 {
        format!(
            "{} min {:.0} s ({} s)",
            (s / 60.0).floor(),
            s % 60.0,
            num(s)
        )
    } else {
        format!("{} s", num(s))
    }
}

fn masses_text(m: &[f64]) -> String {
    match m {
        [] => "none".into(),
        [one] => format!("1 mass: {} kg", mass_label(*one)),
        _ => format!(
            "{} masses, {} … {} kg: {}",
            m.len(),
            mass_label(m[0]),
            mass_label(m[m.len() - 1]),
            m.iter()
                .map(|x| mass_label(*x))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

fn commit_text(commit: &Option<String>, dirty: Option<bool>) -> String {
    format!(
        "<code>{}</code>{}",
        text(commit.as_deref().unwrap_or("unknown")),
        match dirty {
            Some(true) => " <strong>(dirty: uncommitted changes)</strong>",
            Some(false) => " (clean)",
            None => " (dirty flag unknown)",
        }
    )
}

fn run_section(r: &RunInfo, s: &mut String) {
    let rows: Vec<(&str, String)> = vec![
        (
            "run",
            format!("<code>{}</code> ({})", text(&r.id), text(&r.status)),
        ),
        ("started", text(&r.started_utc)),
        (
            "profile",
            text(r.profile.as_deref().unwrap_or("(base config)")),
        ),
        ("masses", text(&masses_text(&r.masses))),
        (
            "instances",
            format!(
                "{} ({} executed in this run, {} fresh from the store)",
                r.n_instances, r.n_executed, r.n_fresh
            ),
        ),
        (
            "model evaluations",
            format!(
                "{} in this run; {} behind the results (every instance as it was computed)",
                r.evaluations_run, r.evaluations_total
            ),
        ),
        ("wall time", text(&duration(r.wall_s))),
        (
            "CPU time",
            match r.cpu_s {
                Some(c) => text(&format!(
                    "{} (user + system, all threads of the swimopt process)",
                    duration(c)
                )),
                None => "unknown".into(),
            },
        ),
        (
            "compute time of the results",
            text(&format!(
                "{} (sum of every instance's wall time when it was computed)",
                duration(r.compute_wall_s)
            )),
        ),
        ("git commit", commit_text(&r.git_commit, r.git_dirty)),
        (
            "swimopt",
            format!(
                "{} on {}, {} parallel instances",
                text(&r.swimopt_version),
                text(&r.host),
                r.jobs
            ),
        ),
        (
            "config hash",
            format!("<code>{}</code>", text(&r.config_hash)),
        ),
    ];
    s.push_str("<section id=\"run\">\n<h2>Run</h2>\n<table>\n");
    for (k, v) in rows {
        let _ = writeln!(s, "<tr><th>{}</th><td>{v}</td></tr>", text(k));
    }
    s.push_str("</table>\n</section>\n");
}

fn figure_section(f: &FigureInfo, r: &RunInfo, s: &mut String) {
    let title = f
        .caption
        .as_ref()
        .map(|c| c.title.clone())
        .unwrap_or_else(|| f.name.clone());
    let _ = writeln!(
        s,
        "<figure id=\"{}\">\n<h3>{}</h3>\n{}\n<figcaption>",
        attr(&anchor("fig-", &f.name)),
        text(&title),
        f.svg
    );
    if let Some(c) = &f.caption {
        let _ = writeln!(s, "<p>{}</p>", text(&c.text));
        if !c.panels.is_empty() {
            s.push_str("<p><strong>Panels.</strong></p>\n<ul>\n");
            for p in &c.panels {
                let _ = writeln!(s, "<li>{}</li>", text(p));
            }
            s.push_str("</ul>\n");
        }
        if !c.differences.is_empty() {
            s.push_str("<p><strong>Where our data differ from the paper's.</strong></p>\n<ul>\n");
            for d in &c.differences {
                let _ = writeln!(s, "<li>{}</li>", text(d));
            }
            s.push_str("</ul>\n");
        }
    }
    let _ = writeln!(
        s,
        "<p class=\"files\">Files: <a href=\"{}\">{}.png</a> <a href=\"{}\">{}.svg</a> \
         <a href=\"{}\">{}.provenance.json</a></p>",
        attr(&f.png_href),
        text(&f.name),
        attr(&f.svg_href),
        text(&f.name),
        attr(&f.sidecar_href),
        text(&f.name)
    );
    let seeds = if f.seeds.is_empty() {
        "none (no optimisation upstream)".to_string()
    } else {
        f.seeds
            .iter()
            .map(u64::to_string)
            .collect::<Vec<_>>()
            .join(", ")
    };
    let params = serde_json::to_string_pretty(&f.params).unwrap_or_default();
    let data: String = f
        .data
        .iter()
        .map(|(p, h)| {
            format!(
                "<code>{}</code> sha256 <code>{}</code><br>",
                text(p),
                text(short(h))
            )
        })
        .collect();
    let _ = writeln!(
        s,
        "<table class=\"provenance\">\n\
         <tr><th>instance</th><td><a href=\"#{}\"><code>{}</code></a></td></tr>\n\
         <tr><th>fingerprint</th><td><code>{}</code></td></tr>\n\
         <tr><th>parameters</th><td><pre>{}</pre></td></tr>\n\
         <tr><th>seeds</th><td>{}</td></tr>\n\
         <tr><th>data files</th><td>{}</td></tr>\n\
         <tr><th>lineage</th><td>{} upstream instances (the sidecar lists each)</td></tr>\n\
         <tr><th>run</th><td><code>{}</code></td></tr>\n\
         <tr><th>git commit</th><td>{}</td></tr>\n\
         <tr><th>code fingerprint</th><td><code>{}</code></td></tr>\n\
         </table>\n</figcaption>\n</figure>",
        attr(&anchor("i-", &f.instance)),
        text(&f.instance),
        text(&f.fingerprint),
        text(&params),
        text(&seeds),
        if data.is_empty() {
            "none".to_string()
        } else {
            data
        },
        f.lineage,
        text(&r.id),
        commit_text(&r.git_commit, r.git_dirty),
        text(f.code_fingerprint.as_deref().unwrap_or("-"))
    );
}

fn numbers_text(v: Option<&Value>) -> String {
    let Some(Value::Object(o)) = v else {
        return String::new();
    };
    o.iter()
        .map(|(k, v)| {
            let shown = match v {
                Value::Number(n) => n.as_f64().map(num).unwrap_or_else(|| n.to_string()),
                Value::Null => "null".into(),
                other => crate::pipeline::fingerprint::canonical_json(other),
            };
            format!("{k} = {shown}")
        })
        .collect::<Vec<_>>()
        .join("; ")
}

fn claims_section(c: &ClaimsInfo, s: &mut String) {
    let str_of = |v: &Value, k: &str| v.get(k).and_then(Value::as_str).unwrap_or("").to_string();
    s.push_str("<section id=\"claims\">\n<h2>Reproduction report</h2>\n<p>");
    let counts: Vec<String> = VERDICTS
        .iter()
        .map(|(k, _)| {
            format!(
                "{} {}",
                verdict_tag(k),
                c.summary.get(*k).copied().unwrap_or(0)
            )
        })
        .collect();
    let _ = write!(
        s,
        "{} claims: {}. From instance <a href=\"#{}\"><code>{}</code></a> (fingerprint \
         <code>{}</code>)",
        c.claims.len(),
        counts.join(", "),
        attr(&anchor("i-", &c.instance)),
        text(&c.instance),
        text(short(&c.fingerprint))
    );
    if let Some(h) = &c.report_href {
        let _ = write!(
            s,
            "; the full report: <a href=\"{}\">REPORT.md</a>",
            attr(h)
        );
    }
    s.push_str(
        ".</p>\n<table class=\"claims\">\n<tr><th>claim</th><th>verdict</th>\
                <th>statement</th><th>rule</th><th>measured</th></tr>\n",
    );
    for cl in &c.claims {
        let id = str_of(cl, "id");
        let numbers = numbers_text(cl.get("numbers"));
        let _ = writeln!(
            s,
            "<tr id=\"{}\"><td><code>{}</code><br><span class=\"muted\">{}</span></td><td>{}</td>\
             <td>{}</td><td>{}</td><td>{}{}</td></tr>",
            attr(&anchor("claim-", &id)),
            text(&id),
            text(&str_of(cl, "section")),
            verdict_tag(&str_of(cl, "verdict")),
            text(&str_of(cl, "statement")),
            text(&str_of(cl, "rule")),
            text(&str_of(cl, "measured")),
            if numbers.is_empty() {
                String::new()
            } else {
                format!(
                    "<details><summary>numbers</summary><code>{}</code></details>",
                    text(&numbers)
                )
            }
        );
    }
    s.push_str("</table>\n");
    if !c.not_checked.is_empty() {
        s.push_str("<h3>Statements this run cannot check</h3>\n<ul>\n");
        for n in &c.not_checked {
            let _ = writeln!(
                s,
                "<li>{} ({}): {}</li>",
                text(&str_of(n, "statement")),
                text(&str_of(n, "section")),
                text(&str_of(n, "why"))
            );
        }
        s.push_str("</ul>\n");
    }
    s.push_str("</section>\n");
}

fn dag_section(nodes: &[DagNode], s: &mut String) {
    s.push_str(
        "<section id=\"dag\">\n<h2>DAG</h2>\n<p>Stage kinds of the run (arrows: \
                what each reads), with their instance counts; below, every instance.</p>\n",
    );
    s.push_str(&super::dag::kind_graph_svg(nodes));
    let ids: std::collections::BTreeSet<&str> = nodes.iter().map(|n| n.id.as_str()).collect();
    let _ = writeln!(
        s,
        "<details><summary>All {} instances</summary>\n<table class=\"instances\">\n\
         <tr><th>instance</th><th>status</th><th>fingerprint</th><th>inputs</th>\
         <th>wall [s]</th><th>evaluations</th></tr>",
        nodes.len()
    );
    for n in nodes {
        let inputs: Vec<String> = n
            .inputs
            .iter()
            .map(|i| {
                if ids.contains(i.as_str()) {
                    format!("<a href=\"#{}\">{}</a>", attr(&anchor("i-", i)), text(i))
                } else {
                    text(i)
                }
            })
            .collect();
        let _ = writeln!(
            s,
            "<tr id=\"{}\"><td><code>{}</code></td><td>{}</td><td><code>{}</code></td><td>{}</td>\
             <td class=\"num\">{}</td><td class=\"num\">{}</td></tr>",
            attr(&anchor("i-", &n.id)),
            text(&n.id),
            text(&n.status),
            text(n.fingerprint.as_deref().map(short).unwrap_or("-")),
            inputs.join(", "),
            num(n.wall_s),
            n.evaluations
        );
    }
    s.push_str("</table>\n</details>\n</section>\n");
}

/// The page.
pub fn render_index(d: &IndexData) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<header>\n<h1>swimopt: optimal shape and motion of undulatory swimmers</h1>\n\
         <p>Tokić &amp; Yue (2012), <em>Proc. R. Soc. B</em> 279:3065–3074, reproduced. Run \
         <code>{}</code>, profile {}, commit <code>{}</code>{}.</p>\n<nav><a href=\"#run\">Run</a>\
         <a href=\"#figures\">Figures ({})</a><a href=\"#claims\">Claims</a><a href=\"#dag\">DAG</a>{}</nav>\n</header>",
        text(&d.run.id),
        text(d.run.profile.as_deref().unwrap_or("(base config)")),
        text(d.run.git_commit.as_deref().map(short).unwrap_or("unknown")),
        if d.run.git_dirty == Some(true) { " (dirty)" } else { "" },
        d.figures.len(),
        d.readme_href
            .as_ref()
            .map(|h| format!("<a href=\"{}\">README.md</a>", attr(h)))
            .unwrap_or_default()
    );
    run_section(&d.run, &mut s);
    s.push_str("<section id=\"figures\">\n<h2>Figures</h2>\n");
    if d.figures.is_empty() {
        s.push_str("<p>This run has no figure.</p>\n");
    }
    let toc: Vec<String> = d
        .figures
        .iter()
        .map(|f| {
            format!(
                "<a href=\"#{}\">{}</a>",
                attr(&anchor("fig-", &f.name)),
                text(&f.name)
            )
        })
        .collect();
    if !toc.is_empty() {
        let _ = writeln!(s, "<p>{}</p>", toc.join(" · "));
    }
    for f in &d.figures {
        figure_section(f, &d.run, &mut s);
    }
    s.push_str("</section>\n");
    match &d.claims {
        Some(c) => claims_section(c, &mut s),
        None => s.push_str(
            "<section id=\"claims\">\n<h2>Reproduction report</h2>\n<p>This run has no \
             <code>report</code> instance.</p>\n</section>\n",
        ),
    }
    dag_section(&d.dag, &mut s);
    page(
        &format!(
            "swimopt results — run {} ({})",
            d.run.id,
            d.run.profile.as_deref().unwrap_or("base config")
        ),
        &s,
    )
}
