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
    // Version 14 takes in the contact, the lip's parameters and the new outputs; 12 and 13 not
    // (the digest of 13 as the build before the contact, 6bfe234, computed it).
    assert_eq!(Digest::of([&a], 13).text(), "1:1b3c8b6e4497e524");
    for change in [
        |r: &mut RunRow| r.params.contact = wiper_core::ContactLaw::KelvinVoigt,
        |r: &mut RunRow| r.params.contact_stiffness *= 2.0,
        |r: &mut RunRow| r.summary.max_penetration = Some(1e-6),
    ] {
        let mut c = sample();
        change(&mut c);
        assert_ne!(Digest::of([&a], 14).text(), Digest::of([&c], 14).text());
        assert_eq!(Digest::of([&a], 13).text(), Digest::of([&c], 13).text());
    }
}

#[test]
fn the_columns_added_are_columns_of_their_version() {
    for (name, since) in ADDED {
        let c = column(name).unwrap_or_else(|| panic!("{name} is no column"));
        assert_eq!(c.since(), *since);
        assert!(*since <= wiper_core::RESULTS_VERSION);
    }
    // Every parameter that results version 14 added is a column of 14.
    for name in crate::id::CONTACT_PARAMS {
        assert_eq!(column(name).map(Column::since), Some(14), "{name}");
    }
}

#[test]
fn the_contact_is_a_column_as_it_acts_and_rows_of_13_are_on_rigid_glass() {
    let mut r = sample();
    let contact = column("contact").unwrap();
    assert_eq!((contact.kind, contact.nullable), (Kind::Cat, false));
    assert_eq!(to_json(&r)["contact"], "rigid");
    r.params.contact = wiper_core::ContactLaw::HuntCrossley;
    r.summary.max_penetration = Some(2.5e-6);
    let j = to_json(&r);
    assert_eq!((j["contact"].as_str(), j["max_penetration"].as_f64()), (Some("hunt_crossley"), Some(2.5e-6)));
    let back = from_json(&j, wiper_core::RESULTS_VERSION).unwrap();
    assert_eq!((back.params.contact, back.summary.max_penetration), (r.params.contact, Some(2.5e-6)));
    // Stopping at the jump, the stiff limit's rules never act: the row is one on rigid glass.
    r.params.contact = wiper_core::ContactLaw::StiffLimit;
    assert_eq!(to_json(&r)["contact"], "rigid");
    r.after_jump = AfterJump::Continue;
    assert_eq!(to_json(&r)["contact"], "stiff_limit");
    // A journal line of results version 13 has none of the columns of 14.
    let mut old = to_json(&sample());
    for (k, _) in ADDED.iter().filter(|a| a.1 == 14) {
        old.as_object_mut().unwrap().remove(*k);
    }
    let row = from_json(&old, 13).unwrap();
    assert_eq!((row.params.contact, row.summary.max_penetration), (wiper_core::ContactLaw::Rigid, None));
    assert!(from_json(&old, 14).unwrap_err().contains("is missing"));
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
    assert!(["lift_offs", "max_gap", "ends_in_contact", "indeterminate"].iter().all(|c| to_json(&r)[c].is_null()));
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
        without_collision: 4,
        indeterminate: 2,
        inconsistent: 1,
    });
    let j = to_json(&r);
    assert_eq!((j["lift_offs"].as_i64(), j["after_jump"].as_str()), (Some(3), Some("continue")));
    assert_eq!(
        (j["without_collision"].as_i64(), j["indeterminate"].as_i64(), j["inconsistent"].as_i64()),
        (Some(4), Some(2), Some(1))
    );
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
