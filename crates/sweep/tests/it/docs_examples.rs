//! The figures the manual prints from a command stay true: its `sweep simulate` example's
//! values are what the build prints, bit for bit, and its `sweep status` example's lines are
//! the shapes `sweep status` prints (numbers aside).

use std::path::Path;

use crate::common::*;

fn doc(path: &str) -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(path)).unwrap()
}

/// The lines of the code block in `text` that starts with the line `first`.
fn block<'a>(text: &'a str, first: &str) -> Vec<&'a str> {
    let i = text.find(first).unwrap_or_else(|| panic!("no block starting with {first}"));
    text[i..].lines().take_while(|l| !l.starts_with("```")).collect()
}

#[test]
fn the_simulate_example_prints_what_the_build_prints() {
    let cli = doc("docs/cli.md");
    let lines = block(&cli, "$ sweep simulate --set theta0_deg=10 --trace results/theta10.parquet --dt 1e-4");
    let t = tempfile::tempdir().unwrap();
    let trace = t.path().join("theta10.parquet");
    let o = sweep(&["simulate", "--set", "theta0_deg=10", "--trace", trace.to_str().unwrap(), "--dt", "1e-4"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let got: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let mut checked = 0;
    for l in lines.iter().skip(2) {
        let Some((k, v)) = l.trim().trim_end_matches(',').split_once(": ") else { continue };
        let (k, want): (String, serde_json::Value) =
            (serde_json::from_str(k).unwrap(), serde_json::from_str(v).unwrap());
        assert_eq!(got[&k], want, "docs/cli.md's `sweep simulate` example prints {k}: {want}, the build {}", got[&k]);
        checked += 1;
    }
    assert!(checked >= 20, "only {checked} values checked");
}

/// `line` as a pattern: every number, and every hash (a run of hex digits with a digit in
/// it), stands for any.
fn shape(line: &str) -> String {
    let mut s = String::new();
    let mut word = String::new();
    let flush = |w: &mut String, s: &mut String| {
        let hexish = w.chars().all(|c| c.is_ascii_hexdigit() || c == '.') && w.chars().any(|c| c.is_ascii_digit());
        s.push_str(if hexish { "#" } else { w });
        w.clear();
    };
    for c in line.chars() {
        if c.is_ascii_alphanumeric() || c == '.' {
            word.push(c);
        } else {
            flush(&mut word, &mut s);
            s.push(c);
        }
    }
    flush(&mut word, &mut s);
    // A digit run inside a word (`k96`) stands for any too.
    let mut out = String::new();
    let mut prev_digit = false;
    for c in s.chars() {
        let d = c.is_ascii_digit();
        if !(d && prev_digit) {
            out.push(if d { '#' } else { c });
        }
        prev_digit = d;
    }
    out
}

#[test]
fn the_status_example_has_the_lines_status_prints() {
    // A sharded dataset with one shard's writer killed with runs in its journal, as in the example.
    let t = tempfile::tempdir().unwrap();
    let spec = write_spec(t.path(), "k96", &grid("k96", 64, serde_json::json!({"span": {"seconds": 2.5}})));
    let (s, out) = (spec.to_str().unwrap(), t.path().join("k96"));
    let o = out.to_str().unwrap();
    for k in ["1/4", "3/4", "4/4"] {
        ok(&["run", s, "--out", o, "--shard", k, "--quiet"]);
    }
    let mut c = bin().args(["run", s, "--out", o, "--shard", "2/4", "--jobs", "1", "--quiet"]).spawn().unwrap();
    wait_for_journalled(&out.join("runs"), 1);
    c.kill().unwrap();
    c.wait().unwrap();
    let (_, text) = status(&out);
    let printed: Vec<String> = text.lines().map(|l| shape(l.trim())).collect();
    let cli = doc("docs/cli.md");
    let lines = block(&cli, "$ sweep status results/k96");
    let mut checked = 0;
    for l in lines.iter().skip(1).filter(|l| !l.trim().starts_with('…')) {
        // The dataset's path (the first line's) aside.
        let want = shape(l.trim());
        let want = want.split_once("/runs:").map_or(want.clone(), |(_, rest)| format!("/runs:{rest}"));
        assert!(
            printed.iter().any(|p| p.ends_with(&want)),
            "docs/cli.md's `sweep status` example line `{l}` is not printed any more; status printed:\n{text}"
        );
        checked += 1;
    }
    assert!(checked >= 5, "only {checked} lines checked");
}
