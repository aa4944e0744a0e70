//! `swimopt eval` contract (issue 2): C20 keys, per-line errors, exit status, hostile input.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::io::Write;
use std::process::{Command, Stdio};
use swimopt::model::{FLAG_NAMES, OUTPUT_NAMES};

fn eval(input: &str, extra: &[&str]) -> (i32, Vec<serde_json::Value>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_swimopt"))
        .arg("eval")
        .args(extra)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("swimopt runs");
    let mut stdin = child.stdin.take().unwrap();
    let text = input.to_string();
    let writer = std::thread::spawn(move || stdin.write_all(text.as_bytes()));
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap().unwrap();
    let lines = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).expect("every output line is JSON"))
        .collect();
    (
        out.status.code().unwrap_or(-1),
        lines,
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

#[test]
fn a_good_line_has_every_c20_output() {
    let (code, lines, _) = eval(
        r#"{"m": 1.0, "xi": [3e5, 0.1, 0.3, 0.4, 0.1, 0.1, 0, 0, 0], "id": 7}"#,
        &[],
    );
    assert_eq!(code, 0);
    let o = &lines[0];
    assert_eq!(o["ok"], true);
    assert_eq!(o["id"], 7);
    for k in OUTPUT_NAMES.iter().chain(FLAG_NAMES) {
        assert!(o.get(*k).is_some(), "missing {k}");
    }
    assert!(o["feasible"].is_boolean());
}

#[test]
fn bad_lines_are_reported_and_the_rest_evaluated() {
    let input = [
        r#"{"m": 1.0, "xi": [3e5, 0.1, 0.3, 0.4, 0.1, 0.1, 0, 0, 0]}"#,
        r#"{"m": 1.0, "xi": [3e5, 0.1, 0.3, 0.4, 0.1, 0.1, 0, 0]}"#,
        "not json",
        r#"{"xi": [3e5, 0.1, 0.3, 0.4, 0.1, 0.1, 0, 0, 0]}"#,
        r#"{"m": -2, "xi": [3e5, 0.1, 0.3, 0.4, 0.1, 0.1, 0, 0, 0]}"#,
        r#"{"m": 1, "xi": [3e5, 0.1, 0.3, 0.4, -0.1, 0.1, 0, 0, 0]}"#,
        r#"{"m": 1, "xi": [3e5, 0.1, 0.3, 0.4, 0.1, 0.1, 0, 0, 0], "params": {"F0": 2e5}}"#,
        r#"{"m": 1, "xi": [3e5, 0.1, 0.3, 0.4, 0.1, 0.1, 0, 0, 0], "params": {"F00": 2e5}}"#,
    ]
    .join("\n");
    let (code, lines, stderr) = eval(&input, &[]);
    assert_eq!(code, 1, "{stderr}");
    assert_eq!(lines.len(), 8);
    assert_eq!(lines[0]["ok"], true);
    assert_eq!(lines[1]["error"], "line 2: xi has 8 values, expected 9");
    assert!(lines[2]["error"]
        .as_str()
        .unwrap()
        .starts_with("line 3: not valid JSON"));
    assert!(lines[3]["error"]
        .as_str()
        .unwrap()
        .contains("missing key \"m\""));
    assert!(lines[4]["error"]
        .as_str()
        .unwrap()
        .starts_with("line 5: m = -2"));
    assert!(lines[5]["error"]
        .as_str()
        .unwrap()
        .contains("D_over_L = -0.1"));
    assert_eq!(lines[6]["ok"], true);
    assert_ne!(lines[6]["mu_max"], lines[0]["mu_max"], "params override F0");
    assert!(lines[7]["error"].as_str().unwrap().contains("F00"));
}

#[test]
fn hostile_input_never_panics() {
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let specials = [
        "NaN",
        "Infinity",
        "-Infinity",
        "1e400",
        "-1e400",
        "0",
        "-0",
        "1e308",
        "-1e308",
        "5e-324",
        "null",
        "true",
        "\"1\"",
        "[]",
        "{}",
        "1e-300",
        "-1",
        "1e30",
    ];
    let mut lines = Vec::new();
    for i in 0..10_000 {
        let pick = |rng: &mut ChaCha8Rng| -> String {
            if rng.random_bool(0.3) {
                specials[rng.random_range(0..specials.len())].to_string()
            } else {
                format!(
                    "{}",
                    rng.random_range(-2.0..2.0) * 10f64.powi(rng.random_range(-5..9))
                )
            }
        };
        let n = if rng.random_bool(0.9) {
            9
        } else {
            rng.random_range(0..12)
        };
        let xi: Vec<String> = (0..n).map(|_| pick(&mut rng)).collect();
        let line = match i % 10 {
            0 => format!("{{\"m\": {}, \"xi\": [{}]", pick(&mut rng), xi.join(",")),
            1 => format!("[{}]", xi.join(",")),
            2 => format!("{{\"m\": {}, \"xi\": {}}}", pick(&mut rng), pick(&mut rng)),
            3 => format!(
                "{{\"m\": {}, \"xi\": [{}], \"params\": {{\"N\": {}}}}}",
                pick(&mut rng),
                xi.join(","),
                pick(&mut rng)
            ),
            _ => format!("{{\"m\": {}, \"xi\": [{}]}}", pick(&mut rng), xi.join(",")),
        };
        lines.push(line);
    }
    // A few plausible swimmers so some lines succeed.
    lines.push(r#"{"m": 0.01, "xi": [2e4, 0.1, 0.3, 0.45, 0.1, 0.1, 0, 0, 0]}"#.into());
    let (code, out, stderr) = eval(&lines.join("\n"), &[]);
    assert_eq!(code, 1, "bad lines make the exit status 1");
    assert_eq!(out.len(), lines.len(), "one output line per input line");
    assert!(!stderr.contains("panicked"), "{stderr}");
    for o in &out {
        assert!(o["ok"].is_boolean());
        if o["ok"] == false {
            assert!(o["error"].is_string());
        }
    }
    assert_eq!(out.last().unwrap()["ok"], true);
}

#[test]
fn fields_are_distributions_along_the_body() {
    let (code, lines, _) = eval(
        r#"{"m": 1.0, "xi": [3e5, 0.1, 0.3, 0.4, 0.1, 0.1, 0, 0, 0]}"#,
        &["--fields"],
    );
    assert_eq!(code, 0);
    let f = &lines[0]["fields"];
    let n = f["x_over_L"].as_array().unwrap().len();
    assert!(n > 100);
    for k in [
        "d_over_L", "b_over_L", "r_over_L", "H_over_L", "mu_max", "vr_max",
    ] {
        assert_eq!(f[k].as_array().unwrap().len(), n, "{k}");
    }
}
