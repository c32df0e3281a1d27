//! The contact a run chooses: a spec's `contact` (a law's name, or the law with the lip's
//! parameters) and `sweep simulate --contact`, its columns and the trace's penetration, the
//! refusal of parameters that do not act, and the contact in run ids and studies.

use serde_json::json;
use sweep::spec::Spec;
use wiper_core::ContactLaw;

use super::common::{grid, ok, rows, status, stderr, sweep, write_spec};

/// A tiny grid on a Kelvin-Voigt lip of 1e6 N/m, integrated by RODAS4.
fn lip_spec(name: &str) -> serde_json::Value {
    grid(
        name,
        2,
        json!({"contact": {"law": "kelvin_voigt", "stiffness": 1e6}, "solver": {"method": "rodas4"},
               "span": {"seconds": 0.05}}),
    )
}

#[test]
fn a_spec_on_a_compliant_lip_runs_and_stores_its_contact_and_penetration() {
    let t = tempfile::tempdir().unwrap();
    let s = write_spec(t.path(), "lip", &lip_spec("lip"));
    let out = t.path().join("lip");
    let o = out.to_str().unwrap();
    let plan = sweep(&["plan", s.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&plan.stdout);
    assert!(
        text.contains("contact kelvin_voigt (contact_stiffness = 1000000, contact_damping_ratio = 0.15)"),
        "{text}"
    );
    ok(&["run", s.to_str().unwrap(), "--out", o, "--quiet"]);
    let got = rows(&out.join("runs"));
    assert_eq!(got.len(), 2);
    for r in &got {
        assert_eq!((r.params.contact, r.params.contact_stiffness), (ContactLaw::KelvinVoigt, 1e6));
        assert_eq!(r.options.method, wiper_core::MethodName::Rodas4);
        assert!(r.summary.error.is_none(), "{:?}", r.summary.error);
        // About N/k: 0.2 N of preload on 1e6 N/m is 0.2 µm.
        let depth = r.summary.max_penetration.expect("a penetration on a compliant lip");
        assert!(depth > 1e-8 && depth < 1e-5, "{depth}");
    }
    // The columns as a reader sees them: `contact` categorical, `max_penetration` in metres.
    let part = sweep::dataset::parts(&out.join("runs")).unwrap().remove(0);
    let f = std::fs::File::open(out.join("runs").join(part)).unwrap();
    let b = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(f).unwrap();
    let schema = b.schema().clone();
    let contact = schema.field_with_name("contact").unwrap();
    assert!(matches!(contact.data_type(), arrow_schema::DataType::Dictionary(..)) && !contact.is_nullable());
    let depth = schema.field_with_name("max_penetration").unwrap();
    assert_eq!(depth.metadata().get("unit").map(String::as_str), Some("m"));
    assert!(schema.field_with_name("indeterminate").unwrap().is_nullable());
    let meta = sweep::parquet_io::metadata(
        &out.join("runs").join(sweep::dataset::parts(&out.join("runs")).unwrap()[0].clone()),
    )
    .unwrap();
    assert_eq!(sweep::parquet_io::metadata_value(&meta, "wiper_jump.contact").as_deref(), Some("kelvin_voigt"));
    let (code, text) = status(&out);
    assert_eq!(code, Some(0), "{text}");
    // The same grid on rigid glass is another study: refused, naming the contact.
    let rigid = write_spec(t.path(), "lip", &grid("lip", 2, json!({"span": {"seconds": 0.05}})));
    let r = sweep(&["run", rigid.to_str().unwrap(), "--out", o, "--resume", "--quiet"]);
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("contact: the dataset's runs have kelvin_voigt, this spec rigid"), "{}", stderr(&r));
}

#[test]
fn simulate_takes_the_contact_and_traces_the_penetration() {
    let t = tempfile::tempdir().unwrap();
    let trace = t.path().join("lip.parquet");
    let args = ["simulate", "--contact", "compliant", "--set", "contact_stiffness=1e6", "--method", "rodas4"];
    let o = sweep(&[&args[..], &["--t-end", "0.05", "--trace", trace.to_str().unwrap(), "--dt", "1e-3"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!((j["contact"].as_str(), j["contact_stiffness"].as_f64()), (Some("kelvin_voigt"), Some(1e6)));
    let depth = j["max_penetration"].as_f64().unwrap();
    let f = std::fs::File::open(&trace).unwrap();
    let reader = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(f).unwrap().build().unwrap();
    let (mut deepest, mut points) = (0.0f64, 0);
    for b in reader {
        let b = b.unwrap();
        let col = |n: &str| {
            b.column_by_name(n).unwrap().as_any().downcast_ref::<arrow_array::Float64Array>().unwrap().clone()
        };
        let (gap, pen) = (col("gap"), col("penetration"));
        for i in 0..b.num_rows() {
            assert_eq!(pen.value(i), (-gap.value(i)).max(0.0));
            deepest = deepest.max(pen.value(i));
            points += 1;
        }
    }
    assert!(points > 40 && deepest > 0.0 && deepest <= depth * (1.0 + 1e-9), "{deepest} against {depth}");
    // On rigid glass the column is there, all zeros, and the summary has no penetration.
    let rigid = sweep(&["simulate", "--t-end", "0.05"]);
    let j: serde_json::Value = serde_json::from_slice(&rigid.stdout).unwrap();
    assert_eq!((j["contact"].as_str(), j["max_penetration"].is_null()), (Some("rigid"), true));
    // Every law has its own id; the stiff limit acts only after a lift-off.
    let id = |args: &[&str]| {
        let o = sweep(&[&["simulate", "--t-end", "0.05"], args].concat());
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()["run_id"].clone()
    };
    let go_on = ["--after-jump", "continue"];
    let ids = [
        id(&go_on),
        id(&[&go_on[..], &["--contact", "stiff_limit"]].concat()),
        id(&[&go_on[..], &["--contact", "hunt_crossley", "--method", "rodas4"]].concat()),
    ];
    assert!(ids[0] != ids[1] && ids[1] != ids[2] && ids[0] != ids[2], "{ids:?}");
}

#[test]
fn bad_contacts_and_parameters_that_do_not_act_are_refused_naming_the_field() {
    let cases = [
        (json!({"contact": "soft"}), "contact must be one of rigid, stiff_limit, kelvin_voigt, hunt_crossley"),
        (json!({"contact": 3}), "contact must be a law's name"),
        (json!({"contact": {"stiffness": 1e6}}), "contact.law is required"),
        (json!({"contact": {"law": "glass"}}), "contact.law must be one of"),
        (json!({"contact": {"law": "kelvin_voigt", "stifness": 1e6}}), "did you mean `stiffness`"),
        (
            json!({"contact": {"law": "kelvin_voigt", "stiffness": 1e12}}),
            "contact.stiffness = 1000000000000 is outside the allowed range [100, 1e10] N/m^n of contact_stiffness",
        ),
        (
            json!({"contact": {"law": "kelvin_voigt", "stiffness": 1e6}, "base": {"contact_stiffness": 1e7}}),
            "contact.stiffness and base.contact_stiffness both set contact_stiffness",
        ),
        (
            json!({"base": {"contact_stiffness": 1e6}}),
            "base.contact_stiffness acts only on a compliant lip (contact kelvin_voigt or hunt_crossley); this spec's runs have contact rigid",
        ),
        (
            json!({"axes": {"contact_exponent": {"values": [1.5, 2]}}, "contact": "kelvin_voigt"}),
            "axes.contact_exponent acts only on a Hunt-Crossley lip",
        ),
        (json!({"contact": {"law": "hunt_crossley", "damping_ratio": 0.2}}), "contact.damping_ratio acts only on"),
        (
            json!({"contact": "kelvin_voigt", "base": {"restitution": 0.3}, "span": {"cycles": 1, "after_jump": "continue"}}),
            "base.restitution acts only on rigid glass",
        ),
        (
            json!({"sample": {"n": 4, "params": {"contact_dissipation": {"uniform": [1, 3]}}}}),
            "sample.params.contact_dissipation acts only on a Hunt-Crossley lip",
        ),
        (
            json!({"boundary": {"axis": "contact_stiffness", "min": 1e4, "max": 1e6, "tol": 1e3}}),
            "boundary.axis names `contact_stiffness`, which acts only on a compliant lip",
        ),
        (json!({"contact": "stiff_limit"}), "contact stiff_limit acts only after a lift-off"),
    ];
    for (v, needle) in cases {
        let e = Spec::from_value(v.clone()).map(|_| ()).unwrap_err().to_string();
        assert!(e.contains(needle), "{v}: {e}");
    }
    // What does act is accepted, wherever it is given.
    for v in [
        json!({"contact": "compliant", "base": {"contact_stiffness": 1e6}}),
        json!({"contact": {"law": "hunt_crossley", "exponent": 2, "dissipation": 0.5}}),
        json!({"contact": "stiff_limit", "axes": {"contact_damping_ratio": {"values": [0.1, 0.3]}}, "span": {"cycles": 1, "after_jump": "continue"}}),
        json!({"contact": "kelvin_voigt", "sample": {"n": 4, "params": {"contact_stiffness": {"lognormal": {"sigma": 0.1}}}}}),
    ] {
        let spec = Spec::from_value(v.clone()).unwrap_or_else(|e| panic!("{v}: {e}"));
        assert_ne!(spec.base.contact, ContactLaw::Rigid);
    }
    for (args, needle) in [
        (vec!["simulate", "--contact", "soft"], "[possible values: rigid, stiff_limit, kelvin_voigt, hunt_crossley]"),
        (
            vec!["simulate", "--set", "contact_stiffness=1e6"],
            "--set contact_stiffness acts only on a compliant lip (contact kelvin_voigt or hunt_crossley); this run has contact rigid and after_jump stop: leave it out, or give --contact a law it acts on",
        ),
        (vec!["simulate", "--contact", "stiff_limit"], "--contact stiff_limit acts only after a lift-off"),
        (
            vec!["simulate", "--contact", "kelvin_voigt", "--after-jump", "continue", "--set", "restitution=0.2"],
            "--set restitution acts only on rigid glass",
        ),
    ] {
        let o = sweep(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn run_ids_differ_by_contact_and_leave_out_what_does_not_act() {
    let id = |v: serde_json::Value| {
        let plan = sweep::plan::Plan::expand(Spec::from_value(v).unwrap()).unwrap();
        plan.run(0).run_id
    };
    let go_on = json!({"cycles": 1, "after_jump": "continue"});
    let ids = [
        id(json!({"span": go_on})),
        id(json!({"span": go_on, "contact": "stiff_limit"})),
        id(json!({"span": go_on, "contact": "kelvin_voigt"})),
        id(json!({"span": go_on, "contact": "hunt_crossley"})),
    ];
    let distinct: std::collections::HashSet<_> = ids.iter().collect();
    assert_eq!(distinct.len(), 4, "{ids:?}");
    // "compliant" is Kelvin-Voigt, the same runs.
    assert_eq!(id(json!({"span": go_on, "contact": "compliant"})), ids[2]);
    // A parameter that does not act on a run is no input of it: rigid glass ignores the lip.
    let mut p = wiper_core::Params::table1();
    let o = wiper_core::SolverOptions::default();
    let before = sweep::id::run_id(&p, &o, 2.5.into());
    p.contact_stiffness = 1e7;
    p.contact_exponent = 2.0;
    assert_eq!(sweep::id::run_id(&p, &o, 2.5.into()), before);
    p.contact = ContactLaw::HuntCrossley;
    assert_ne!(sweep::id::run_id(&p, &o, 2.5.into()), before);
}
