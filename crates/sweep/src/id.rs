//! Stable run ids: a 64-bit FNV-1a hash of everything that determines a run's results, bit for
//! bit: every parameter, the solver options, the span (with what happens after a jump) and
//! [`wiper_core::RESULTS_VERSION`].

use wiper_core::{AfterJump, PARAMS, Params, RESULTS_VERSION, SolverOptions, Span};

/// FNV-1a 64-bit hash, stable across platforms and versions.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf29ce484222325u64, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x100000001b3))
}

/// The bits of `v`, with −0.0 read as 0.0 (one physical value, one id).
fn bits(v: f64) -> u64 {
    if v == 0.0 { 0 } else { v.to_bits() }
}

/// The stable id of a run, as 16 hex digits. `restitution` acts only after a lift-off: in the
/// paper's mode (`AfterJump::Stop`) it is no input of the run, and the id is the one without it.
pub fn run_id(p: &Params, o: &SolverOptions, span: Span) -> String {
    run_id_of(RESULTS_VERSION, p, o, span)
}

/// The id the run had at results version `version` (to verify the rows of older datasets).
pub fn run_id_of(version: u32, p: &Params, o: &SolverOptions, span: Span) -> String {
    let continued = span.after_jump == AfterJump::Continue;
    let t_end = span.t_end;
    let mut s = format!("results={version};");
    for info in PARAMS.iter().filter(|i| continued || i.name != "restitution") {
        s.push_str(&format!("{}={:016x};", info.name, bits(info.get(p))));
    }
    // The attack-angle table, when there is one (ids without one are unchanged by it).
    for (x, d) in p.profile.points() {
        s.push_str(&format!("profile={:016x},{:016x};", bits(*x), bits(*d)));
    }
    s.push_str(&format!("method={};", o.method.as_str()));
    s.push_str(&format!(
        "rtol={:016x};atol={:016x};h_max={:?};max_steps={};max_events={};t_end={:016x}",
        bits(o.rtol),
        bits(o.atol),
        o.h_max.map(bits),
        o.max_steps,
        o.max_events,
        bits(t_end)
    ));
    if continued {
        s.push_str(";after_jump=continue");
    }
    format!("{:016x}", fnv1a(s.as_bytes()))
}

/// A short hash of a text, for names and keys (8 hex digits).
pub fn short_hash(s: &str) -> String {
    format!("{:08x}", fnv1a(s.as_bytes()) >> 32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn negative_zero_is_zero_and_every_input_counts() {
        let (mut a, o) = (Params::table1(), SolverOptions::default());
        let mut b = a.clone();
        a.theta0_deg = 0.0;
        b.theta0_deg = -0.0;
        assert_eq!(run_id(&a, &o, 2.5.into()), run_id(&b, &o, 2.5.into()));
        b.theta0_deg = 1e-300;
        assert_ne!(run_id(&a, &o, 2.5.into()), run_id(&b, &o, 2.5.into()));
        assert_ne!(run_id(&a, &o, 2.5.into()), run_id(&a, &o, 2.5000000000000004.into()));
        let mut shaped = a.clone();
        shaped.profile = wiper_core::Profile::new(&[(0.0, 0.0), (0.5, 1.0), (1.0, 0.0)]).unwrap();
        let mut other_shape = a.clone();
        other_shape.profile = wiper_core::Profile::new(&[(0.0, 0.0), (0.5, 1.0 + 1e-15), (1.0, 0.0)]).unwrap();
        assert_ne!(run_id(&a, &o, 2.5.into()), run_id(&shaped, &o, 2.5.into()));
        assert_ne!(run_id(&shaped, &o, 2.5.into()), run_id(&other_shape, &o, 2.5.into()));
        let tight = SolverOptions { rtol: o.rtol * 0.1, ..o.clone() };
        assert_ne!(run_id(&a, &o, 2.5.into()), run_id(&a, &tight, 2.5.into()));
        for m in wiper_core::MethodName::ALL.into_iter().filter(|&m| m != o.method) {
            let other = SolverOptions { method: m, ..o.clone() };
            assert_ne!(run_id(&a, &o, 2.5.into()), run_id(&a, &other, 2.5.into()), "{m:?}");
        }
        // After a jump: continuing is another run, and only then does restitution count.
        let go_on = Span { t_end: 2.5, after_jump: AfterJump::Continue };
        let mut bouncy = a.clone();
        bouncy.restitution = 0.5;
        assert_ne!(run_id(&a, &o, 2.5.into()), run_id(&a, &o, go_on));
        assert_eq!(run_id(&a, &o, 2.5.into()), run_id(&bouncy, &o, 2.5.into()));
        assert_ne!(run_id(&a, &o, go_on), run_id(&bouncy, &o, go_on));
    }
}
