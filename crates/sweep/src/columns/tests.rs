//! The schema's round trips, checksum, derived and flight columns.

use wiper_core::{AfterJump, ErrorKind, FlightSummary, SolverOptions, Status};

use super::*;
use crate::id::RunId;

fn sample() -> RunRow {
    let mut r = RunRow::blank();
    r.run_id = RunId(0x00ff_00ff_00ff_00ff);
    r.index = 7;
    r.params.theta0_deg = 10.0;
    r.params.profile = wiper_core::Profile::new(&[(0.0, 0.0), (0.3, 0.1 + 0.2), (1.0, -2.5e-7)]).unwrap();
    r.summary.status = Status::Failed;
    r.summary.error = Some("μ".into());
    r.summary.error_kind = Some(ErrorKind::Chattering);
    r.summary.t_jump = Some(1.25);
    r.summary.y_jump = Some(0.07);
    r.summary.dir_jump = Some(-1);
    r.summary.n_min = f64::NAN;
    r.summary.max_stick_drift = f64::INFINITY;
    r.summary.rhs_evals = 12345;
    r
}

#[test]
fn the_row_checksum_is_the_one_parts_of_every_version_carry() {
    // Parts store this digest; a column added to it would make every earlier part fail
    // verification (it did, until `origin` was left out).
    assert_eq!(Digest::of([&sample()], 12).text(), "1:20dd470e5071e9a4");
    // Version 13 takes in the solver options it added as columns.
    let (a, mut b) = (sample(), sample());
    b.options.max_events += 1;
    assert_ne!(Digest::of([&a], 13).text(), Digest::of([&b], 13).text());
    assert_eq!(Digest::of([&a], 12).text(), Digest::of([&b], 12).text());
}

#[test]
fn origin_tells_plan_runs_from_the_runs_a_search_added() {
    let mut r = sample();
    let origin = column("origin").unwrap();
    assert_eq!(origin.value(&r).str(), Some("plan"));
    r.index = SEARCH_INDEX + 3;
    assert_eq!(origin.value(&r).str(), Some("search"));
    assert!(origin.derived() && origin.set(&mut r, &Value::Str(Some("plan".into()))).is_some());
    assert_eq!(r.index, SEARCH_INDEX + 3, "derived: setting it changes nothing");
}

#[test]
fn flight_columns_round_trip_and_are_null_when_stopped() {
    let mut r = sample();
    assert!(["lift_offs", "max_gap", "ends_in_contact"].iter().all(|c| to_json(&r)[c].is_null()));
    r.after_jump = AfterJump::Continue;
    r.summary.flight = Some(FlightSummary {
        lift_offs: 3,
        bounces: 1,
        airborne_time: 0.01,
        airborne_fraction: 0.004,
        max_gap: 1e-4,
        max_landing_speed: Some(0.15),
        t_last_landing: None,
        chatter_rate: Some(58.0),
        ends_in_contact: Some(false),
    });
    let j = to_json(&r);
    assert_eq!((j["lift_offs"].as_i64(), j["after_jump"].as_str()), (Some(3), Some("continue")));
    assert!(j["t_last_landing"].is_null());
    assert_eq!(from_json(&j, wiper_core::RESULTS_VERSION).unwrap().summary.flight, r.summary.flight);
}

#[test]
fn every_column_round_trips_through_json() {
    let r = sample();
    let back = from_json(&to_json(&r), wiper_core::RESULTS_VERSION).unwrap();
    // NaN != NaN in the typed row: compare the rows with their NaN fields zeroed, and the
    // JSON forms (NaN as "NaN") as they are.
    assert!(back.summary.n_min.is_nan() && back.summary.max_stick_drift == f64::INFINITY);
    assert_eq!(to_json(&back), to_json(&r));
    let zero = |mut x: RunRow| {
        for v in [&mut x.summary.n_min, &mut x.summary.n_max, &mut x.summary.n_initial] {
            if v.is_nan() {
                *v = 0.0;
            }
        }
        x
    };
    assert_eq!(zero(back), zero(r));
}

#[test]
fn a_row_that_does_not_fit_names_the_column() {
    let mut j = to_json(&sample());
    j["status"] = serde_json::json!("exploded");
    assert!(from_json(&j, wiper_core::RESULTS_VERSION).unwrap_err().contains("status"));
    let mut j = to_json(&sample());
    j.as_object_mut().unwrap().remove("k0");
    assert!(from_json(&j, wiper_core::RESULTS_VERSION).unwrap_err().contains("k0"));
    let mut j = to_json(&sample());
    j["t_end"] = serde_json::Value::Null;
    assert!(from_json(&j, wiper_core::RESULTS_VERSION).unwrap_err().contains("t_end"));
    let mut j = to_json(&sample());
    j["rhs_evals"] = serde_json::json!("many");
    assert!(from_json(&j, wiper_core::RESULTS_VERSION).unwrap_err().contains("rhs_evals"));
    // A journal of a dataset of version 12 has no h_max, max_steps, max_events.
    let mut old = to_json(&sample());
    for k in ["h_max", "max_steps", "max_events", "origin"] {
        old.as_object_mut().unwrap().remove(k);
    }
    assert_eq!(from_json(&old, 12).unwrap().options, SolverOptions::default());
    assert!(from_json(&old, 13).unwrap_err().contains("h_max is missing"));
}

#[test]
fn column_names_are_unique() {
    let mut n: Vec<_> = columns().iter().map(|c| c.name).collect();
    n.sort();
    let len = n.len();
    n.dedup();
    assert_eq!(n.len(), len);
}
