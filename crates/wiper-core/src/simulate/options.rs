//! Solver options, kept apart from the physical parameters.

use crate::error::ParamError;

/// The Runge-Kutta pair that integrates a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum MethodName {
    /// Dormand-Prince 5(4), the pair of MATLAB's ODE45 that the paper used.
    Dp5,
    /// Tsitouras 5(4): the default, chosen by the work-precision study and the property tests
    /// (MODEL.md, "Choosing the integrator").
    #[default]
    Tsit5,
    /// Verner's efficient 6(5).
    Vern6,
    /// Dormand-Prince 8(5,3), Hairer's DOP853.
    Dop853,
    /// RODAS4, Hairer's L-stable Rosenbrock 4(3): for a stiff compliant lip.
    Rodas4,
}

impl MethodName {
    /// Every method, in the order `--help` lists them.
    pub const ALL: [MethodName; 5] =
        [MethodName::Dp5, MethodName::Tsit5, MethodName::Vern6, MethodName::Dop853, MethodName::Rodas4];

    /// Its name in specs, files and messages.
    pub fn as_str(self) -> &'static str {
        match self {
            MethodName::Dp5 => "dp5",
            MethodName::Tsit5 => "tsit5",
            MethodName::Vern6 => "vern6",
            MethodName::Dop853 => "dop853",
            MethodName::Rodas4 => "rodas4",
        }
    }

    /// The method named `s` (the inverse of [`MethodName::as_str`]).
    pub fn parse(s: &str) -> Option<MethodName> {
        MethodName::ALL.into_iter().find(|m| m.as_str() == s)
    }
}

/// What a run does when the blade lifts off the glass (N = 0).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum AfterJump {
    /// The run ends at the first lift-off, as in the paper.
    #[default]
    Stop,
    /// The run goes on: free flight, landing and chatter (MODEL.md, "After the lift-off").
    Continue,
}

impl AfterJump {
    /// Both modes.
    pub const ALL: [AfterJump; 2] = [AfterJump::Stop, AfterJump::Continue];

    /// Its name in specs, files and messages.
    pub fn as_str(self) -> &'static str {
        match self {
            AfterJump::Stop => "stop",
            AfterJump::Continue => "continue",
        }
    }

    /// The choice named `s` (the inverse of [`AfterJump::as_str`]).
    pub fn parse(s: &str) -> Option<AfterJump> {
        AfterJump::ALL.into_iter().find(|m| m.as_str() == s)
    }
}

/// The span of one run: its end, and what happens after a lift-off. A bare `f64` is a span to
/// that end in the paper's mode (`AfterJump::Stop`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Span {
    /// End of the run (s).
    pub t_end: f64,
    /// What the run does after the first lift-off.
    pub after_jump: AfterJump,
}

impl From<f64> for Span {
    fn from(t_end: f64) -> Span {
        Span { t_end, after_jump: AfterJump::Stop }
    }
}

/// Tolerances and limits of the integrator. [`OPTIONS`] lists them with their ranges and
/// meanings: specs, the result columns, run ids and messages all read them from there.
#[derive(Clone, Debug, PartialEq)]
pub struct SolverOptions {
    /// The Runge-Kutta pair.
    pub method: MethodName,
    /// Relative tolerance of the local error (default 1e-8, allowed [1e-14, 1e-2]).
    pub rtol: f64,
    /// Absolute tolerance on the angles θ, φ in rad (default 1e-9, allowed (0, 1e-2]); the rates
    /// θ̇, φ̇ use atol/T with T the time scale of Eq. 17.
    pub atol: f64,
    /// Largest step (s); `None` for period/200.
    pub h_max: Option<f64>,
    /// Largest number of accepted plus rejected steps (default 5,000,000).
    pub max_steps: u64,
    /// Largest number of events (default 1,000,000).
    pub max_events: u64,
}

impl Default for SolverOptions {
    fn default() -> Self {
        SolverOptions {
            method: MethodName::default(),
            rtol: 1e-8,
            atol: 1e-9,
            h_max: None,
            max_steps: 5_000_000,
            max_events: 1_000_000,
        }
    }
}

impl SolverOptions {
    /// Checks each option against its range ([`OPTIONS`]).
    pub fn validate(&self) -> Result<(), ParamError> {
        for info in OPTIONS {
            let v = info.get(self);
            if !(info.allowed)(v) {
                return Err(ParamError::Option { name: info.name, value: v.number(), range: info.range });
            }
        }
        Ok(())
    }
}

/// The value of one solver option.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum OptionValue {
    /// A Runge-Kutta pair.
    Method(MethodName),
    /// A number.
    Real(f64),
    /// A number, or none (a default that depends on the run).
    MaybeReal(Option<f64>),
    /// A count.
    Count(u64),
}

impl OptionValue {
    /// As a number, for messages (a method or none: NaN).
    pub fn number(self) -> f64 {
        match self {
            OptionValue::Real(x) | OptionValue::MaybeReal(Some(x)) => x,
            OptionValue::Count(n) => n as f64,
            OptionValue::Method(_) | OptionValue::MaybeReal(None) => f64::NAN,
        }
    }
}

/// One solver option as the user sees it: name, unit, allowed values, meaning.
#[derive(Clone, Copy, Debug)]
pub struct OptionInfo {
    /// Its name, in specs, result columns and messages.
    pub name: &'static str,
    /// Its unit (`1` for dimensionless, empty for a name or a count).
    pub unit: &'static str,
    /// The values it may take, as text.
    pub range: &'static str,
    /// What it means when unset (an option that may be).
    pub unset: &'static str,
    /// What it is.
    pub doc: &'static str,
    get: fn(&SolverOptions) -> OptionValue,
    set: fn(&mut SolverOptions, OptionValue) -> Option<()>,
    allowed: fn(OptionValue) -> bool,
}

impl OptionInfo {
    /// Its value in `o`.
    pub fn get(&self, o: &SolverOptions) -> OptionValue {
        (self.get)(o)
    }

    /// Its default value.
    pub fn default_value(&self) -> OptionValue {
        (self.get)(&SolverOptions::default())
    }

    /// Sets it in `o` to `v`; `None` if `v` is not of its kind (ranges are checked by
    /// [`SolverOptions::validate`]).
    pub fn set(&self, o: &mut SolverOptions, v: OptionValue) -> Option<()> {
        (self.set)(o, v)
    }

    /// The value `text` spells for it (`none` for an option that may be unset), or what it must
    /// be; ranges are [`SolverOptions::validate`]'s.
    pub fn parse(&self, text: &str) -> Result<OptionValue, String> {
        let t = text.trim();
        let number = || t.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or("must be a finite number");
        Ok(match self.default_value() {
            OptionValue::Method(_) => {
                OptionValue::Method(MethodName::parse(t).ok_or_else(|| format!("must be one of {}", self.range))?)
            }
            OptionValue::Real(_) => OptionValue::Real(number()?),
            OptionValue::MaybeReal(_) if t == "none" => OptionValue::MaybeReal(None),
            OptionValue::MaybeReal(_) => OptionValue::MaybeReal(Some(number()?)),
            OptionValue::Count(_) => OptionValue::Count(t.parse().map_err(|_| "must be a whole number ≥ 1")?),
        })
    }

    /// Its value in `o` for people: the method's name, the number with its unit, or what unset
    /// means.
    pub fn show(&self, o: &SolverOptions) -> String {
        let unit = |x: String| if matches!(self.unit, "" | "1") { x } else { format!("{x} {}", self.unit) };
        match self.get(o) {
            OptionValue::Method(m) => m.as_str().to_string(),
            OptionValue::Real(x) | OptionValue::MaybeReal(Some(x)) => unit(x.to_string()),
            OptionValue::MaybeReal(None) => self.unset.to_string(),
            OptionValue::Count(n) => n.to_string(),
        }
    }
}

/// Every solver option, in the order of run ids and result columns.
pub const OPTIONS: &[OptionInfo] = &[
    OptionInfo {
        name: "method",
        unit: "",
        range: "dp5, tsit5, vern6, dop853 or rodas4",
        unset: "",
        doc: "the integrator: the Runge-Kutta pairs dp5, tsit5, vern6, dop853, or the stiff Rosenbrock method rodas4",
        get: |o| OptionValue::Method(o.method),
        set: |o, v| {
            let OptionValue::Method(m) = v else { return None };
            o.method = m;
            Some(())
        },
        allowed: |_| true,
    },
    OptionInfo {
        name: "rtol",
        unit: "1",
        range: "[1e-14, 1e-2]",
        unset: "",
        doc: "relative tolerance of the integrator",
        get: |o| OptionValue::Real(o.rtol),
        set: |o, v| {
            let OptionValue::Real(x) = v else { return None };
            o.rtol = x;
            Some(())
        },
        allowed: |v| (1e-14..=1e-2).contains(&v.number()),
    },
    OptionInfo {
        name: "atol",
        unit: "rad",
        range: "(0, 1e-2]",
        unset: "",
        doc: "absolute tolerance on the angles (the rates use atol/T, T the time scale of Eq. 17)",
        get: |o| OptionValue::Real(o.atol),
        set: |o, v| {
            let OptionValue::Real(x) = v else { return None };
            o.atol = x;
            Some(())
        },
        allowed: |v| v.number() > 0.0 && v.number() <= 1e-2,
    },
    OptionInfo {
        name: "h_max",
        unit: "s",
        range: "(0, inf) s",
        unset: "period/200 (the default)",
        doc: "largest step of the integrator; null: period/200",
        get: |o| OptionValue::MaybeReal(o.h_max),
        set: |o, v| {
            let OptionValue::MaybeReal(x) = v else { return None };
            o.h_max = x;
            Some(())
        },
        allowed: |v| !matches!(v, OptionValue::MaybeReal(Some(h)) if !(h > 0.0 && h.is_finite())),
    },
    OptionInfo {
        name: "max_steps",
        unit: "",
        range: "[1, 2^63)",
        unset: "",
        doc: "largest number of accepted plus rejected steps of a run",
        get: |o| OptionValue::Count(o.max_steps),
        set: |o, v| {
            let OptionValue::Count(n) = v else { return None };
            o.max_steps = n;
            Some(())
        },
        allowed: |v| matches!(v, OptionValue::Count(n) if n >= 1 && i64::try_from(n).is_ok()),
    },
    OptionInfo {
        name: "max_events",
        unit: "",
        range: "[1, 2^63)",
        unset: "",
        doc: "largest number of events of a run",
        get: |o| OptionValue::Count(o.max_events),
        set: |o, v| {
            let OptionValue::Count(n) = v else { return None };
            o.max_events = n;
            Some(())
        },
        allowed: |v| matches!(v, OptionValue::Count(n) if n >= 1 && i64::try_from(n).is_ok()),
    },
];

/// Looks a solver option up by name.
pub fn option_info(name: &str) -> Option<&'static OptionInfo> {
    OPTIONS.iter().find(|o| o.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_registry_reads_and_writes_every_field_and_checks_every_range() {
        let d = SolverOptions::default();
        assert!(d.validate().is_ok());
        let mut names: Vec<&str> = OPTIONS.iter().map(|o| o.name).collect();
        names.dedup();
        assert_eq!(names, ["method", "rtol", "atol", "h_max", "max_steps", "max_events"]);
        // Each option's setter writes its own field, and only that one.
        let odd = [
            OptionValue::Method(MethodName::Dop853),
            OptionValue::Real(1e-7),
            OptionValue::Real(2e-9),
            OptionValue::MaybeReal(Some(1e-3)),
            OptionValue::Count(7),
            OptionValue::Count(9),
        ];
        let mut o = d.clone();
        for (info, v) in OPTIONS.iter().zip(odd) {
            assert_eq!(info.default_value(), info.get(&d));
            let before = o.clone();
            info.set(&mut o, v).unwrap();
            assert_eq!(info.get(&o), v, "{}", info.name);
            let changed = OPTIONS.iter().filter(|i| i.get(&o) != i.get(&before)).count();
            assert_eq!(changed, 1, "{}", info.name);
            assert!(info.set(&mut o, OptionValue::MaybeReal(None)).is_none() || info.name == "h_max");
        }
        o.h_max = Some(1e-3);
        assert_eq!(
            o,
            SolverOptions {
                method: MethodName::Dop853,
                rtol: 1e-7,
                atol: 2e-9,
                h_max: Some(1e-3),
                max_steps: 7,
                max_events: 9
            }
        );
        assert!(o.validate().is_ok());
        // The edges of every range.
        let check = |f: fn(&mut SolverOptions)| {
            let mut o = SolverOptions::default();
            f(&mut o);
            o.validate().err().map(|e| match e {
                ParamError::Option { name, .. } => name,
                e => panic!("{e}"),
            })
        };
        assert_eq!(check(|o| o.rtol = 1e-14), None);
        assert_eq!(check(|o| o.rtol = 1e-2), None);
        assert_eq!(check(|o| o.rtol = 0.99e-14), Some("rtol"));
        assert_eq!(check(|o| o.rtol = f64::NAN), Some("rtol"));
        assert_eq!(check(|o| o.atol = 1e-2), None);
        assert_eq!(check(|o| o.atol = 0.0), Some("atol"));
        assert_eq!(check(|o| o.atol = 1.01e-2), Some("atol"));
        assert_eq!(check(|o| o.h_max = Some(0.0)), Some("h_max"));
        assert_eq!(check(|o| o.h_max = Some(f64::INFINITY)), Some("h_max"));
        assert_eq!(check(|o| o.h_max = Some(1e-9)), None);
        assert_eq!(check(|o| o.max_steps = 0), Some("max_steps"));
        assert_eq!(check(|o| o.max_events = 0), Some("max_events"));
        assert_eq!(check(|o| o.max_events = 1), None);
        // Counts are stored as int64.
        assert_eq!(check(|o| o.max_steps = i64::MAX as u64), None);
        assert_eq!(check(|o| o.max_steps = i64::MAX as u64 + 1), Some("max_steps"));
        // What people read.
        let info = |n| option_info(n).unwrap();
        assert_eq!(info("h_max").show(&d), "period/200 (the default)");
        assert_eq!(info("h_max").show(&o), "0.001 s");
        assert_eq!(info("atol").show(&o), "0.000000002 rad");
        assert_eq!(info("rtol").show(&o), "0.0000001");
        assert_eq!(info("method").show(&o), "dop853");
        assert_eq!(info("max_steps").show(&o), "7");
        assert!(option_info("dt").is_none());
        // Parsed from text as the CLI's `--solver NAME=VALUE` gives it.
        assert_eq!(info("h_max").parse("none"), Ok(OptionValue::MaybeReal(None)));
        assert_eq!(info("h_max").parse(" 1e-4"), Ok(OptionValue::MaybeReal(Some(1e-4))));
        assert_eq!(info("max_steps").parse("100"), Ok(OptionValue::Count(100)));
        assert_eq!(info("method").parse("vern6"), Ok(OptionValue::Method(MethodName::Vern6)));
        assert!(info("method").parse("rk4").unwrap_err().contains("dp5, tsit5"));
        assert!(info("rtol").parse("inf").is_err() && info("max_steps").parse("-1").is_err());
    }
}
