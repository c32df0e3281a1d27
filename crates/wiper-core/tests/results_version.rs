//! `RESULTS_VERSION` is part of every run id, and a dataset refuses runs of another version, so
//! it must change whenever any result changes. This fingerprint of a few runs' summaries, bit
//! for bit, fails until it is bumped (and the fingerprint updated with it). It is exact on one
//! platform (x86_64 Linux; sin and cos come from the `libm` crate, exp and powf from glibc);
//! another platform's exp may need its own fingerprint.

use wiper_core::{AfterJump, Params, RESULTS_VERSION, SolverOptions, Span, simulate};

/// (version, fingerprint) as last recorded.
const RECORDED: (u32, u64) = (14, 0x6001b99c83636456);

fn fingerprint() -> u64 {
    let mut text = String::new();
    let (stop, go_on) = (AfterJump::Stop, AfterJump::Continue);
    for (theta0, h_d, cycles, after_jump) in
        [(5.0, 0.005, 1.0, stop), (10.0, 0.005, 1.0, stop), (2.0, 0.0025, 0.5, stop), (10.0, 0.005, 1.0, go_on)]
    {
        let mut p = Params::table1();
        p.theta0_deg = theta0;
        p.h_d = h_d;
        let span = Span { t_end: cycles * p.period(), after_jump };
        let s = simulate(&p, &SolverOptions::default(), span, None).unwrap().summary;
        // Debug prints every float in its shortest exact form: equal text, equal bits.
        text.push_str(&format!("{s:?}\n"));
    }
    text.bytes().fold(0xcbf29ce484222325u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x100000001b3))
}

#[test]
fn the_results_version_changes_with_the_results() {
    let f = fingerprint();
    assert!(
        RECORDED == (RESULTS_VERSION, f),
        "results fingerprint {f:#018x} at RESULTS_VERSION {RESULTS_VERSION}, recorded {RECORDED:?}. If results changed, bump RESULTS_VERSION (lib.rs) and set RECORDED = ({}, {f:#018x}); if only the version changed, set RECORDED = ({RESULTS_VERSION}, {f:#018x})",
        RESULTS_VERSION + 1
    );
}
