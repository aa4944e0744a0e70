//! Opt-in (`make test-browser`): both pages in a real headless Chromium.

use super::*;

// ---------------------------------------------------------------------------------------------
// A real browser (opt-in: `make test-browser`).

/// The Chrome DevTools protocol over `--remote-debugging-pipe` (fd 3: commands in, fd 4:
/// replies and events out, each message JSON ending in a NUL byte).
mod cdp {
    use serde_json::{json, Value};
    use std::io::{Read, Write};
    use std::os::fd::AsRawFd;
    use std::os::unix::process::CommandExt;
    use std::process::{Child, Command, Stdio};
    use std::sync::mpsc::{channel, Receiver, RecvTimeoutError};
    use std::time::{Duration, Instant};

    pub struct Browser {
        child: Child,
        to: std::io::PipeWriter,
        from: Receiver<Value>,
        next: u64,
        /// Events received while waiting for replies.
        pub events: Vec<Value>,
        _profile: tempfile::TempDir,
        pub log: std::path::PathBuf,
    }

    const TIMEOUT: Duration = Duration::from_secs(90);

    impl Browser {
        /// Start Chromium and wait until it answers. Headless Chromium here occasionally dies
        /// at start-up before reading a command (its crash handler's lines in the log); that
        /// is retried, twice at most, so that only the pages decide the test.
        pub fn launch(exe: &str, log: &std::path::Path) -> Browser {
            let mut last = String::new();
            for attempt in 1..=3 {
                let mut b = Browser::start(exe, log);
                match b.try_call(None, "Browser.getVersion", json!({})) {
                    Ok(v) => {
                        eprintln!("browser: {} (start attempt {attempt})", v["product"]);
                        return b;
                    }
                    Err(e) => {
                        last = format!("{e}: {}", std::fs::read_to_string(log).unwrap_or_default());
                        eprintln!("browser: start attempt {attempt} failed: {e}");
                    }
                }
            }
            panic!("Chromium did not start: {last}");
        }

        fn start(exe: &str, log: &std::path::Path) -> Browser {
            let profile = tempfile::tempdir().unwrap();
            let (child_in, to) = std::io::pipe().unwrap();
            let (mut from_child, child_out) = std::io::pipe().unwrap();
            let (a, b) = (child_in.as_raw_fd(), child_out.as_raw_fd());
            let mut cmd = Command::new(exe);
            cmd.args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
                "--disable-extensions",
                "--hide-scrollbars",
                "--mute-audio",
                "--remote-debugging-pipe",
            ])
            .arg(format!("--user-data-dir={}", profile.path().display()))
            .arg("about:blank")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(std::fs::File::create(log).unwrap());
            // SAFETY: only async-signal-safe calls (fcntl, dup2) between fork and exec. The
            // pipe ends are first moved above fd 10 so that dup2 onto 3 and 4 cannot clobber
            // one with the other.
            unsafe {
                cmd.pre_exec(move || {
                    let a2 = libc::fcntl(a, libc::F_DUPFD_CLOEXEC, 10);
                    let b2 = libc::fcntl(b, libc::F_DUPFD_CLOEXEC, 10);
                    if a2 < 0 || b2 < 0 || libc::dup2(a2, 3) < 0 || libc::dup2(b2, 4) < 0 {
                        return Err(std::io::Error::last_os_error());
                    }
                    Ok(())
                });
            }
            let child = cmd.spawn().expect("start Chromium");
            drop(child_in);
            drop(child_out);
            let (tx, from) = channel();
            std::thread::spawn(move || {
                let mut buf = Vec::new();
                let mut chunk = [0u8; 1 << 16];
                loop {
                    let n = match from_child.read(&mut chunk) {
                        Ok(0) | Err(_) => return,
                        Ok(n) => n,
                    };
                    buf.extend_from_slice(&chunk[..n]);
                    while let Some(i) = buf.iter().position(|&c| c == 0) {
                        let msg: Vec<u8> = buf.drain(..=i).collect();
                        if let Ok(v) = serde_json::from_slice::<Value>(&msg[..msg.len() - 1]) {
                            if tx.send(v).is_err() {
                                return;
                            }
                        }
                    }
                }
            });
            Browser {
                child,
                to,
                from,
                next: 0,
                events: Vec::new(),
                _profile: profile,
                log: log.to_path_buf(),
            }
        }

        /// Send a command (to a page session, if given) and wait for its reply.
        pub fn call(&mut self, session: Option<&str>, method: &str, params: Value) -> Value {
            self.try_call(session, method, params)
                .unwrap_or_else(|e| panic!("{e}; log {}", self.log.display()))
        }

        fn try_call(
            &mut self,
            session: Option<&str>,
            method: &str,
            params: Value,
        ) -> Result<Value, String> {
            self.next += 1;
            let id = self.next;
            let mut msg = json!({"id": id, "method": method, "params": params});
            if let Some(s) = session {
                msg["sessionId"] = json!(s);
            }
            let mut bytes = serde_json::to_vec(&msg).unwrap();
            bytes.push(0);
            self.to
                .write_all(&bytes)
                .map_err(|e| format!("{method}: writing to Chromium: {e}"))?;
            let t0 = Instant::now();
            loop {
                let v = self
                    .receive(t0)
                    .map_err(|e| format!("{method}: no reply from Chromium ({e})"))?;
                if v.get("id").and_then(Value::as_u64) == Some(id) {
                    if let Some(err) = v.get("error") {
                        return Err(format!("{method}: {err}"));
                    }
                    return Ok(v["result"].clone());
                }
                self.events.push(v);
            }
        }

        /// Wait for an event (already received or to come).
        pub fn wait_event(&mut self, session: &str, method: &str) -> Value {
            let is = |v: &Value| v["method"] == method && v["sessionId"] == session;
            if let Some(v) = self.events.iter().find(|v| is(v)) {
                return v.clone();
            }
            let t0 = Instant::now();
            loop {
                let v = self
                    .receive(t0)
                    .unwrap_or_else(|e| panic!("waiting for {method}: {e}"));
                let hit = is(&v);
                self.events.push(v.clone());
                if hit {
                    return v;
                }
            }
        }

        /// The next message, waiting until [`TIMEOUT`] after `t0` at the most.
        fn receive(&self, t0: Instant) -> Result<Value, RecvTimeoutError> {
            let left = TIMEOUT.checked_sub(t0.elapsed()).unwrap_or_default();
            self.from.recv_timeout(left)
        }

        /// Take what has arrived so far without waiting.
        pub fn drain(&mut self) {
            while let Ok(v) = self.from.try_recv() {
                self.events.push(v);
            }
        }
    }

    impl Drop for Browser {
        fn drop(&mut self) {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// What the page reports about itself once loaded.
const PAGE_PROBE: &str = r#"(async () => {
  const imgs = Array.from(document.images);
  await Promise.all(imgs.map(i => i.complete ? null : new Promise(r => { i.onload = i.onerror = r; })));
  const box = e => { const r = e.getBoundingClientRect(); return {x: r.x + scrollX, y: r.y + scrollY, w: r.width, h: r.height}; };
  const figures = Array.from(document.querySelectorAll('figure, div.figure-diff')).map(f => ({
    id: f.id, box: box(f),
    svgs: Array.from(f.querySelectorAll(':scope svg')).filter(s => !s.parentElement.closest('svg')).map(s => ({
      box: box(s), shapes: s.querySelectorAll('path, polyline, polygon, line, circle, rect, text, use').length })),
  }));
  const hrefs = Array.from(document.querySelectorAll('a[href]')).map(a => a.getAttribute('href'));
  const linked = await Promise.all(hrefs.filter(h => /\.(png|svg)$/.test(h)).map(h => new Promise(r => {
    const i = new Image(); i.onload = () => r({href: h, ok: i.naturalWidth > 0}); i.onerror = () => r({href: h, ok: false}); i.src = h; })));
  return {
    title: document.title,
    broken: imgs.filter(i => i.naturalWidth === 0).map(i => i.src),
    figures, linked, height: document.documentElement.scrollHeight,
  };
})()"#;

/// Render `page` in Chromium: no console error, no failed load, every image and linked figure
/// loads, every figure's SVGs are drawn; screenshots of the top and of each figure into
/// `shots` as `<stem>-*.png`. Returns the figure ids seen.
fn check_in_browser(b: &mut cdp::Browser, page: &Path, shots: &Path, stem: &str) -> Vec<String> {
    let target = b.call(None, "Target.createTarget", json!({"url": "about:blank"}));
    let tid = target["targetId"].as_str().unwrap().to_string();
    let s = b.call(
        None,
        "Target.attachToTarget",
        json!({"targetId": tid, "flatten": true}),
    )["sessionId"]
        .as_str()
        .unwrap()
        .to_string();
    let s = s.as_str();
    for m in [
        "Page.enable",
        "Runtime.enable",
        "Log.enable",
        "Network.enable",
    ] {
        b.call(Some(s), m, json!({}));
    }
    b.call(
        Some(s),
        "Emulation.setDeviceMetricsOverride",
        json!({"width": 1400, "height": 1000, "deviceScaleFactor": 1, "mobile": false}),
    );
    let url = format!("file://{}", fs::canonicalize(page).unwrap().display());
    b.call(Some(s), "Page.navigate", json!({"url": url}));
    b.wait_event(s, "Page.loadEventFired");
    let probe = b.call(
        Some(s),
        "Runtime.evaluate",
        json!({"expression": PAGE_PROBE, "awaitPromise": true, "returnByValue": true}),
    );
    let v = probe["result"]["value"].clone();
    assert!(
        v.is_object(),
        "{}: the probe failed: {probe}",
        page.display()
    );
    std::thread::sleep(std::time::Duration::from_millis(300));
    b.drain();
    let problems: Vec<String> = b
        .events
        .iter()
        .filter(|e| e["sessionId"] == s)
        .filter_map(|e| match e["method"].as_str()? {
            "Runtime.consoleAPICalled"
                if matches!(e["params"]["type"].as_str(), Some("error" | "assert")) =>
            {
                Some(format!("console.error: {}", e["params"]["args"]))
            }
            "Runtime.exceptionThrown" => {
                Some(format!("exception: {}", e["params"]["exceptionDetails"]))
            }
            "Log.entryAdded" if e["params"]["entry"]["level"] == "error" => {
                Some(format!("log error: {}", e["params"]["entry"]["text"]))
            }
            "Network.loadingFailed" => Some(format!("failed load: {}", e["params"])),
            _ => None,
        })
        .collect();
    assert!(problems.is_empty(), "{}: {problems:#?}", page.display());
    assert_eq!(v["broken"], json!([]), "{}: broken images", page.display());
    for l in v["linked"].as_array().unwrap() {
        assert_eq!(
            l["ok"],
            true,
            "{}: linked image {} does not load",
            page.display(),
            l["href"]
        );
    }
    let shot = |b: &mut cdp::Browser, name: &str, x: f64, y: f64, w: f64, h: f64| -> Vec<u8> {
        let r = b.call(
            Some(s),
            "Page.captureScreenshot",
            json!({"format": "png", "captureBeyondViewport": true,
                   "clip": {"x": x, "y": y, "width": w.max(1.0), "height": h.max(1.0), "scale": 1}}),
        );
        use base64::Engine;
        let png = base64::engine::general_purpose::STANDARD
            .decode(r["data"].as_str().unwrap())
            .unwrap();
        fs::write(shots.join(format!("{stem}-{name}.png")), &png).unwrap();
        png
    };
    shot(b, "top", 0.0, 0.0, 1400.0, 1000.0);
    let mut ids = Vec::new();
    for f in v["figures"].as_array().unwrap() {
        let id = f["id"].as_str().unwrap().to_string();
        let svgs = f["svgs"].as_array().unwrap();
        assert!(!svgs.is_empty(), "{}: {id} has no SVG", page.display());
        for (k, g) in svgs.iter().enumerate() {
            let (w, h) = (
                g["box"]["w"].as_f64().unwrap(),
                g["box"]["h"].as_f64().unwrap(),
            );
            assert!(
                w > 100.0 && h > 50.0,
                "{}: {id} SVG {k} is {w} x {h} px",
                page.display()
            );
            assert!(
                g["shapes"].as_u64().unwrap() >= 2,
                "{}: {id} SVG {k} is empty",
                page.display()
            );
        }
        let bx = &f["box"];
        let num = |k: &str| bx[k].as_f64().unwrap();
        shot(b, &id, num("x"), num("y"), num("w"), num("h").min(6000.0));
        // The rendered drawing of each SVG has ink, not only background.
        for (k, g) in svgs.iter().enumerate() {
            let gb = &g["box"];
            let gn = |k: &str| gb[k].as_f64().unwrap();
            let png = shot(
                b,
                &format!("{id}-svg{k}"),
                gn("x"),
                gn("y"),
                gn("w"),
                gn("h").min(6000.0),
            );
            let ink = ink_fraction(&png);
            assert!(
                ink > 0.002,
                "{}: {id} SVG {k} renders blank ({ink})",
                page.display()
            );
            let _ = fs::remove_file(shots.join(format!("{stem}-{id}-svg{k}.png")));
        }
        ids.push(id);
    }
    b.call(None, "Target.closeTarget", json!({"targetId": tid}));
    ids
}

/// The fraction of pixels of a PNG that are neither white nor black (drawn ink).
fn ink_fraction(png: &[u8]) -> f64 {
    let mut r = png::Decoder::new(std::io::Cursor::new(png))
        .read_info()
        .unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut buf).unwrap();
    let ch = info.color_type.samples();
    let px = &buf[..info.buffer_size()];
    let n = px.len() / ch;
    let inked = px
        .chunks(ch)
        .filter(|p| {
            let (r, g, b) = (p[0] as i32, p[1] as i32, p[2] as i32);
            let white = r > 245 && g > 245 && b > 245;
            let black = r < 10 && g < 10 && b < 10;
            !white && !black
        })
        .count();
    inked as f64 / n.max(1) as f64
}

/// `make test-browser`: the quick profile's `index.html` and the diff page of a seeds-only
/// change (every figure redrawn), in headless Chromium (`SWIMOPT_CHROMIUM`, default
/// `chromium`). Screenshots go to `SWIMOPT_BROWSER_SHOTS` (default `target/browser-screenshots`).
/// `SWIMOPT_BROWSER_PAGES` (paths separated by `:`) checks those pages instead.
#[test]
#[ignore = "needs Chromium: make test-browser"]
fn pages_render_in_a_real_browser() {
    let exe = std::env::var("SWIMOPT_CHROMIUM").unwrap_or_else(|_| "chromium".into());
    let shots = std::env::var("SWIMOPT_BROWSER_SHOTS")
        .map(PathBuf::from)
        .unwrap_or_else(|_| {
            Path::new(env!("CARGO_MANIFEST_DIR")).join("target/browser-screenshots")
        });
    let _ = fs::remove_dir_all(&shots);
    fs::create_dir_all(&shots).unwrap();
    let pages: Vec<(PathBuf, String)> = match std::env::var("SWIMOPT_BROWSER_PAGES") {
        Ok(list) => list
            .split(':')
            .enumerate()
            .map(|(i, p)| (PathBuf::from(p), format!("page{i}")))
            .collect(),
        Err(_) => {
            let d = project("browser");
            expect(&d, &["run", "--profile", "quick", "-q"], 0);
            // The quick profile's seeds, each one up ([1] → [2], [1, 2, 3] → [2, 3, 4]).
            let yaml = fs::read_to_string(d.join("pipeline.yaml")).unwrap();
            let quick = yaml.find("\n  quick:").unwrap();
            let at = quick + yaml[quick..].find("\n    seeds: [").unwrap() + "\n    seeds: [".len();
            let end = at + yaml[at..].find(']').unwrap();
            let shifted: Vec<String> = yaml[at..end]
                .split(',')
                .map(|x| (x.trim().parse::<u64>().unwrap() + 1).to_string())
                .collect();
            let mut changed = yaml.clone();
            changed.replace_range(at..end, &shifted.join(", "));
            fs::write(d.join("pipeline.yaml"), changed).unwrap();
            expect(&d, &["run", "--profile", "quick", "-q"], 0);
            let o = swimopt(
                &d,
                &[
                    "diff",
                    "--format",
                    "html",
                    "-o",
                    "diff.html",
                    "--no-figures",
                ],
            );
            assert_eq!(
                o.status.code(),
                Some(1),
                "{}",
                String::from_utf8_lossy(&o.stderr)
            );
            vec![
                (d.join("figures/quick/index.html"), "index".to_string()),
                (d.join("diff.html"), "diff".to_string()),
            ]
        }
    };
    let mut b = cdp::Browser::launch(&exe, &shots.join("chromium.log"));
    for (page, stem) in &pages {
        // The parser's checks first (as `make test` runs them on the test profile's pages).
        check_self_contained(page, &scan_html(&fs::read_to_string(page).unwrap()));
        let ids = check_in_browser(&mut b, page, &shots, stem);
        eprintln!(
            "{}: {} figures rendered: {}",
            page.display(),
            ids.len(),
            ids.join(", ")
        );
        if stem == "index" {
            assert_eq!(ids.len(), 9);
        }
        if stem == "diff" {
            assert!(ids.len() >= 5, "{ids:?}");
        }
    }
    eprintln!("screenshots in {}", shots.display());
}
