//! Subset simulation end to end: a rare jump probability against the one the bisected onset
//! gives, the same runs and estimate whatever the sharding or resume, and the spec's errors.

use serde_json::{Value, json};
use statrs::distribution::{ContinuousCDF, Normal};
use wiper_core::{Params, SolverOptions, simulate};

use crate::common::{ok, rows, stderr, summary, sweep, write_spec};

/// The solver of these tests: the simulation's logic, not the solver's accuracy, is under test.
fn solver() -> SolverOptions {
    SolverOptions { rtol: 1e-6, atol: 1e-7, ..SolverOptions::default() }
}

/// θ0 normal about 8.2° (sd 0.2°) at Table 1 and h_d = 5 mm: a jump is θ0 above the onset, so
/// P(jump) = 1 − Φ((onset − 8.2)/0.2) ≈ 2.4e-4, the onset bisected to 1e-7° with the same
/// solver. 200 samples per level: the interval covers the truth in some 600 runs, in which
/// plain sampling would most likely see no jump.
#[test]
fn subset_simulation_finds_a_rare_jump_probability_from_the_onset() {
    let jumps_at = |theta0: f64| {
        let p = Params { theta0_deg: theta0, h_d: 0.005, ..Params::table1() };
        simulate(&p, &solver(), p.period(), None).unwrap().summary.jumped()
    };
    let (mut lo, mut hi) = (8.5, 9.5);
    assert!(!jumps_at(lo) && jumps_at(hi));
    while hi - lo > 1e-7 {
        let mid = 0.5 * (lo + hi);
        if jumps_at(mid) { hi = mid } else { lo = mid }
    }
    let truth = Normal::standard().sf((hi - 8.2) / 0.2);
    let t = tempfile::tempdir().unwrap();
    let spec = json!({"name": "rare", "base": {"h_d": 0.005, "theta0_deg": 8.2},
        "solver": {"rtol": 1e-6, "atol": 1e-7},
        "sample": {"n": 200, "method": "subset", "seed": 4, "params": {"theta0_deg": {"normal": {"sd": 0.2}}}}});
    let out = t.path().join("o");
    let r =
        ok(&["run", write_spec(t.path(), "rare", &spec).to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    let s = summary(&out);
    let (p, lo_ci, hi_ci) =
        (s[0]["p_jump"].as_f64().unwrap(), s[0]["ci_low"].as_f64().unwrap(), s[0]["ci_high"].as_f64().unwrap());
    let (n, cov) = (s[0]["n"].as_u64().unwrap(), s[0]["cov"].as_f64().unwrap());
    eprintln!(
        "onset {hi:.7}°: truth {truth:.3e}, estimate {p:.3e} in [{lo_ci:.3e}, {hi_ci:.3e}], cov {cov:.2}, {n} runs; {r}"
    );
    assert!(lo_ci <= truth && truth <= hi_ci);
    assert_eq!(s[0]["stopped"], json!(true));
    let levels = s[0]["levels"].as_array().unwrap();
    assert!(levels.len() >= 3, "{levels:?}");
    // Every run of the simulation is in the dataset, and status expects exactly those.
    assert_eq!(rows(&out.join("runs")).len() as u64, n);
    let st = sweep(&["status", out.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&st.stdout);
    assert_eq!(st.status.code(), Some(0), "{text}");
    assert!(text.contains(&format!("{n} expected, {n} stored")), "{text}");
    let text = String::from_utf8_lossy(&sweep(&["summary", out.to_str().unwrap()]).stdout).into_owned();
    assert!(text.contains("the most likely way to jump: β =") && text.contains("theta0_deg"), "{text}");
    // The design point is the onset, β = (onset − 8.2)/0.2, to the bisection's 1e-3; importance
    // sampling about it is a second estimate, its interval covering the truth too.
    let dp = &s[0]["design_point"];
    let beta = (hi - 8.2) / 0.2;
    assert!((dp["beta"].as_f64().unwrap() - beta).abs() < 2e-3, "{dp} against β = {beta}");
    assert!((dp["params"]["theta0_deg"].as_f64().unwrap() - hi).abs() < 4e-4, "{dp}");
    assert_eq!(dp["importance"]["theta0_deg"], json!(1.0));
    let is = &s[0]["importance_sampling"];
    assert!(is["ci_low"].as_f64().unwrap() <= truth && truth <= is["ci_high"].as_f64().unwrap(), "{is}");
    assert!(is["cov"].as_f64().unwrap() < 0.3, "{is}");
    let n_all = n;
    let n = n - dp["runs"].as_u64().unwrap() - is["runs"].as_u64().unwrap();
    // Plain sampling with as many runs most likely sees no jump, and its interval reaches higher.
    let plain = sweep::stats::wilson(0, n as usize, sweep::stats::Z95).1;
    assert!(hi_ci < plain / 2.0, "{hi_ci:e} against plain sampling's {plain:e} in {n} runs");
    assert!(n_all < 1000, "{n_all} runs in all");
}

/// Two grid points, three levels at most (the jump is out of reach: a short span): one process,
/// or two shards one after the other, give the same runs and the same summary; a resume of a
/// finished dataset runs nothing, and one of a dataset holding only the first level completes it
/// to the same.
#[test]
fn a_subset_simulation_is_the_same_whatever_the_sharding_and_resume() {
    let t = tempfile::tempdir().unwrap();
    let spec = json!({"name": "ss", "span": {"seconds": 0.05}, "solver": {"rtol": 1e-6, "atol": 1e-7},
        "axes": {"h_d": {"values": [0.004, 0.006]}},
        "sample": {"n": 20, "method": "subset", "p0": 0.25, "levels": 3, "seed": 2,
            "params": {"theta0_deg": {"uniform": [6, 10]}, "k2": {"normal": {"sd": 0.0001}}}}});
    let s = write_spec(t.path(), "ss", &spec);
    let (a, b) = (t.path().join("a"), t.path().join("b"));
    let r = ok(&["run", s.to_str().unwrap(), "--out", a.to_str().unwrap(), "--quiet", "--jobs", "2"]);
    // Level 0, then 2 levels of 3 steps each (4 samples per chain).
    assert!(r.contains("in 7 round(s)"), "{r}");
    for k in ["2/2", "1/2"] {
        ok(&["run", s.to_str().unwrap(), "--out", b.to_str().unwrap(), "--quiet", "--jobs", "1", "--shard", k]);
    }
    let r = ok(&["run", s.to_str().unwrap(), "--out", b.to_str().unwrap(), "--quiet", "--resume"]);
    assert!(r.contains("98 runs in this shard; 98 already stored, 0 run now"), "{r}");
    // Without --resume, a dataset holding the simulation's runs is refused, as a grid's is.
    let o = sweep(&["run", s.to_str().unwrap(), "--out", b.to_str().unwrap(), "--quiet"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("already holds 98 of the 98 runs") && stderr(&o).contains("--resume"),
        "{}",
        stderr(&o)
    );
    // The same simulation under another description: every run stored, its plan recorded.
    let mut other = spec.clone();
    other["description"] = json!("the same runs");
    let b2 = t.path().join("b2");
    assert!(std::process::Command::new("cp").arg("-r").arg(&b).arg(&b2).status().unwrap().success());
    ok(&[
        "run",
        write_spec(t.path(), "other", &other).to_str().unwrap(),
        "--out",
        b2.to_str().unwrap(),
        "--quiet",
        "--resume",
    ]);
    let st = String::from_utf8_lossy(&sweep(&["status", b2.to_str().unwrap()]).stdout).into_owned();
    assert_eq!(st.matches("98 expected, 98 stored").count(), 3, "{st}");
    let (sa, sb) = (summary(&a), summary(&b));
    assert_eq!(sa, sb);
    assert_eq!(sa.len(), 2);
    for p in &sa {
        assert_eq!(p["levels"].as_array().unwrap().len(), 3, "{p}");
        assert_eq!(p["p_jump"], json!(0.0));
        assert!(p["ci_high"].as_f64().unwrap() > 0.0, "{p}");
    }
    let ids = |d: &std::path::Path| {
        let mut v: Vec<sweep::id::RunId> = rows(&d.join("runs")).into_iter().map(|r| r.run_id).collect();
        v.sort();
        v
    };
    assert_eq!(ids(&a), ids(&b));
    // A dataset with only its first level (the other rounds lost): resume completes it the same.
    let c = t.path().join("c");
    let mut first = spec.clone();
    first["sample"]["levels"] = json!(1);
    first["name"] = json!("first");
    ok(&["run", write_spec(t.path(), "first", &first).to_str().unwrap(), "--out", c.to_str().unwrap(), "--quiet"]);
    let r = ok(&["run", s.to_str().unwrap(), "--out", c.to_str().unwrap(), "--quiet", "--resume"]);
    assert!(r.contains("40 already stored"), "{r}");
    let sc: Vec<Value> = summary(&c).into_iter().filter(|p| p["plan"] == "ss").collect();
    assert_eq!(sc, sa);
}

#[test]
fn bad_subset_sections_are_refused_naming_the_field() {
    let t = tempfile::tempdir().unwrap();
    let theta = json!({"theta0_deg": {"normal": {"sd": 0.2}}});
    let cases: Vec<(Value, &str, &str)> = vec![
        (json!({"n": 128, "p0": 0.1, "params": theta}), "sample.p0", "\"method\": \"subset\""),
        (json!({"n": 100, "method": "subset", "p0": 0.3, "params": theta}), "sample.p0", "1/m for a whole m"),
        (json!({"n": 105, "method": "subset", "params": theta}), "sample.n", "multiple of 1/p0 = 10"),
        (json!({"n": 10, "method": "subset", "params": theta}), "sample.n", "from 20"),
        (json!({"n": 100, "method": "subset", "levels": 0, "params": theta}), "sample.levels", "[1, 40]"),
        (json!({"n": 100, "method": "subset", "target_ci": 0.1, "params": theta}), "sample.target_ci", "subset"),
        (
            json!({"n": 100, "method": "subset", "params": {"theta0_deg": {"normal": {"sd": 0.2}},
                "A": {"choice": {"values": [0.4, 0.6]}}}}),
            "sample.params.A",
            "make it an axis",
        ),
    ];
    for (i, (sample, path, what)) in cases.into_iter().enumerate() {
        let spec = json!({"name": "e", "sample": sample});
        let out = t.path().join(format!("o{i}"));
        let o = sweep(&["run", write_spec(t.path(), "e", &spec).to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "case {i}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(path) && e.contains(what), "case {i}: want `{path}` … `{what}`, got {e}");
        assert!(!out.exists(), "case {i} wrote something");
    }
}
