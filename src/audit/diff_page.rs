//! The page of `swimopt diff --format html`: the two runs, the metrics (those beyond noise
//! first), the changed parameters and instances, and each changed figure as A | B | overlay
//! (the two drawings superimposed in difference mode, so what moved stands out), plus the data
//! overlay of U and COT against m (`figures::diff`).
//!
//! It reads the [`Diff`] as `swimopt diff --format json` serialises it, so the optional
//! noise fields of a metric row (`beyond_noise`, `spread_a`, `spread_b`, `only_in`) are shown
//! when the diff has them; without them, a metric's verdict is its change beyond the tolerance.
//! Rows: beyond noise first, then those finite in one run only, within noise, unchanged.

use super::diff::{Change, Diff, RunSummary};
use crate::figures::html::{anchor, attr, inline_svg, num, page, text, HtmlError};
use crate::figures::readme::FIGURE_KINDS;
use crate::pipeline::fingerprint::canonical_json;
use crate::pipeline::store::Store;
use serde_json::Value;
use std::fmt::Write;

/// One metric row as the page shows it.
#[derive(Debug, Clone)]
pub struct MetricRow {
    pub scope: String,
    pub name: String,
    pub old: String,
    pub new: String,
    pub abs: String,
    pub rel: String,
    pub spread_a: String,
    pub spread_b: String,
    /// Beyond noise (or, without noise fields, changed beyond the tolerance).
    pub significant: bool,
    /// The order of the rows: 0 beyond noise (or changed), 1 finite in one run only (the
    /// diff's `only_in`: a number that appeared or vanished, not one that moved), 2 within
    /// noise, 3 unchanged.
    pub rank: u8,
    /// The verdict's words.
    pub verdict: &'static str,
}

fn opt_num(v: &Value) -> String {
    match v {
        Value::Number(n) => n.as_f64().map(num).unwrap_or_else(|| n.to_string()),
        Value::Null => "–".into(),
        Value::String(s) => s.clone(),
        other => canonical_json(other),
    }
}

/// A spread as the diff serialises it: `[lo, hi]`, `{min, max, n_seeds}` or null.
fn spread_text(v: Option<&Value>) -> String {
    match v {
        None | Some(Value::Null) => "–".into(),
        Some(Value::Array(a)) if a.len() == 2 => {
            format!("[{}, {}]", opt_num(&a[0]), opt_num(&a[1]))
        }
        Some(Value::Object(o)) => {
            let lo = o.get("min").or_else(|| o.get("lo")).unwrap_or(&Value::Null);
            let hi = o.get("max").or_else(|| o.get("hi")).unwrap_or(&Value::Null);
            let n = o
                .get("n_seeds")
                .and_then(Value::as_u64)
                .map(|n| format!(" ({n} seeds)"))
                .unwrap_or_default();
            format!("[{}, {}]{n}", opt_num(lo), opt_num(hi))
        }
        Some(other) => opt_num(other),
    }
}

/// A value (NaN shown as NaN, absent as –) and its confidence interval on a second line.
fn value_ci(v: Option<f64>, ci: Option<(f64, f64)>) -> String {
    let n = |x: Option<f64>| match x {
        None => "–".to_string(),
        some => super::diff::num(some),
    };
    match ci {
        Some((lo, hi)) if v.is_some() => format!("{}\n[{}, {}]", n(v), n(Some(lo)), n(Some(hi))),
        _ => n(v),
    }
}

/// The metric rows, beyond noise (or changed) first, otherwise in the diff's order.
pub fn metric_rows(d: &Diff) -> Vec<MetricRow> {
    let mut rows: Vec<MetricRow> = d
        .metrics
        .iter()
        .map(|m| {
            let v = serde_json::to_value(m).unwrap_or(Value::Null);
            let beyond = v.get("beyond_noise").and_then(Value::as_bool);
            let only_in = v.get("only_in").and_then(Value::as_str);
            let (rank, verdict) = match (only_in, beyond) {
                (Some("a"), _) => (1, "only in run A"),
                (Some(_), _) => (1, "only in run B"),
                (None, Some(true)) => (0, "beyond noise"),
                (None, Some(false)) if m.changed => (2, "within noise"),
                (None, None) if m.changed => (0, "changed"),
                _ => (3, "unchanged"),
            };
            MetricRow {
                scope: m.scope.clone(),
                name: m.name.clone(),
                old: value_ci(m.old, m.old_ci),
                new: value_ci(m.new, m.new_ci),
                abs: value_ci(m.abs, None),
                rel: m
                    .rel
                    .map(|r| format!("{:+.3}%", 100.0 * r))
                    .unwrap_or_else(|| "–".into()),
                spread_a: spread_text(v.get("spread_a")),
                spread_b: spread_text(v.get("spread_b")),
                significant: rank == 0,
                rank,
                verdict,
            }
        })
        .filter(|r| r.rank <= 1 || !d.only_changed)
        .collect();
    rows.sort_by_key(|r| r.rank);
    rows
}

fn run_row(label: &str, r: &RunSummary) -> String {
    format!(
        "<tr><th>{}</th><td><code>{}</code></td><td>{}</td><td>{}</td><td><code>{}</code>{}</td>\
         <td><code>{}</code></td></tr>",
        text(label),
        text(&r.id),
        text(&r.started_utc),
        text(r.profile.as_deref().unwrap_or("-")),
        text(
            r.git_commit
                .as_deref()
                .map(|c| &c[..c.len().min(12)])
                .unwrap_or("unknown")
        ),
        if r.git_dirty == Some(true) {
            " (dirty)"
        } else {
            ""
        },
        text(&r.config_hash[..r.config_hash.len().min(12)])
    )
}

/// A figure of one run: its stored SVG.
fn stored_svg(store: &Store, fp: &str) -> Result<Option<String>, HtmlError> {
    let m = store.read_manifest(fp)?;
    let Some((key, _)) = m
        .artefacts
        .iter()
        .find(|(_, a)| a.publish_to.as_deref().is_some_and(|p| p.ends_with(".svg")))
    else {
        return Ok(None);
    };
    let p = store.object_dir(fp).join(key);
    std::fs::read_to_string(&p)
        .map(Some)
        .map_err(|e| HtmlError::Invalid(format!("{}: {e}", p.display())))
}

/// Width and height of an SVG's root element (from `viewBox`, else `width`/`height`).
fn svg_size(svg: &str) -> Result<(f64, f64), HtmlError> {
    let doc = roxmltree::Document::parse(svg)
        .map_err(|e| HtmlError::Invalid(format!("figure SVG: {e}")))?;
    let root = doc.root_element();
    if let Some(vb) = root.attribute("viewBox") {
        let v: Vec<f64> = vb
            .split_whitespace()
            .filter_map(|x| x.parse().ok())
            .collect();
        if v.len() == 4 {
            return Ok((v[2], v[3]));
        }
    }
    let dim = |k: &str| {
        root.attribute(k)
            .and_then(|x| x.trim_end_matches("px").parse::<f64>().ok())
    };
    match (dim("width"), dim("height")) {
        (Some(w), Some(h)) => Ok((w, h)),
        _ => Err(HtmlError::Invalid("figure SVG has no size".into())),
    }
}

/// One figure's row: A | B | overlay; `None` when the two drawings are the same.
fn figure_row(name: &str, a: Option<&str>, b: Option<&str>) -> Result<Option<String>, HtmlError> {
    let id_a = anchor("dA-", name);
    let id_b = anchor("dB-", name);
    let cell = |svg: Option<&str>, id: &str, label: &str| -> Result<String, HtmlError> {
        Ok(match svg {
            Some(s) => inline_svg(
                s,
                &format!(
                    "id=\"{}\" role=\"img\" aria-label=\"{}\"",
                    attr(id),
                    attr(label)
                ),
            )?,
            None => "<p class=\"muted\">not in this run</p>".into(),
        })
    };
    let bare = |s: Option<&str>| s.map(|x| inline_svg(x, "")).transpose();
    if let (Some(x), Some(y)) = (bare(a)?, bare(b)?) {
        if x == y {
            return Ok(None);
        }
    }
    let overlay = match (a, b) {
        (Some(sa), Some(_)) => {
            let (w, h) = svg_size(sa)?;
            format!(
                "<svg class=\"overlay-stack\" xmlns=\"http://www.w3.org/2000/svg\" \
                 viewBox=\"0 0 {w} {h}\" width=\"{w}\" height=\"{h}\" role=\"img\" \
                 aria-label=\"{name}: A and B superimposed, differences highlighted\">\
                 <use href=\"#{ia}\" x=\"0\" y=\"0\" width=\"{w}\" height=\"{h}\"/>\
                 <use href=\"#{ib}\" x=\"0\" y=\"0\" width=\"{w}\" height=\"{h}\" \
                 style=\"mix-blend-mode: difference\"/></svg>",
                name = attr(name),
                ia = attr(&id_a),
                ib = attr(&id_b)
            )
        }
        _ => "<p class=\"muted\">no overlay: the figure is in one run only</p>".into(),
    };
    Ok(Some(format!(
        "<div class=\"figure-diff\" id=\"{}\">\n<h3>{}</h3>\n<div class=\"grid3\">\n\
         <div><p><strong>A</strong> (old)</p>{}</div>\n<div><p><strong>B</strong> (new)</p>{}</div>\n\
         <div><p><strong>overlay</strong>: unchanged pixels white, what differs in colour</p>{overlay}</div>\n\
         </div>\n</div>\n",
        attr(&anchor("fig-", name)),
        text(name),
        cell(a, &id_a, &format!("{name}, run A"))?,
        cell(b, &id_b, &format!("{name}, run B"))?,
    )))
}

fn metrics_section(d: &Diff, s: &mut String) {
    let rows = metric_rows(d);
    let n_sig = rows.iter().filter(|r| r.significant).count();
    let has_noise = d
        .metrics
        .first()
        .and_then(|m| serde_json::to_value(m).ok())
        .is_some_and(|v| v.get("beyond_noise").is_some());
    let _ = writeln!(
        s,
        "<section id=\"metrics\">\n<h2>Metrics</h2>\n<p>{n_sig} of {} metrics {} (relative \
         tolerance {}){}.</p>",
        d.metrics.len(),
        if has_noise {
            "moved beyond noise"
        } else {
            "changed beyond the tolerance"
        },
        d.tolerance,
        if d.only_changed {
            "; only those are listed"
        } else {
            ""
        }
    );
    let spread_head = if has_noise {
        "<th>seed spread A</th><th>seed spread B</th>"
    } else {
        ""
    };
    let _ = writeln!(
        s,
        "<div class=\"scroll\"><table class=\"metrics\">\n<tr><th>scope</th><th>metric</th>\
         <th>A</th><th>B</th><th>abs</th><th>rel</th>{spread_head}<th>verdict</th></tr>"
    );
    let cell = |x: &str| text(x).replace('\n', "<br>");
    for r in rows {
        let spread = if has_noise {
            format!(
                "<td class=\"num\">{}</td><td class=\"num\">{}</td>",
                text(&r.spread_a),
                text(&r.spread_b)
            )
        } else {
            String::new()
        };
        let _ = writeln!(
            s,
            "<tr{}><td>{}</td><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td>\
             <td class=\"num\">{}</td><td class=\"num\">{}</td>{spread}<td>{}</td></tr>",
            match r.rank {
                0 => " class=\"beyond\"",
                1 => " class=\"only\"",
                _ => "",
            },
            text(&r.scope),
            text(&r.name),
            cell(&r.old),
            cell(&r.new),
            cell(&r.abs),
            text(&r.rel),
            if r.significant {
                format!("<strong>{}</strong>", text(r.verdict))
            } else {
                text(r.verdict)
            }
        );
    }
    s.push_str("</table></div>\n</section>\n");
}

fn changes_section(d: &Diff, s: &mut String) {
    let show = |v: &Option<Value>| {
        v.as_ref()
            .map(canonical_json)
            .unwrap_or_else(|| "(absent)".into())
    };
    let _ = writeln!(
        s,
        "<section id=\"changes\">\n<h2>What changed</h2>\n<h3>Parameters ({})</h3>",
        d.params.len()
    );
    if !d.params.is_empty() {
        s.push_str("<table>\n<tr><th>parameter</th><th>A</th><th>B</th><th>instances</th></tr>\n");
        for p in &d.params {
            let _ = writeln!(
                s,
                "<tr><td><code>{}</code></td><td><code>{}</code></td><td><code>{}</code></td>\
                 <td class=\"num\">{}</td></tr>",
                text(&p.path),
                text(&show(&p.old)),
                text(&show(&p.new)),
                p.instances.len()
            );
        }
        s.push_str("</table>\n");
    }
    if !d.code_modules.is_empty() {
        let _ = writeln!(
            s,
            "<p>Code changed: <code>{}</code></p>",
            text(&d.code_modules.join(", "))
        );
    }
    let _ = writeln!(
        s,
        "<details><summary>Instances changed: {} ({} unchanged)</summary>\n<ul>",
        d.instances.len(),
        d.unchanged
    );
    for i in &d.instances {
        let what = match i.change {
            Change::Changed if !i.content_changed => "changed (same artefacts)",
            Change::Changed => "changed",
            Change::Added => "added",
            Change::Removed => "removed",
        };
        let _ = writeln!(
            s,
            "<li><code>{}</code> {}{}</li>",
            text(&i.id),
            what,
            if i.reasons.is_empty() {
                String::new()
            } else {
                format!(": {}", text(&i.reasons.join("; ")))
            }
        );
    }
    s.push_str("</ul>\n</details>\n</section>\n");
}

/// The page of `d`; `overlay_svg` is the data overlay of U and COT against m (rendered by the
/// caller from [`Diff::overlay`]), if any.
pub fn render_diff_html(
    store: &Store,
    d: &Diff,
    overlay_svg: Option<&str>,
) -> Result<String, HtmlError> {
    let mut s = String::new();
    let _ =
        writeln!(
        s,
        "<header>\n<h1>swimopt diff: {}</h1>\n<table>\n<tr><th></th><th>run</th><th>started</th>\
         <th>profile</th><th>commit</th><th>config</th></tr>\n{}\n{}\n</table>\n\
         <nav><a href=\"#metrics\">Metrics</a><a href=\"#figures\">Figures</a>\
         <a href=\"#changes\">What changed</a></nav>\n</header>",
        if d.changed { "changed" } else { "identical within tolerance" },
        run_row("A", &d.run_a),
        run_row("B", &d.run_b)
    );
    metrics_section(d, &mut s);
    s.push_str("<section id=\"figures\">\n<h2>Figures</h2>\n");
    let mut same = Vec::new();
    let mut shown = 0;
    for i in d
        .instances
        .iter()
        .filter(|i| FIGURE_KINDS.contains(&i.kind.as_str()))
    {
        let a = i
            .old_fingerprint
            .as_deref()
            .map(|f| stored_svg(store, f))
            .transpose()?
            .flatten();
        let b = i
            .new_fingerprint
            .as_deref()
            .map(|f| stored_svg(store, f))
            .transpose()?
            .flatten();
        match figure_row(&i.kind, a.as_deref(), b.as_deref())? {
            Some(row) => {
                s.push_str(&row);
                shown += 1;
            }
            None => same.push(i.kind.clone()),
        }
    }
    if shown == 0 {
        s.push_str("<p>No figure's drawing changed.</p>\n");
    }
    if !same.is_empty() {
        let _ = writeln!(
            s,
            "<p class=\"muted\">Recomputed with the same drawing (only their provenance \
             differs): {}.</p>",
            text(&same.join(", "))
        );
    }
    if let Some(o) = overlay_svg {
        let _ = writeln!(
            s,
            "<h3 id=\"data-overlay\">Data overlay: U and COT against m, A muted, B in colour</h3>\n{}",
            inline_svg(o, "class=\"figure\" role=\"img\" aria-label=\"data overlay of runs A and B\"")?
        );
    }
    s.push_str("</section>\n");
    changes_section(d, &mut s);
    Ok(page(
        &format!("swimopt diff {} → {}", d.run_a.id, d.run_b.id),
        &s,
    ))
}
