//! The surrogate (directional simulation with a Gaussian process) end to end: a rare jump probability against the one the bisected
//! onset gives, the same runs and estimate whatever the sharding or resume, and the spec's
//! errors.

use serde_json::{Value, json};
use statrs::distribution::{ContinuousCDF, Normal};
use wiper_core::{Params, SolverOptions, simulate};

use crate::common::{ok, rows, stderr, summary, sweep, write_spec};

fn solver() -> SolverOptions {
    SolverOptions { rtol: 1e-6, atol: 1e-7, ..SolverOptions::default() }
}

/// θ0 normal about 8.2° (sd 0.2°) at Table 1 and h_d = 5 mm, P(jump) = 1 − Φ((onset − 8.2)/0.2)
/// ≈ 2.4e-4 from the onset bisected to 1e-7° with the same solver: in one dimension the two
/// directions are the whole population, and the estimate is the onset's to the bisection's
/// 1e-3 sd, in 16 runs.
#[test]
fn the_surrogate_finds_a_rare_jump_probability_from_the_onset() {
    let jumps_at = |theta0: f64| {
        let p = Params { theta0_deg: theta0, h_d: 0.005, ..Params::table1() };
        simulate(&p, &solver(), p.period(), None).unwrap().summary.jumped()
    };
    let (mut lo, mut hi) = (8.5, 9.5);
    while hi - lo > 1e-7 {
        let mid = 0.5 * (lo + hi);
        if jumps_at(mid) { hi = mid } else { lo = mid }
    }
    let truth = Normal::standard().sf((hi - 8.2) / 0.2);
    let t = tempfile::tempdir().unwrap();
    let spec = json!({"name": "rare", "base": {"h_d": 0.005, "theta0_deg": 8.2},
        "solver": {"rtol": 1e-6, "atol": 1e-7},
        "sample": {"n": 3, "method": "kriging", "seed": 4,
            "params": {"theta0_deg": {"normal": {"sd": 0.2}}}}});
    let out = t.path().join("o");
    let r =
        ok(&["run", write_spec(t.path(), "rare", &spec).to_str().unwrap(), "--out", out.to_str().unwrap(), "--quiet"]);
    let s = summary(&out);
    let (p, lo_ci, hi_ci) =
        (s[0]["p_jump"].as_f64().unwrap(), s[0]["ci_low"].as_f64().unwrap(), s[0]["ci_high"].as_f64().unwrap());
    let n = s[0]["n"].as_u64().unwrap();
    let k = &s[0]["surrogate"];
    eprintln!("onset {hi:.7}°: truth {truth:.3e}, estimate {p:.3e} in [{lo_ci:.3e}, {hi_ci:.3e}], {n} runs, {k}; {r}");
    assert!(lo_ci <= truth && truth <= hi_ci);
    assert!((p - truth).abs() < 0.01 * truth, "{p} against {truth}");
    assert_eq!(s[0]["stopped"], json!(true));
    assert_eq!(k["converged"], json!(true), "{k}");
    assert_eq!(n, 16, "the nominal, 14 runs along the ray that jumps, 1 along the other");
    assert_eq!(rows(&out.join("runs")).len() as u64, n);
    let st = sweep(&["status", out.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&st.stdout);
    assert_eq!(st.status.code(), Some(0), "{text}");
    assert!(text.contains(&format!("{n} expected, {n} stored")), "{text}");
    let text = String::from_utf8_lossy(&sweep(&["summary", out.to_str().unwrap()]).stdout).into_owned();
    assert!(text.contains("Surrogate (directional simulation)") && text.contains("bounds"), "{text}");
    // The design point, free: the ray's bracket end, the onset within the bisection's 1e-3 sd.
    let dp = &s[0]["design_point"];
    let at = dp["params"]["theta0_deg"].as_f64().unwrap();
    assert!((at - hi).abs() <= 1e-3 * 0.2 + 1e-6 && dp["runs"] == json!(0), "{dp} against the onset {hi}");
    assert!((dp["beta"].as_f64().unwrap() - (hi - 8.2) / 0.2).abs() < 2e-3, "{dp}");
    assert!(text.contains("the most likely way to jump among the directions run"), "{text}");
    // Plain sampling with as many runs most likely sees no jump, and its interval reaches higher.
    let plain = sweep::stats::wilson(0, n as usize, sweep::stats::Z95).1;
    assert!(hi_ci < plain / 20.0, "{hi_ci:e} against plain sampling's {plain:e} in {n} runs");
}

/// Two grid points: one process, or two shards one after the other, give the same runs and the
/// same summary; a resume of a finished dataset runs nothing; one of a dataset holding only the
/// initial design (a spec stopping there) completes it to the same.
#[test]
fn a_surrogate_estimate_is_the_same_whatever_the_sharding_and_resume() {
    let t = tempfile::tempdir().unwrap();
    let spec = json!({"name": "ak", "base": {"theta0_deg": 8.2}, "solver": {"rtol": 1e-6, "atol": 1e-7},
        "axes": {"h_d": {"values": [0.005, 0.0055]}},
        "sample": {"n": 4, "method": "kriging", "batch": 3, "max_runs": 90, "seed": 2,
            "params": {"theta0_deg": {"normal": {"sd": 0.2}}, "k2": {"normal": {"sd": 0.00014}}}}});
    let s = write_spec(t.path(), "ak", &spec);
    let (a, b) = (t.path().join("a"), t.path().join("b"));
    let r = ok(&["run", s.to_str().unwrap(), "--out", a.to_str().unwrap(), "--quiet", "--jobs", "2"]);
    for k in ["2/2", "1/2"] {
        ok(&["run", s.to_str().unwrap(), "--out", b.to_str().unwrap(), "--quiet", "--jobs", "1", "--shard", k]);
    }
    let sa = summary(&a);
    let runs: u64 = sa.iter().map(|p| p["n"].as_u64().unwrap()).sum();
    eprintln!("{r}; {runs} runs: {sa:?}");
    assert!(sa.iter().all(|p| p["surrogate"]["batches"].as_u64().unwrap() >= 1), "batches after the first: {sa:?}");
    let r = ok(&["run", s.to_str().unwrap(), "--out", b.to_str().unwrap(), "--quiet", "--resume"]);
    assert!(r.contains(&format!("{runs} runs in this shard; {runs} already stored, 0 run now")), "{r}");
    let o = sweep(&["run", s.to_str().unwrap(), "--out", b.to_str().unwrap(), "--quiet"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--resume"), "{}", stderr(&o));
    assert_eq!(sa, summary(&b));
    let ids = |d: &std::path::Path| {
        let mut v: Vec<(u64, sweep::id::RunId)> =
            rows(&d.join("runs")).into_iter().map(|r| (r.index, r.run_id)).collect();
        v.sort();
        v
    };
    assert_eq!(ids(&a), ids(&b));
    let c = t.path().join("c");
    let mut first = spec.clone();
    first["sample"]["max_runs"] = json!(5);
    first["name"] = json!("first");
    ok(&["run", write_spec(t.path(), "first", &first).to_str().unwrap(), "--out", c.to_str().unwrap(), "--quiet"]);
    let r = ok(&["run", s.to_str().unwrap(), "--out", c.to_str().unwrap(), "--quiet", "--resume"]);
    assert!(r.contains("already stored"), "{r}");
    let sc: Vec<Value> = summary(&c).into_iter().filter(|p| p["plan"] == "ak").collect();
    assert_eq!(sc, sa);
}

#[test]
fn bad_surrogate_sections_are_refused_naming_the_field() {
    let t = tempfile::tempdir().unwrap();
    let theta = json!({"theta0_deg": {"normal": {"sd": 0.2}}});
    let cases: Vec<(Value, &str, &str)> = vec![
        (json!({"n": 128, "population": 100000, "params": theta}), "sample.population", "\"method\": \"kriging\""),
        (json!({"n": 1, "method": "kriging", "params": theta}), "sample.n", "from 2"),
        (
            json!({"n": 10, "method": "kriging", "population": 10, "params": theta}),
            "sample.population",
            "[1000, 4194284]",
        ),
        (json!({"n": 10, "method": "kriging", "batch": 64, "params": theta}), "sample.batch", "[1, 63]"),
        (json!({"n": 10, "method": "kriging", "max_runs": 5, "params": theta}), "sample.max_runs", "[11, "),
        (json!({"n": 10, "method": "kriging", "target_ci": 0.1, "params": theta}), "sample.target_ci", "kriging"),
        (
            json!({"n": 10, "method": "kriging", "params": {"theta0_deg": {"normal": {"sd": 0.2}},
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
