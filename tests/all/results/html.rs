//! The structure of `index.html` and of the diff page.

use super::*;

#[test]
fn index_html_shows_every_figure_claim_and_instance_and_is_self_contained() {
    let d = study();
    let r = latest(d);
    let page = d.join("figures/test/index.html");
    let html = fs::read_to_string(&page).unwrap();
    let scan = scan_html(&html);
    check_self_contained(&page, &scan);
    // Every figure: its inline SVG (with its drawing, without the embedded metadata), its
    // linked PNG, SVG and sidecar, its caption and provenance.
    let figures: Vec<&RecordEntry> = r
        .instances
        .iter()
        .filter(|e| swimopt::figures::readme::FIGURE_KINDS.contains(&e.kind.as_str()))
        .collect();
    assert_eq!(figures.len(), 9);
    let fig_elements = scan.all("figure");
    assert_eq!(fig_elements.len(), figures.len());
    for e in &figures {
        let id = format!("fig-{}", e.kind);
        let svgs = scan.inside("svg", &id);
        assert!(!svgs.is_empty(), "{id}: no inline SVG");
        assert!(
            scan.inside("path", &id).len()
                + scan.inside("circle", &id).len()
                + scan.inside("polyline", &id).len()
                > 5
        );
        assert!(scan.inside("metadata", &id).is_empty());
        let hrefs: BTreeSet<&str> = scan
            .inside("a", &id)
            .iter()
            .filter_map(|a| a.attrs.get("href").map(String::as_str))
            .collect();
        for f in [
            format!("{}.png", e.kind),
            format!("{}.svg", e.kind),
            format!("{}.provenance.json", e.kind),
        ] {
            assert!(hrefs.contains(f.as_str()), "{id}: no link to {f}");
        }
        let fp = e.fingerprint.as_deref().unwrap();
        let start = html.find(&format!("id=\"{id}\"")).unwrap();
        let end = html[start..].find("</figure>").unwrap() + start;
        let block = &html[start..end];
        assert!(block.contains(fp), "{id}: no fingerprint");
        assert!(
            block.contains(&r.id) && block.contains(r.git_commit.as_deref().unwrap_or("unknown"))
        );
        let caption: Value = serde_json::from_str(
            &fs::read_to_string(d.join(".swimopt/objects").join(fp).join("caption.json")).unwrap(),
        )
        .unwrap();
        let title = caption["title"].as_str().unwrap();
        assert!(
            block.contains(&swimopt::figures::html::text(title)),
            "{id}: no title"
        );
    }
    // Every claim of the report, with its verdict.
    let report: Value =
        serde_json::from_str(&fs::read_to_string(d.join("figures/test/report.json")).unwrap())
            .unwrap();
    let claims = report["claims"].as_array().unwrap();
    let rows: Vec<&Element> = scan
        .all("tr")
        .into_iter()
        .filter(|t| t.attrs.get("id").is_some_and(|i| i.starts_with("claim-")))
        .collect();
    assert_eq!(rows.len(), claims.len());
    for c in claims {
        let v = c["verdict"].as_str().unwrap();
        let id = c["id"].as_str().unwrap();
        let start = html
            .find(&format!(
                "id=\"{}\"",
                swimopt::figures::html::anchor("claim-", id)
            ))
            .unwrap();
        let row = &html[start..start + html[start..].find("</tr>").unwrap()];
        assert!(row.contains(&format!("v-{v}")), "claim {id}");
    }
    // The run summary and every instance of the DAG.
    assert!(
        html.contains(&r.id) && html.contains("model evaluations") && html.contains("CPU time")
    );
    for e in &r.instances {
        assert!(
            scan.ids()
                .contains(swimopt::figures::html::anchor("i-", &e.id).as_str()),
            "{}",
            e.id
        );
    }
    assert_eq!(
        scan.inside("rect", "dag").len(),
        r.instances
            .iter()
            .map(|e| &e.kind)
            .collect::<BTreeSet<_>>()
            .len()
    );
}

#[test]
fn a_partial_run_leaves_index_html_alone() {
    let d = project("partial");
    expect(
        &d,
        &["run", "--profile", "test", "-q", "--only", "figs4"],
        0,
    );
    assert!(d.join("figures/test/figs4.png").is_file());
    assert!(!d.join("figures/test/index.html").exists());
}

#[test]
fn diff_html_puts_changed_metrics_first_and_shows_each_changed_figure_three_ways() {
    let d = changed_study();
    let o = swimopt(d, &["diff", "--format", "html", "-o", "out/diff.html"]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(o.stdout.is_empty());
    let page = d.join("out/diff.html");
    let html = fs::read_to_string(&page).unwrap();
    let scan = scan_html(&html);
    check_self_contained(&page, &scan);
    let diff: Value =
        serde_json::from_str(&expect(d, &["diff", "--format", "json", "--no-figures"], 1)).unwrap();
    // One row per metric, the significant ones first.
    let metrics = diff["metrics"].as_array().unwrap();
    let rows: Vec<&Element> = scan
        .all("tr")
        .into_iter()
        .filter(|t| {
            t.ancestors
                .iter()
                .any(|(n, id)| n == "section" && id == "metrics")
        })
        .skip(1)
        .collect();
    assert_eq!(rows.len(), metrics.len());
    let flags: Vec<bool> = rows
        .iter()
        .map(|t| t.attrs.get("class").is_some_and(|c| c == "beyond"))
        .collect();
    // Beyond noise where the diff judges noise (issue 21), else changed beyond the tolerance.
    let significant = |m: &Value| m.get("beyond_noise").unwrap_or(&m["changed"]) == true;
    let n_changed = metrics.iter().filter(|m| significant(m)).count();
    assert!(n_changed > 0);
    assert_eq!(flags.iter().filter(|&&f| f).count(), n_changed);
    assert!(
        flags.windows(2).all(|w| w[0] || !w[1]),
        "a changed metric after an unchanged one"
    );
    // Every figure whose drawing changed: A | B | overlay, the overlay made of the two.
    let changed_figs: Vec<&str> = diff["instances"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|i| swimopt::figures::readme::FIGURE_KINDS.contains(&i["kind"].as_str().unwrap()))
        .map(|i| i["kind"].as_str().unwrap())
        .collect();
    assert!(changed_figs.contains(&"fig2"));
    let rows: Vec<&Element> = scan
        .all("div")
        .into_iter()
        .filter(|e| e.attrs.get("class").is_some_and(|c| c == "figure-diff"))
        .collect();
    assert!(!rows.is_empty());
    for row in &rows {
        let id = &row.attrs["id"];
        let name = id.strip_prefix("fig-").unwrap();
        assert!(changed_figs.contains(&name));
        assert_eq!(scan.inside("svg", id).len(), 3, "{id}: A, B and overlay");
        let uses: Vec<&str> = scan
            .inside("use", id)
            .iter()
            .map(|u| u.attrs["href"].as_str())
            .collect();
        assert_eq!(uses, [format!("#dA-{name}"), format!("#dB-{name}")]);
    }
    assert!(html.contains("id=\"fig-fig2\""));
    assert!(html.contains("id=\"data-overlay\""));
    // The parameter that changed.
    assert!(html.contains("model.F0") && html.contains("150000.0") && html.contains("120000.0"));
}
