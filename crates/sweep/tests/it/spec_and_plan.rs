//! Grid expansion (counts and exact values) and every kind of spec error.

use serde_json::json;
use sweep::plan::Plan;
use sweep::spec::{AxisValues, Spec};

use crate::common::{short_spec, stderr, sweep, write_spec};

static NO_STOP: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

fn plan(v: serde_json::Value) -> Plan {
    Plan::build(Spec::from_value(v).unwrap(), false, &NO_STOP).unwrap()
}

#[test]
fn axis_values_are_computed_from_their_index() {
    // Computed from the index (start + i·step), not accumulated: ten additions of 0.1 give
    // 0.9999999999999999, while 0 + 10 × 0.1 is 1.0.
    let r = AxisValues::Range { start: 0.0, stop: 1.0, step: 0.1 }.expand_as(false);
    assert_eq!(r.len(), 11);
    assert_eq!(r[3], 0.30000000000000004);
    assert_eq!(r[7], 0.7000000000000001);
    assert_eq!(r[10], 1.0);
    // ... and then rounded to the decimals they stand for, as a `values` list gives them.
    let r = AxisValues::Range { start: 0.0, stop: 1.0, step: 0.1 }.expand();
    assert_eq!(r, [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]);
    let h = AxisValues::Range { start: 0.002, stop: 0.008, step: 0.0005 }.expand();
    assert_eq!(h[5], 0.0045, "0.002 + 5 x 0.0005 is 0.0045000000000000005 in binary");
    assert_eq!(AxisValues::Linspace { start: 0.004, stop: 0.0065, num: 6 }.expand()[5], 0.0065);
    // A value that is no short decimal moves by less than 5e-15 of itself.
    let third = AxisValues::Linspace { start: 0.0, stop: 1.0, num: 4 }.expand()[1];
    assert!((third - 1.0 / 3.0).abs() < 5e-15 / 3.0, "{third}");
    // So a range and a list of the same points plan the same runs.
    let ids = |axis: serde_json::Value| -> Vec<sweep::id::RunId> {
        let p = plan(json!({"name": "t", "axes": {"h_d": axis}}));
        (0..p.len).map(|i| p.run(i).run_id).collect()
    };
    assert_eq!(
        ids(json!({"range": {"start": 0.004, "stop": 0.005, "step": 0.00025}})),
        ids(json!({"values": [0.004, 0.00425, 0.0045, 0.00475, 0.005]}))
    );
    let mut acc = 0.0;
    for _ in 0..10 {
        acc += 0.1;
    }
    assert_ne!(acc, r[10], "accumulating would drift: {acc}");
    let l = AxisValues::Linspace { start: 2.0, stop: 3.0, num: 5 }.expand();
    assert_eq!(l, vec![2.0, 2.25, 2.5, 2.75, 3.0]);
    let g = AxisValues::Logspace { start: 1.0, stop: 100.0, num: 3 }.expand();
    assert!((g[1] - 10.0).abs() < 1e-12 && g[0] == 1.0 && g[2] == 100.0, "{g:?}");
    assert_eq!(AxisValues::Range { start: 5.0, stop: 1.0, step: -2.0 }.expand(), vec![5.0, 3.0, 1.0]);
}

#[test]
fn cartesian_product_with_a_zipped_group() {
    let p = plan(json!({
        "name": "t",
        "axes": {
            "theta0_deg": {"values": [0, 5, 10]},
            "A": {"values": [0.3, 0.4]},
            "E": {"values": [0.1, 0.2]},
            "h_d": {"linspace": {"start": 0.004, "stop": 0.005, "num": 2}}
        },
        "zip": [["A", "E"]]
    }));
    assert_eq!(p.len, 3 * 2 * 2);
    // Last axis fastest; A and E vary together.
    let r5 = &p.run(5).params;
    assert_eq!((r5.theta0_deg, r5.mu_a, r5.mu_e, r5.h_d), (5.0, 0.3, 0.1, 0.005));
    let r11 = &p.run(11).params;
    assert_eq!((r11.theta0_deg, r11.mu_a, r11.mu_e, r11.h_d), (10.0, 0.4, 0.2, 0.005));
    // Ids are unique and stable.
    let mut ids: Vec<_> = (0..p.len).map(|i| p.run(i).run_id).collect();
    ids.sort();
    ids.dedup();
    assert_eq!(ids.len(), 12);
    let again = plan(p.spec.source.clone());
    assert_eq!(again.run(7).run_id, p.run(7).run_id);
    // Shards partition the plan.
    let mut all: Vec<usize> = (0..3).flat_map(|k| p.shard(k, 3).collect::<Vec<_>>()).collect();
    all.sort();
    assert_eq!(all, (0..12).collect::<Vec<_>>());
}

#[test]
fn base_overrides_and_spans() {
    let p = plan(json!({"base": {"h_d": 0.004, "omega": 3.0}, "span": {"cycles": 2}}));
    assert_eq!(p.len, 1);
    assert_eq!(p.run(0).params.h_d, 0.004);
    assert!((p.run(0).span.t_end - 2.0 * 2.0 * std::f64::consts::PI / 3.0).abs() < 1e-12);
}

#[test]
fn after_jump_is_part_of_the_span_and_of_the_run_ids() {
    let stop = plan(json!({"axes": {"theta0_deg": {"values": [10]}}}));
    let go_on =
        plan(json!({"axes": {"theta0_deg": {"values": [10]}}, "span": {"cycles": 1, "after_jump": "continue"}}));
    let bouncy = plan(json!({"axes": {"theta0_deg": {"values": [10]}}, "base": {"restitution": 0.5},
        "span": {"cycles": 1, "after_jump": "continue"}}));
    assert_eq!(stop.run(0).span.after_jump, wiper_core::AfterJump::Stop);
    assert_eq!(go_on.run(0).span.after_jump, wiper_core::AfterJump::Continue);
    assert_eq!(stop.run(0).span.t_end, go_on.run(0).span.t_end);
    let ids = [stop.run(0).run_id, go_on.run(0).run_id, bouncy.run(0).run_id];
    assert!(ids[0] != ids[1] && ids[1] != ids[2] && ids[0] != ids[2], "{ids:?}");
    // The study stores the span with its after_jump, and an old study's span (without) reads as stop.
    let text = serde_json::to_string(&go_on.spec.span).unwrap();
    assert_eq!(text, r#"{"cycles":1.0,"after_jump":"continue"}"#);
    let old: sweep::spec::SpanSpec = serde_json::from_str(r#"{"cycles":1.0}"#).unwrap();
    assert_eq!(old, stop.spec.span);
    assert_eq!(serde_json::to_string(&old).unwrap(), r#"{"cycles":1.0}"#);
}

#[test]
fn every_spec_error_names_its_path() {
    let cases = [
        (json!({"axes": {"h_d": {"linspace": {"start": 0.004, "stop": 0.005, "num": 0}}}}), "axes.h_d.linspace.num"),
        (json!({"axes": {"theta0": {"values": [1]}}}), "did you mean `theta0_deg`"),
        (json!({"axes": {"h_d": {"values": []}}}), "axes.h_d.values"),
        (json!({"axes": {"h_d": {"range": {"start": 0.004, "stop": 0.005, "step": 0}}}}), "axes.h_d.range.step"),
        (json!({"axes": {"h_d": {"range": {"start": 0.005, "stop": 0.004, "step": 0.001}}}}), "other sign"),
        (json!({"axes": {"theta0_deg": {"values": [0, 95]}}}), "outside the allowed range"),
        (json!({"axes": {"h_d": {"values": [0.03]}}}), "must lie in"),
        (json!({"axes": {"B": {"logspace": {"start": 0, "stop": 10, "num": 3}}}}), "not exponents"),
        (json!({"axes": {"B": {"lnspace": {"start": 1, "stop": 10, "num": 3}}}}), "not an axis kind"),
        (json!({"axes": {"A": {"values": [0.3, 0.4]}, "E": {"values": [0.1]}}, "zip": [["A", "E"]]}), "equal lengths"),
        (json!({"axes": {"A": {"values": [0.3]}}, "zip": [["A", "B"]]}), "not an axis"),
        (json!({"span": {"cycles": 0}}), "span.cycles"),
        (json!({"span": {"cycles": 1, "seconds": 2}}), "exactly one"),
        (json!({"span": {"cycles": 1e308}}), "span.cycles must be in (0, 1e6] round trips, got 1e308"),
        (json!({"span": {"seconds": 1e300}}), "span.seconds must be in (0, 1e7] s, got 1e300"),
        (
            json!({"sample": {"n": 4, "params": {"h_d": {"truncnormal": {"mean": 0.005, "sd": 1e-4, "lo": 4, "hi": 6}}}}}),
            "sample.params.h_d.truncnormal has its bounds 3.995e4 to 5.995e4 sd from the mean",
        ),
        (json!({"span": {"cycles": 1, "after_jump": "fly"}}), "span.after_jump must be \"stop\" or \"continue\""),
        (json!({"span": {"cycles": 1, "after": "stop"}}), "did you mean `after_jump`"),
        (
            json!({"base": {"restitution": 0.3}}),
            "base.restitution acts only on rigid glass (contact rigid) after a lift-off (after_jump continue); this spec's runs have contact rigid and after_jump stop: set span.after_jump to \"continue\"",
        ),
        (json!({"axes": {"restitution": {"values": [0, 0.5]}}}), "axes.restitution acts only on rigid glass"),
        (json!({"base": {"restitution": 1.5}, "span": {"cycles": 1, "after_jump": "continue"}}), "base.restitution"),
        (json!({"solver": {"rtol": 1.0}}), "rtol"),
        (json!({"solver": {"rtl": 1e-6}}), "did you mean `rtol`"),
        (json!({"base": {"k0": -1}}), "base.k0"),
        (json!({"axs": {}}), "did you mean `axes`"),
        (json!({"name": "a b"}), "name"),
        (json!({"description": "x".repeat(5000)}), "description is 5000 bytes long; at most 4096"),
        (json!({"boundary": {"min": 0, "max": 20}}), "boundary.tol"),
        (json!({"boundary": {"min": 10, "max": 5, "tol": 0.1}}), "boundary.max"),
        (
            json!({"axes": {"A": {"values": [0.3, 0.4]}, "theta0_deg": {"values": [1, 2]}}, "zip": [["A", "theta0_deg"]], "boundary": {"tol": 0.1}}),
            "boundary.axis",
        ),
        (json!({"boundary": {"tol": 0.1}}), "needs min and max"),
        (json!({"axes": {"theta0_deg": {"values": [0, 10]}}, "boundary": {"tol": 20}}), "boundary.tol"),
        (
            json!({"boundary": {"min": 0, "max": 20, "tol": 0.1, "scan_every": 0}}),
            "boundary.scan_every must be a whole number in [1, 1000000], got 0",
        ),
        (json!({"boundary": {"min": 0, "max": 20, "tol": 0.1, "scan_every": 2.5}}), "boundary.scan_every"),
        (json!({"boundary": {"min": 0, "max": 20, "tol": 0.1, "scan_every": "4"}}), "boundary.scan_every"),
        (json!({"boundary": {"min": 0, "max": 20, "tol": 0.1, "scan_every": 1e300}}), "in [1, 1000000], got 1e+300"),
        (json!({"profile": {"points": [[0, 0], [0.6, 2], [0.5, 1], [1, 0]]}}), "profile.points"),
        (json!({"profile": {"points": [[0, 0], [1, "x"]]}}), "profile.points[1]"),
        (json!({"profile": {"pts": []}}), "did you mean `points`"),
        (json!({"base": {"theta0_deg": 55}, "profile": {"points": [[0, 0], [0.5, 10], [1, 0]]}}), "profile"),
    ];
    for (spec, needle) in cases {
        let e = match Spec::from_value(spec.clone()).and_then(|s| Plan::build(s, false, &NO_STOP)) {
            Ok(_) => panic!("accepted a bad spec: {spec}"),
            Err(e) => e.to_string(),
        };
        assert!(e.contains(needle), "{spec}: error `{e}` does not mention `{needle}`");
    }
}

/// A spec without `name` is named after its file, under the same rules: a file name that is
/// not a name is refused, naming the fix.
#[test]
fn a_file_name_standing_in_for_name_follows_the_rules() {
    let t = tempfile::tempdir().unwrap();
    let good = t.path().join("my-sweep.json");
    std::fs::write(&good, r#"{"axes": {"theta0_deg": {"values": [1]}}}"#).unwrap();
    assert_eq!(Spec::load(&good).unwrap().name, "my-sweep");
    let bad = t.path().join("nn\"<&.json");
    std::fs::write(&bad, r#"{"axes": {"theta0_deg": {"values": [1]}}}"#).unwrap();
    let e = Spec::load(&bad).unwrap_err().to_string();
    assert!(e.contains("name") && e.contains("cannot stand in") && e.contains("add a `name`"), "{e}");
}

#[test]
fn a_huge_plan_is_validated_by_its_axes_not_run_by_run() {
    // 1e8 runs: each axis value is checked, and the combinations only of the axes a relation
    // ties (h_d with l0), so an invalid run deep inside is found, and named, at once.
    let axes = |l0: serde_json::Value| {
        json!({"axes": {"h_d": {"linspace": {"start": 0.002, "stop": 0.008, "num": 10000}}, "l0": l0,
                "theta0_deg": {"linspace": {"start": 0, "stop": 20, "num": 10000}}}})
    };
    let p = Plan::build(Spec::from_value(axes(json!({"values": [0.02]}))).unwrap(), true, &NO_STOP).unwrap();
    assert_eq!(p.len, 100_000_000);
    let e = Plan::build(Spec::from_value(axes(json!({"values": [0.02, 0.005]}))).unwrap(), true, &NO_STOP)
        .unwrap_err()
        .to_string();
    assert!(e.contains("invalid run 100010000 (h_d=0.005000300030003, l0=0.005, theta0_deg=0)"), "{e}");
}

#[test]
fn plans_over_the_cap_need_force() {
    let v = json!({"axes": {"theta0_deg": {"linspace": {"start": 0, "stop": 10, "num": 400}}, "h_d": {"linspace": {"start": 0.001, "stop": 0.005, "num": 400}}}});
    let e = Plan::build(Spec::from_value(v.clone()).unwrap(), false, &NO_STOP).unwrap_err().to_string();
    assert!(e.contains("--force") && e.contains("160000"), "{e}");
    assert_eq!(Plan::build(Spec::from_value(v).unwrap(), true, &NO_STOP).unwrap().len, 160_000);
}

#[test]
fn a_boundary_on_the_specs_own_grid_scans_every_line_by_default() {
    let scan_every = |b: serde_json::Value| {
        let v =
            json!({"axes": {"h_d": {"values": [0.004, 0.005]}, "theta0_deg": {"values": [0, 5, 10]}}, "boundary": b});
        Spec::from_value(v).unwrap().boundary.unwrap().scan_every
    };
    // The coarse scan is the grid `sweep run` makes: scanned, at no run more.
    assert_eq!(scan_every(json!({"tol": 0.1})), 1);
    // Its own coarse points (min, max) or an explicit value: continuation, or as given.
    assert_eq!(scan_every(json!({"tol": 0.1, "min": 0, "max": 10})), sweep::spec::SCAN_EVERY);
    assert_eq!(scan_every(json!({"tol": 0.1, "scan_every": 4})), 4);
    let v = json!({"axes": {"h_d": {"values": [0.004, 0.005]}}, "boundary": {"tol": 0.1, "min": 0, "max": 10}});
    assert_eq!(Spec::from_value(v).unwrap().boundary.unwrap().scan_every, sweep::spec::SCAN_EVERY);
}

/// Bad command-line values are told with their allowed range, as in a spec: `--jobs` of any
/// kind (a negative one too, not the parser's tip about `--`), `--cycles` and `--t-end` beyond
/// the spec's span limits.
#[test]
fn bad_arguments_get_their_range() {
    let t = tempfile::tempdir().unwrap();
    let s = write_spec(t.path(), "a", &short_spec("a", 2));
    let s = s.to_str().unwrap();
    let cases: [(&[&str], &str); 6] = [
        (&["run", s, "--jobs", "-1"], "--jobs <JOBS>': must be a whole number between 1 and 1024, got -1"),
        (&["run", s, "--jobs", "0"], "between 1 and 1024, got 0"),
        (&["plan", s, "--jobs", "two"], "between 1 and 1024, got two"),
        (&["boundary", s, "--jobs", "5000"], "between 1 and 1024, got 5000"),
        (&["simulate", "--cycles", "1e308"], "--cycles must be in (0, 1e6] round trips, got 1e308"),
        (&["simulate", "--t-end", "-2"], "--t-end must be in (0, 1e7] s, got -2.0"),
    ];
    for (args, needle) in cases {
        let r = sweep(args);
        assert_eq!(r.status.code(), Some(2), "{args:?}");
        assert!(stderr(&r).contains(needle) && !stderr(&r).contains("tip:"), "{args:?}: {}", stderr(&r));
    }
}
