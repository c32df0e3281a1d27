//! Stable run ids: a 64-bit FNV-1a hash of everything that determines a run's results, bit for
//! bit: every parameter that acts on it, its contact, the solver options, the span (with what
//! happens after a jump) and [`wiper_core::RESULTS_VERSION`].

use std::fmt;
use std::str::FromStr;

use wiper_core::{
    AfterJump, ContactLaw, OPTIONS, OptionValue, PARAMS, ParamInfo, Params, RESULTS_VERSION, SolverOptions, Span,
};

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

/// The stable id of a run: of the parameters that are its inputs ([`Params::acts`]: a rigid
/// glass's run has no lip, one that stops at the jump no restitution) and of its contact.
pub fn run_id(p: &Params, o: &SolverOptions, span: Span) -> RunId {
    run_id_of(RESULTS_VERSION, p, o, span)
}

/// The parameters that results version 14 added (the compliant lip's): runs of earlier versions
/// have none of them.
pub const CONTACT_PARAMS: [&str; 4] =
    ["contact_stiffness", "contact_damping_ratio", "contact_exponent", "contact_dissipation"];

/// The parameters that existed at results version `version`.
pub fn params_of(version: u32) -> impl Iterator<Item = &'static ParamInfo> {
    PARAMS.iter().filter(move |i| version >= 14 || !CONTACT_PARAMS.contains(&i.name))
}

/// The id the run had at results version `version` (to verify the rows of older datasets).
/// From version 14 it hashes the parameters that act on the run and, off rigid glass, the
/// contact as it acts; up to 13 every parameter of the time, `restitution` only where the run
/// continued after a jump.
pub fn run_id_of(version: u32, p: &Params, o: &SolverOptions, span: Span) -> RunId {
    let continued = span.after_jump == AfterJump::Continue;
    let t_end = span.t_end;
    let mut s = format!("results={version};");
    let acts =
        |i: &ParamInfo| if version >= 14 { p.acts(i.name, continued) } else { continued || i.name != "restitution" };
    for info in params_of(version).filter(|i| acts(i)) {
        s.push_str(&format!("{}={:016x};", info.name, bits(info.get(p))));
    }
    let law = p.acting_contact(continued);
    if version >= 14 && law != ContactLaw::Rigid {
        s.push_str(&format!("contact={};", law.as_str()));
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

    /// The ids of results version 13, computed by the build before the compliant lip (6bfe234):
    /// the parameters of the time only, whatever the contact.
    #[test]
    fn ids_of_version_13_are_as_recorded() {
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
        let mut bouncy = p.clone();
        bouncy.restitution = 0.5;
        let got = [
            run_id_of(13, &p, &o, 2.5.into()),
            run_id_of(13, &p, &odd, 2.5.into()),
            run_id_of(13, &p, &o, go_on),
            run_id_of(13, &bouncy, &o, go_on),
        ];
        let want = ["70f3cb8c75126fc5", "e0771a8ad59e3236", "e453e7cdf6d5f3db", "89d24e970e833ae3"];
        assert_eq!(got.map(|id| id.to_string()), want);
        // The lip's parameters did not exist: they change no id of version 13.
        let mut lip = p.clone();
        lip.contact_stiffness *= 2.0;
        assert_eq!(run_id_of(13, &lip, &o, 2.5.into()), got[0]);
    }

    /// Every input of a run, for each contact and span, changes its id; a parameter that does
    /// not act on it changes nothing; and the contacts are other runs where they act otherwise.
    #[test]
    fn every_acting_parameter_counts_for_each_contact_and_no_other() {
        let o = SolverOptions::default();
        for continued in [false, true] {
            let span = Span { t_end: 2.5, after_jump: if continued { AfterJump::Continue } else { AfterJump::Stop } };
            let mut ids = Vec::new();
            for law in ContactLaw::ALL {
                let mut p = Params::table1();
                p.contact = law;
                let id = run_id(&p, &o, span);
                for info in PARAMS {
                    let mut q = p.clone();
                    let d = info.default;
                    let v = if d == 0.0 { 0.5 } else { d * 1.001 };
                    let v = if info.range.contains(v) { v } else { d * 0.999 };
                    q.set(info.name, v).unwrap();
                    let changed = run_id(&q, &o, span) != id;
                    assert_eq!(
                        changed,
                        p.acts(info.name, continued),
                        "{} on {law:?}, continued {continued}",
                        info.name
                    );
                }
                ids.push(id);
            }
            let distinct: std::collections::HashSet<_> = ids.iter().collect();
            // Stopping at the jump, the stiff limit's rules never act: it is a run on rigid glass.
            assert_eq!((distinct.len(), ids[0] == ids[1]), if continued { (4, false) } else { (3, true) });
        }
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
