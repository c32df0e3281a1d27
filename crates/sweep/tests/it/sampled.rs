//! Sampled designs end to end: the probability of a jump against the grid's onset, determinism
//! under sharding, Saltelli indices from a real dataset, and the spec's errors.

use crate::common;

use crate::common::{ok, stderr, summary, sweep, write_spec};
use serde_json::{Value, json};
use wiper_core::{Params, SolverOptions, simulate};

fn jumps_at(theta0: f64) -> bool {
    let p = Params { theta0_deg: theta0, h_d: 0.005, ..Params::table1() };
    simulate(&p, &SolverOptions::default(), p.period(), None).unwrap().summary.jumped()
}

/// θ0 uniform over [8°, 10°] at Table 1 and h_d = 5 mm: p_jump is (10 − onset)/2, with the onset
/// found by bisection of single runs to 1e-6°. The 128 scrambled-Sobol points put one point in
/// each 1/128 of the interval, so the estimate is within 1/128 of it (not only within its
/// Wilson interval, which it is too).
#[test]
fn p_jump_under_a_uniform_attack_angle_is_the_fraction_above_the_onset() {
    let (mut lo, mut hi) = (8.0, 10.0);
    assert!(!jumps_at(lo) && jumps_at(hi));
    while hi - lo > 1e-6 {
        let mid = 0.5 * (lo + hi);
        if jumps_at(mid) { hi = mid } else { lo = mid }
    }
    let want = (10.0 - hi) / 2.0;
    let t = tempfile::tempdir().unwrap();
    let spec = json!({"name": "u", "base": {"h_d": 0.005},
        "sample": {"n": 128, "method": "sobol", "seed": 3, "params": {"theta0_deg": {"uniform": [8, 10]}}}});
    let out = t.path().join("o");
    ok(&["run", write_spec(t.path(), "u", &spec).to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    let s = summary(&out);
    assert_eq!(s.len(), 1);
    let p = s[0]["p_jump"].as_f64().unwrap();
    let (ci_lo, ci_hi) = (s[0]["ci_low"].as_f64().unwrap(), s[0]["ci_high"].as_f64().unwrap());
    eprintln!("onset {hi:.6}°: want p = {want:.5}, got {p:.5} in [{ci_lo:.4}, {ci_hi:.4}]");
    assert_eq!((s[0]["n"].as_u64(), s[0]["failed"].as_u64(), s[0]["missing"].as_u64()), (Some(128), Some(0), Some(0)));
    assert!(ci_lo <= want && want <= ci_hi);
    assert!((p - want).abs() <= 1.0 / 128.0 + 1e-12, "p {p} want {want}");
    // Each quantile within its interval (order statistics of the 128 samples), both ends given.
    for q in ["q05", "q50", "q95"] {
        let m = &s[0]["jump_margin"];
        let (v, ci) = (m[q].as_f64().unwrap(), m[format!("{q}_ci")].as_array().unwrap());
        let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
        assert!(lo <= v && v <= hi && lo < hi, "{q}: {v} in [{lo}, {hi}]");
    }
    // The Parquet table beside runs/ holds the same.
    assert!(out.join("summary.parquet").exists());
}

/// The same sampled spec in one process with 2 threads, and in 3 shards with 1 thread each,
/// resumed after the first: the same runs, the same summary.
#[test]
fn a_sampled_study_is_the_same_whatever_the_sharding() {
    let t = tempfile::tempdir().unwrap();
    let spec = json!({"name": "d", "span": {"seconds": 0.05},
        "axes": {"h_d": {"values": [0.004, 0.006]}},
        "sample": {"n": 24, "method": "lhs", "seed": 9, "params": {
            "h_d": {"normal": {"sd": 0.0002}}, "theta0_deg": {"triangular": [6, 8, 10]},
            "k2": {"lognormal": {"sigma": 0.1}}, "A": {"choice": {"values": [0.4, 0.6], "weights": [3, 1]}}}}});
    let s = write_spec(t.path(), "d", &spec);
    let (a, b) = (t.path().join("a"), t.path().join("b"));
    ok(&["run", s.to_str().unwrap(), "--out", a.to_str().unwrap(), "--quiet", "--jobs", "2"]);
    for k in ["3/3", "1/3", "2/3"] {
        ok(&["run", s.to_str().unwrap(), "--out", b.to_str().unwrap(), "--quiet", "--jobs", "1", "--shard", k]);
        if k == "3/3" {
            // A third of the runs: summary says what is missing and how to complete it (exit 1).
            let o = sweep(&["summary", b.to_str().unwrap()]);
            let text = String::from_utf8_lossy(&o.stdout);
            assert_eq!(o.status.code(), Some(1), "{text}");
            assert!(text.contains("incomplete: 32 run(s) at 2 grid point(s)") && text.contains("--resume"), "{text}");
        }
    }
    ok(&["run", s.to_str().unwrap(), "--out", b.to_str().unwrap(), "--quiet", "--resume"]);
    let (sa, sb) = (summary(&a), summary(&b));
    assert_eq!(sa, sb);
    assert_eq!(sa.len(), 2);
    // Each summary names its grid point's own values, not a sample's.
    assert_eq!(sa[0]["point"], json!({"h_d": 0.004}));
    assert_eq!(sa[1]["point"], json!({"h_d": 0.006}));
    let ids = |d: &std::path::Path| {
        let mut v: Vec<sweep::id::RunId> = common::rows(&d.join("runs")).into_iter().map(|r| r.run_id).collect();
        v.sort();
        v
    };
    assert_eq!(ids(&a), ids(&b));
    assert_eq!(ids(&a).len(), 48);
    let o = sweep(&["status", a.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stdout));
}

/// A Saltelli design: n(d+2) runs per point, and first-order and total indices of `jumped`
/// and `jump_margin` from every base point; θ0 over ±1° around 9° at h_d = 5 mm is what decides
/// the jump, far more than ±2 % of k2.
#[test]
fn a_saltelli_design_gives_indices_of_its_outputs() {
    let t = tempfile::tempdir().unwrap();
    let spec = json!({"name": "s", "base": {"theta0_deg": 9.0, "h_d": 0.005},
        "sample": {"n": 32, "method": "saltelli", "seed": 2, "params": {
            "theta0_deg": {"uniform": {"offset": [-1, 1]}}, "k2": {"normal": {"sd": 2.8e-5}}}}});
    let out = t.path().join("o");
    let r = ok(&["run", write_spec(t.path(), "s", &spec).to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    assert!(r.contains("128 run now"), "{r}");
    let s = summary(&out);
    let p = &s[0];
    assert_eq!(p["n"].as_u64(), Some(64), "A and B rows count for p_jump");
    assert_eq!(p["sobol_n"].as_u64(), Some(32));
    for output in ["jumped", "jump_margin"] {
        let th = &p["sobol"][output]["theta0_deg"];
        let k2 = &p["sobol"][output]["k2"];
        eprintln!("{output}: theta0 {th}, k2 {k2}");
        assert!(th["ST"].as_f64().unwrap() > 0.5, "{output}: {th}");
        assert!(k2["ST"].as_f64().unwrap() < 0.2, "{output}: {k2}");
        assert!(th["S1_conf"].as_f64().unwrap() > 0.0);
    }
    assert!(out.join("sensitivity.parquet").exists());
    let o = sweep(&["summary", out.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("Sobol indices") && text.contains("theta0_deg"), "{text}");
}

#[test]
fn bad_sample_sections_are_refused_naming_the_field() {
    let t = tempfile::tempdir().unwrap();
    let cases: Vec<(Value, &str, &str)> = vec![
        (json!({"n": 8, "params": {"h_d": {"normal": {"sd": 0}}}}), "sample.params.h_d.normal.sd", "> 0"),
        (
            json!({"n": 8, "params": {"theta0_deg": {"uniform": [10, 8]}}}),
            "sample.params.theta0_deg.uniform",
            "lo < hi",
        ),
        (json!({"n": 100, "method": "sobol", "params": {"h_d": {"normal": {"sd": 1e-4}}}}), "sample.n", "power of two"),
        (
            json!({"n": 8, "params": {"A": {"normal": {"mean": 0.1, "sd": 0.1}}}}),
            "sample.params.A",
            "outside the allowed range",
        ),
        (
            json!({"n": 8, "params": {"theta0_deg": {"uniform": {"offset": [-70, 1]}}}}),
            "sample.params.theta0_deg",
            "leaves the allowed range",
        ),
        (json!({"n": 8, "params": {"nope": {"normal": {"sd": 1}}}}), "sample.params.nope", "unknown parameter"),
        (json!({"n": 8, "params": {"h_d": {"gauss": {"sd": 1}}}}), "sample.params.h_d.gauss", "not a distribution"),
        (json!({"n": 8, "params": {"A": {"choice": {"values": [0.4, 0.6]}}}}), "sample.params", "make them an axis"),
        (json!({"n": 8, "params": {"h_d": {"uniform": [0.004, 0.006]}}}), "sample.params.h_d", "is an axis"),
        (
            json!({"n": 8, "method": "random", "replicates": 2, "params": {"h_d": {"normal": {"sd": 1e-4}}}}),
            "sample.replicates",
            "sobol or lhs",
        ),
        (
            json!({"n": 8, "replicates": 3, "params": {"h_d": {"normal": {"sd": 1e-4}}}}),
            "sample.replicates",
            "power of two",
        ),
        (
            json!({"n": 8, "replicates": 8, "params": {"h_d": {"normal": {"sd": 1e-4}}}}),
            "sample.n",
            "at least 2 points in each",
        ),
        (
            json!({"n": 8, "method": "halton", "params": {"h_d": {"normal": {"sd": 1e-4}}}}),
            "sample.method",
            "random, lhs, sobol, saltelli",
        ),
    ];
    for (i, (sample, path, what)) in cases.into_iter().enumerate() {
        let spec = json!({"name": "e", "axes": {"h_d": {"values": [0.005]}}, "sample": sample});
        let out = t.path().join(format!("o{i}"));
        let o = sweep(&["run", write_spec(t.path(), "e", &spec).to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "case {i}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(path) && e.contains(what), "case {i}: want `{path}` … `{what}`, got {e}");
        assert!(!out.exists(), "case {i} wrote something");
    }
}

/// Discrete choices draw some runs more than once: each is run once, by the shard of its first
/// index, so shards run into one directory without `--resume` never find each other's runs;
/// `plan` and `status` count the distinct runs.
#[test]
fn repeated_samples_run_once_in_the_shard_of_their_first_index() {
    let t = tempfile::tempdir().unwrap();
    let spec = json!({"name": "dup", "span": {"seconds": 0.05}, "base": {"theta0_deg": 10},
        "sample": {"n": 16, "method": "random", "seed": 4, "params": {
            "A": {"choice": {"values": [0.3, 0.4, 0.5, 0.45]}},
            "theta0_deg": {"uniform": {"offset": [-1e-16, 1e-16]}}}}});
    let s = write_spec(t.path(), "dup", &spec);
    let o = sweep(&["plan", s.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(text.contains("16 runs") && text.contains("4 distinct"), "{text}");
    let out = t.path().join("o");
    for k in ["1/2", "2/2"] {
        ok(&["run", s.to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet", "--shard", k]);
    }
    assert_eq!(common::rows(&out.join("runs")).len(), 4);
    let o = sweep(&["status", out.to_str().unwrap()]);
    let st = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{st}");
    assert!(st.contains("4 expected, 4 stored"), "{st}");
    let p = &summary(&out)[0];
    assert_eq!((p["n"].as_u64(), p["missing"].as_u64()), (Some(16), Some(0)), "every sample counts, repeats too");
}

/// Sampling in rounds: points far from the onset stop after the first round, the point at the
/// onset doubles until its interval is narrow; the same runs in 2 shards as in one, and status
/// expects what the rounds reached.
#[test]
fn rounds_spend_samples_where_the_answer_is_uncertain() {
    let t = tempfile::tempdir().unwrap();
    // rtol 1e-6: the rounds' logic, not the solver's accuracy, is under test (twice as fast).
    let spec = json!({"name": "r", "base": {"h_d": 0.005}, "axes": {"theta0_deg": {"values": [6, 9, 12]}},
        "solver": {"rtol": 1e-6, "atol": 1e-7},
        "sample": {"n": 2048, "method": "sobol", "seed": 1, "target_ci": 0.1,
            "params": {"theta0_deg": {"uniform": {"offset": [-0.5, 0.5]}}}}});
    let s = write_spec(t.path(), "r", &spec);
    let (a, b) = (t.path().join("a"), t.path().join("b"));
    let r = ok(&["run", s.to_str().unwrap(), "--out", a.to_str().unwrap(), "--quiet"]);
    assert!(r.contains("160 run now") && r.contains("in 4 round(s)"), "{r}");
    for k in ["2/2", "1/2"] {
        ok(&["run", s.to_str().unwrap(), "--out", b.to_str().unwrap(), "--quiet", "--shard", k]);
    }
    let (sa, sb) = (summary(&a), summary(&b));
    assert_eq!(sa, sb);
    let n: Vec<u64> = sa.iter().map(|p| p["n"].as_u64().unwrap()).collect();
    assert_eq!(n, [16, 128, 16], "the default first round is 16 for ±0.1");
    for p in &sa {
        assert_eq!(p["stopped"], json!(true));
        let hw = (p["ci_high"].as_f64().unwrap() - p["ci_low"].as_f64().unwrap()) / 2.0;
        assert!(hw <= 0.1, "{p}");
    }
    let o = sweep(&["status", b.to_str().unwrap()]);
    let st = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{st}");
    assert!(st.contains("160 expected, 160 stored"), "{st}");
    // A first round half done (the first 8 samples of every point, by a fixed-n plan of the
    // same sequence): the rounds reuse them and reach the same answer.
    let c = t.path().join("c");
    let mut half = spec.clone();
    half["name"] = json!("h");
    half["sample"]["n"] = json!(8);
    half["sample"].as_object_mut().unwrap().remove("target_ci");
    ok(&["run", write_spec(t.path(), "h", &half).to_str().unwrap(), "--out", c.to_str().unwrap(), "--quiet"]);
    let r = ok(&["run", s.to_str().unwrap(), "--out", c.to_str().unwrap(), "--quiet", "--resume"]);
    assert!(r.contains("24 already stored, 136 run now"), "{r}");
    let sc: Vec<Value> = summary(&c).into_iter().filter(|p| p["plan"] == "r").collect();
    assert_eq!(sc, sa);
}

/// A correlation that names no sampled parameter, repeats a pair, leaves (−1, 1), is not a
/// correlation matrix, or comes with a Saltelli design is refused by its path; a valid one runs.
#[test]
fn bad_correlations_are_refused_naming_the_field() {
    let t = tempfile::tempdir().unwrap();
    let params =
        json!({"h_d": {"normal": {"sd": 0.0002}}, "k2": {"normal": {"sd": 0.0001}}, "A": {"uniform": [0.3, 0.5]}});
    let cases: Vec<(Value, &str, &str)> = vec![
        (json!({"h_d": 1}), "sample.correlation", "list of [name, name, correlation] triples"),
        (json!([["h_d", "B", 0.5]]), "sample.correlation[0]", "not a sampled parameter (h_d, k2, A)"),
        (json!([["h_d", "h_d", 0.5]]), "sample.correlation[0]", "with itself"),
        (json!([["h_d", "k2", 1.0]]), "sample.correlation[0]", "(-1, 1)"),
        (json!([["h_d", "k2", 0.5], ["k2", "h_d", 0.2]]), "sample.correlation[1]", "a second time"),
        (
            json!([["h_d", "k2", 0.9], ["h_d", "A", 0.9], ["k2", "A", -0.9]]),
            "sample.correlation",
            "not positive definite",
        ),
    ];
    for (i, (c, path, what)) in cases.into_iter().enumerate() {
        let spec = json!({"name": "c", "sample": {"n": 8, "method": "random", "params": params, "correlation": c}});
        let out = t.path().join(format!("o{i}"));
        let o = sweep(&["run", write_spec(t.path(), "c", &spec).to_str().unwrap(), "--out", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "case {i}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(path) && e.contains(what), "case {i}: want `{path}` … `{what}`, got {e}");
        assert!(!out.exists(), "case {i} wrote something");
    }
    let saltelli = json!({"name": "c", "sample": {"n": 8, "method": "saltelli", "params": params,
        "correlation": [["h_d", "k2", 0.5]]}});
    let o = sweep(&["plan", write_spec(t.path(), "s", &saltelli).to_str().unwrap()]);
    assert!(stderr(&o).contains("sample.correlation") && stderr(&o).contains("independent inputs"), "{}", stderr(&o));
    let fine = json!({"name": "c", "span": {"seconds": 0.01},
        "sample": {"n": 8, "method": "random", "params": params, "correlation": [["h_d", "k2", 0.5]]}});
    ok(&[
        "run",
        write_spec(t.path(), "f", &fine).to_str().unwrap(),
        "--out",
        t.path().join("f").to_str().unwrap(),
        "--quiet",
    ]);
}
