//! Stable run ids: a 64-bit FNV-1a hash of everything that determines a run's results, bit for
//! bit: every parameter, the solver options, the span (with what happens after a jump) and
//! [`wiper_core::RESULTS_VERSION`].

use std::fmt;
use std::str::FromStr;

use wiper_core::{AfterJump, OPTIONS, OptionValue, PARAMS, Params, RESULTS_VERSION, SolverOptions, Span};

/// A run's stable id: the 64-bit hash of [`run_id`], written as 16 hex digits in the `run_id`
/// column, the journals and every message. Ordered as its text is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct RunId(pub u64);

impl fmt::Display for RunId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:016x}", self.0)
    }
}

/// Only exactly 16 lowercase hex digits spell a run id (as [`fmt::Display`] writes it).
impl FromStr for RunId {
    type Err = ();
    fn from_str(s: &str) -> Result<RunId, ()> {
        let hex = s.len() == 16 && s.bytes().all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b));
        hex.then(|| u64::from_str_radix(s, 16).ok()).flatten().map(RunId).ok_or(())
    }
}

/// FNV-1a 64-bit hash, stable across platforms and versions.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf29ce484222325u64, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x100000001b3))
}

/// The bits of `v`, with −0.0 read as 0.0 (one physical value, one id).
fn bits(v: f64) -> u64 {
    if v == 0.0 { 0 } else { v.to_bits() }
}

/// The stable id of a run. `restitution` acts only after a lift-off: in the
/// paper's mode (`AfterJump::Stop`) it is no input of the run, and the id is the one without it.
pub fn run_id(p: &Params, o: &SolverOptions, span: Span) -> RunId {
    run_id_of(RESULTS_VERSION, p, o, span)
}

/// The id the run had at results version `version` (to verify the rows of older datasets).
pub fn run_id_of(version: u32, p: &Params, o: &SolverOptions, span: Span) -> RunId {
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
    for info in OPTIONS {
        let v = match info.get(o) {
            OptionValue::Method(m) => m.as_str().to_string(),
            OptionValue::Real(x) => format!("{:016x}", bits(x)),
            OptionValue::MaybeReal(x) => format!("{:?}", x.map(bits)),
            OptionValue::Count(n) => n.to_string(),
        };
        s.push_str(&format!("{}={v};", info.name));
    }
    s.push_str(&format!("t_end={:016x}", bits(t_end)));
    if continued {
        s.push_str(";after_jump=continue");
    }
    RunId(fnv1a(s.as_bytes()))
}

/// A short hash of a text, for names and keys (8 hex digits).
pub fn short_hash(s: &str) -> String {
    format!("{:08x}", fnv1a(s.as_bytes()) >> 32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_read_back_as_written_and_nothing_else_parses() {
        for id in [RunId(0), RunId(1), RunId(0x00ff_00ff_00ff_00ff), RunId(u64::MAX)] {
            assert_eq!(id.to_string().len(), 16);
            assert_eq!(id.to_string().parse(), Ok(id));
        }
        assert_eq!(RunId(0xab).to_string(), "00000000000000ab");
        for bad in ["", "bogus", "ab", "+0000000000000ab", "00000000000000ab0", "00000000000000ag", "00000000000000AB"]
        {
            assert_eq!(bad.parse::<RunId>(), Err(()), "{bad:?}");
        }
        // Text order is number order (rows sorted by id read the same either way).
        let (a, b) = (RunId(0x0f), RunId(0xf0));
        assert!(a < b && a.to_string() < b.to_string());
    }

    /// The ids of results version 12 (what verifying a dataset of that version recomputes), at
    /// the defaults and with every solver option changed.
    #[test]
    fn ids_of_version_12_are_as_recorded() {
        let (p, o) = (Params::table1(), SolverOptions::default());
        let odd = SolverOptions {
            method: wiper_core::MethodName::Dop853,
            rtol: 1e-7,
            atol: 2e-9,
            h_max: Some(1e-3),
            max_steps: 7,
            max_events: 9,
        };
        let go_on = Span { t_end: 2.5, after_jump: AfterJump::Continue };
        let got =
            [run_id_of(12, &p, &o, 2.5.into()), run_id_of(12, &p, &odd, 2.5.into()), run_id_of(12, &p, &o, go_on)];
        assert_eq!(got.map(|id| id.to_string()), ["4d3d8cd57ca07cbc", "eb25ca56b2927873", "a18d3b755efe8174"]);
    }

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
