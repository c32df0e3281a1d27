//! A dataset knows its study: another study is refused naming the difference, repeated values
//! are spec errors, a study of format 1 keeps its plans, the runs directory holds only parts,
//! and every solver option is stored and verifies (datasets of earlier results versions:
//! `versions.rs`).

use crate::common::*;

#[test]
fn another_study_is_refused_naming_the_difference_and_nothing_is_written() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("o");
    let o = out.to_str().unwrap();
    let s = write_spec(t.path(), "a", &grid("a", 4, serde_json::json!({})));
    ok(&["run", s.to_str().unwrap(), "--out", o, "--quiet"]);
    let before = snapshot(&out);
    for (change, needle) in [
        (serde_json::json!({"span": {"seconds": 0.2}}), "span: the dataset's runs have 0.3 s, this spec 0.2 s"),
        (serde_json::json!({"span": {"cycles": 1}}), "span:"),
        (
            serde_json::json!({"solver": {"rtol": 1e-7}}),
            "solver.rtol: the dataset's runs have 0.00000001, this spec 0.0000001",
        ),
        (
            serde_json::json!({"solver": {"method": "dp5"}}),
            "solver.method: the dataset's runs have tsit5, this spec dp5",
        ),
        (serde_json::json!({"base": {"h_d": 0.004}}), "base.h_d: the dataset's runs have 0.005, this spec 0.004"),
        (serde_json::json!({"base": {"theta_c_deg": 15}}), "base.theta_c_deg"),
        (
            serde_json::json!({"profile": {"points": [[0, 0], [0.5, 3], [1, 0]]}}),
            "profile: the dataset's runs have none, this spec [[0.0,0.0],[0.5,3.0],[1.0,0.0]]",
        ),
        (
            serde_json::json!({"span": {"seconds": 0.3, "after_jump": "continue"}}),
            "span: the dataset's runs have 0.3 s, this spec 0.3 s, continued after a jump",
        ),
        (
            serde_json::json!({"solver": {"h_max": 0.01}}),
            "solver.h_max: the dataset's runs have period/200 (the default), this spec 0.01 s",
        ),
    ] {
        let v = grid("a", 4, change.clone());
        let s2 = write_spec(t.path(), "b", &v);
        for extra in [&["--resume"][..], &[][..]] {
            let mut args = vec!["run", s2.to_str().unwrap(), "--out", o, "--quiet"];
            args.extend(extra);
            let r = sweep(&args);
            assert_eq!(r.status.code(), Some(2), "{change}: {}", stderr(&r));
            assert!(
                stderr(&r).contains(needle) && stderr(&r).contains("nothing was written"),
                "{change}: {}",
                stderr(&r)
            );
        }
        let r = sweep(&["boundary", s2.to_str().unwrap(), "--out", o, "--quiet"]);
        assert_eq!(r.status.code(), Some(2), "boundary {change}");
        assert_eq!(snapshot(&out), before, "{change}: the refused request changed the dataset");
    }
    // A profile that is zero everywhere is no profile: the same study and the same runs.
    let flat = grid("a", 4, serde_json::json!({"profile": {"points": [[0, 0], [0.5, 0], [1, 0]]}}));
    let s5 = write_spec(t.path(), "flat", &flat);
    let r = ok(&["run", s5.to_str().unwrap(), "--out", o, "--resume", "--quiet"]);
    assert_eq!(count_before(&r, " already stored"), 4, "{r}");
    // Extending the study: more values of the swept axis, and a new swept parameter.
    let more = grid("more", 6, serde_json::json!({}));
    let s3 = write_spec(t.path(), "more", &more);
    let r = ok(&["run", s3.to_str().unwrap(), "--out", o, "--resume", "--quiet"]);
    // θ0 = 6 i / n: n = 6 gives 0, 1, …, 5, of which n = 4 (0, 1.5, 3, 4.5) has 0 and 3.
    assert_eq!(count_before(&r, " already stored"), 2, "{r}");
    let b = serde_json::json!({"name": "b", "axes": {"B": {"values": [5, 8]}, "theta0_deg": {"values": [0, 1.5]}}, "span": {"seconds": 0.3}});
    let s4 = write_spec(t.path(), "bx", &b);
    let r = ok(&["run", s4.to_str().unwrap(), "--out", o, "--resume", "--quiet"]);
    assert_eq!(count_before(&r, " already stored"), 2, "B = 5 is the base value: {r}");
    let (code, text) = status(&out);
    assert_eq!(code, Some(0), "{text}");
    assert!(
        ["`a` (spec ", "`more` (spec ", "`b` (spec "].iter().all(|p| text.contains(p))
            && text.contains("6 runs, 1 shard"),
        "{text}"
    );
    assert!(text.contains("all plans: 10 expected, 10 stored, 0 missing"), "{text}");
    // Now that B is swept, a fixed B other than the base is an extension too.
    let c = grid("c", 4, serde_json::json!({"base": {"B": 8}}));
    let s5 = write_spec(t.path(), "c", &c);
    let r = ok(&["run", s5.to_str().unwrap(), "--out", o, "--resume", "--quiet"]);
    assert_eq!(count_before(&r, " already stored"), 2, "{r}");
}

#[test]
fn negative_zero_is_zero_and_repeats_are_spec_errors() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("o");
    let o = out.to_str().unwrap();
    let a = serde_json::json!({"name": "z", "axes": {"theta0_deg": {"values": [0.0, 1.0]}}, "span": {"seconds": 0.1}});
    let b = serde_json::json!({"name": "z", "axes": {"theta0_deg": {"values": [-0.0, 1.0]}}, "span": {"seconds": 0.1}});
    ok(&["run", write_spec(t.path(), "a", &a).to_str().unwrap(), "--out", o, "--quiet"]);
    let r = ok(&["run", write_spec(t.path(), "b", &b).to_str().unwrap(), "--out", o, "--resume", "--quiet"]);
    assert_eq!(count_before(&r, " already stored"), 2, "{r}");
    assert_eq!(rows(&out.join("runs")).len(), 2);
    for (text, needle) in [
        (
            r#"{"axes": {"h_d": {"values": [0.004, 0.004, 0.005]}}}"#,
            "axes.h_d gives the value 0.004 twice (values 0 and 1)",
        ),
        (r#"{"axes": {"theta0_deg": {"values": [0, -0.0]}}}"#, "axes.theta0_deg gives the value 0 twice"),
        (r#"{"axes": {"h_d": {"linspace": {"start": 0.004, "stop": 0.004, "num": 3}}}}"#, "axes.h_d gives the value"),
        (
            r#"{"axes": {"h_d": {"values": [0.004]}, "h_d": {"values": [0.005]}}}"#,
            "at axes.h_d: the key `h_d` is given twice",
        ),
        (r#"{"name": "x", "name": "y"}"#, "at name: the key `name` is given twice"),
        (
            r#"{"axes": {"A": {"values": [0.3, 0.3]}, "E": {"values": [0.1, 0.1]}}, "zip": [["A", "E"]]}"#,
            "zip[0] gives the same values twice",
        ),
    ] {
        let p = t.path().join("bad.json");
        std::fs::write(&p, text).unwrap();
        let r = sweep(&["plan", p.to_str().unwrap()]);
        assert_eq!(r.status.code(), Some(2), "{text}");
        assert!(stderr(&r).contains(needle), "{text}: {}", stderr(&r));
    }
    // A zip group may repeat a value in one member, as long as the pairs differ.
    let p = t.path().join("zip.json");
    std::fs::write(&p, r#"{"axes": {"A": {"values": [0.3, 0.3]}, "E": {"values": [0.1, 0.2]}}, "zip": [["A", "E"]]}"#)
        .unwrap();
    assert!(sweep(&["plan", p.to_str().unwrap()]).status.success());
}

/// A dataset planned before computed axis values were exact decimals (study format 1) keeps its
/// plans as they were, and refuses a spec with a computed axis, naming why; `values` lists pass.
#[test]
fn a_format_1_study_refuses_computed_axes_and_keeps_its_plans() {
    use serde_json::json;
    let t = tempfile::tempdir().unwrap();
    let listed = json!({"name": "v", "span": {"seconds": 0.02}, "axes": {"h_d": {"values": [0.004, 0.0045]}}});
    let ranged = json!({"name": "r", "span": {"seconds": 0.02}, "axes": {"h_d": {"range": {"start": 0.004, "stop": 0.0045, "step": 0.00025}}}});
    let a = t.path().join("a");
    ok(&["run", write_spec(t.path(), "v", &listed).to_str().unwrap(), "--out", a.to_str().unwrap(), "--quiet"]);
    let study = a.join("runs.state/study.json");
    let mut v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&study).unwrap()).unwrap();
    assert_eq!(v["format"], json!(2));
    v["format"] = json!(1);
    // As a build of format 1 wrote it: no checksum, no seals.
    v.as_object_mut().unwrap().remove("checksum");
    v.as_object_mut().unwrap().remove("sealed");
    std::fs::write(&study, v.to_string()).unwrap();
    let before = snapshot(&a);
    let r =
        sweep(&["run", write_spec(t.path(), "r", &ranged).to_str().unwrap(), "--out", a.to_str().unwrap(), "--resume"]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("axis values") && stderr(&r).contains("0.0045000000000000005"), "{}", stderr(&r));
    assert_eq!(snapshot(&a), before);
    let r = sweep(&["status", a.to_str().unwrap()]);
    assert_eq!(r.status.code(), Some(0), "{}", String::from_utf8_lossy(&r.stdout));
}

#[test]
fn the_runs_directory_holds_only_parts_and_a_dataset_of_the_earlier_layout_is_moved() {
    let t = tempfile::tempdir().unwrap();
    let s = write_spec(t.path(), "r", &short_spec("r", 4));
    let out = t.path().join("o");
    let o = out.to_str().unwrap();
    ok(&["run", s.to_str().unwrap(), "--out", o, "--quiet"]);
    let (dir, state) = (out.join("runs"), out.join("runs.state"));
    assert!(sweep::dataset::list(&dir).unwrap().iter().all(|n| sweep::dataset::names::is_part(n)));
    assert!(state.join("study.json").exists() && state.join("lock").exists());
    let want = rows(&dir);
    // The earlier layout: the study and the lock inside runs/.
    std::fs::rename(state.join("study.json"), dir.join("_study.json")).unwrap();
    std::fs::remove_dir_all(&state).unwrap();
    std::fs::write(dir.join(".lock"), b"").unwrap();
    let (code, text) = status(&out);
    assert_eq!(code, Some(0), "{text}");
    assert!(state.join("study.json").exists() && !dir.join("_study.json").exists() && !dir.join(".lock").exists());
    assert!(sweep::dataset::list(&dir).unwrap().iter().all(|n| sweep::dataset::names::is_part(n)));
    let r = ok(&["run", s.to_str().unwrap(), "--out", o, "--resume", "--quiet"]);
    assert_eq!(count_before(&r, " run now"), 0, "{r}");
    assert_same(&want, &rows(&dir), "moved");
    // One with a journal of an unfinished writer of the earlier layout is refused, unchanged.
    std::fs::rename(state.join("study.json"), dir.join("_study.json")).unwrap();
    std::fs::remove_dir_all(&state).unwrap();
    std::fs::write(dir.join(".journal-s001of001-deadbeef0000-00000.jsonl"), b"").unwrap();
    let before = snapshot(&out);
    let r = sweep(&["status", o]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("earlier layout") && stderr(&r).contains(".journal-s001of001"), "{}", stderr(&r));
    assert_eq!(snapshot(&out), before);
}

/// Every solver option is a column, and a dataset whose options are not the defaults verifies:
/// before results version 13, `h_max`, `max_steps` and `max_events` were not stored, so every
/// row of such a dataset failed its id check (`status` counted none, `compact` refused).
#[test]
fn a_dataset_with_every_solver_option_changed_stores_and_verifies_them() {
    let t = tempfile::tempdir().unwrap();
    let solver = serde_json::json!({"method": "dp5", "rtol": 1e-7, "atol": 2e-9, "h_max": 1e-3, "max_steps": 200000, "max_events": 5000});
    let s = write_spec(t.path(), "o", &grid("o", 4, serde_json::json!({"solver": solver})));
    let out = t.path().join("o");
    let o = out.to_str().unwrap();
    ok(&["run", s.to_str().unwrap(), "--out", o, "--quiet"]);
    let want = wiper_core::SolverOptions {
        method: wiper_core::MethodName::Dp5,
        rtol: 1e-7,
        atol: 2e-9,
        h_max: Some(1e-3),
        max_steps: 200_000,
        max_events: 5000,
    };
    let got = rows(&out.join("runs"));
    assert_eq!(got.len(), 4);
    assert!(got.iter().all(|r| r.options == want), "{:?}", got[0].options);
    let (code, text) = status(&out);
    assert_eq!(code, Some(0), "{text}");
    assert!(text.contains("4 stored, 0 missing") && text.contains("status: complete"), "{text}");
    let again = ok(&["run", s.to_str().unwrap(), "--out", o, "--resume"]);
    assert!(again.contains("4 already stored, 0 run now"), "{again}");
    ok(&["compact", o]);
    let into = t.path().join("into");
    ok(&["merge", into.to_str().unwrap(), o]);
    assert_same(&rows(&into.join("runs")), &got, "merged");
    assert_eq!(status(&into).0, Some(0));
}
