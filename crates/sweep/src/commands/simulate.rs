//! `sweep simulate`: one run from the static equilibrium; its summary as JSON, its trace to a
//! Parquet file or into record batches.

use std::path::PathBuf;
use std::sync::Arc;

use wiper_core::{AfterJump, ContactLaw, MethodName, PARAMS, Params, SolverOptions};

use super::output::pretty;
use crate::columns::{RunRow, to_json};
use crate::error::SweepError;

/// What `sweep simulate` runs: parameter overrides, the span, the trace, the solver; the
/// command line's flags (their help is these comments) and the Python package's arguments.
#[derive(Clone, Debug, PartialEq, clap::Args)]
pub struct Simulate {
    /// Override a parameter (see `sweep params`), e.g. --set theta0_deg=10. Repeatable.
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// A tabulated shape of the attack angle along the stroke, as a spec's `profile`, e.g.
    /// '{"points": [[0, 0], [0.5, 3], [1, 0]]}' (s = y/(2a), Δθ0 in degrees).
    #[arg(long, value_name = "JSON")]
    pub profile: Option<String>,
    /// End of the span in seconds (default: one round trip, 2π/ω).
    #[arg(long, conflicts_with = "cycles", allow_negative_numbers = true)]
    pub t_end: Option<f64>,
    /// Span in holder round trips.
    #[arg(long, allow_negative_numbers = true)]
    pub cycles: Option<f64>,
    /// What happens when the blade lifts off: stop (the paper's mode) or continue (free
    /// flight, landing and chatter, with the parameter `restitution` on rigid glass).
    #[arg(long, default_value = "stop", value_parser = parse_after_jump)]
    pub after_jump: AfterJump,
    /// The contact of tip and glass: rigid (the paper's rigid glass), stiff_limit (rigid glass
    /// whose impacts follow the stiff limit of a lip; with --after-jump continue), kelvin_voigt
    /// (or compliant) or hunt_crossley (a compliant lip, set by --set contact_stiffness=... and
    /// the other contact_* parameters; a stiff one wants --method rodas4).
    #[arg(long, value_name = "LAW", default_value = "rigid", value_parser = contact_parser())]
    pub contact: ContactLaw,
    /// Write the trace (every --dt and every event) to this Parquet file.
    #[arg(long, value_name = "FILE.parquet")]
    pub trace: Option<PathBuf>,
    /// Sampling interval of the trace in seconds.
    #[arg(long, default_value_t = 1e-3)]
    pub dt: f64,
    /// Relative tolerance of the integrator.
    #[arg(long, default_value = "1e-8")]
    pub rtol: f64,
    /// Absolute tolerance on the angles (rad); the rates use atol/T.
    #[arg(long, default_value = "1e-9")]
    pub atol: f64,
    /// The integrator: the Runge-Kutta pairs dp5, tsit5, vern6, dop853, or the stiff
    /// Rosenbrock method rodas4 (for a stiff compliant lip).
    #[arg(long, default_value = SolverOptions::default().method.as_str(), value_parser = parse_method)]
    pub method: MethodName,
    /// Any solver option of a spec's `solver` section, e.g. --solver h_max=1e-4 (`none`: the
    /// default period/200), --solver max_steps=100000; over --method, --rtol, --atol. Repeatable.
    #[arg(long = "solver", value_name = "NAME=VALUE")]
    pub solver: Vec<String>,
}

impl Default for Simulate {
    /// The command line's defaults: Table 1, one round trip in the paper's mode, no trace, the
    /// solver's defaults.
    fn default() -> Simulate {
        let o = SolverOptions::default();
        Simulate {
            set: Vec::new(),
            profile: None,
            t_end: None,
            cycles: None,
            after_jump: AfterJump::Stop,
            contact: ContactLaw::Rigid,
            trace: None,
            dt: 1e-3,
            rtol: o.rtol,
            atol: o.atol,
            method: o.method,
            solver: Vec::new(),
        }
    }
}

fn parse_after_jump(s: &str) -> Result<AfterJump, String> {
    AfterJump::parse(s).ok_or_else(|| "not a choice; one of stop, continue".to_string())
}

/// The contact laws by name (`compliant` is Kelvin-Voigt), each listed in --help and in the
/// error for any other name.
fn contact_parser() -> impl clap::builder::TypedValueParser<Value = ContactLaw> {
    use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
    let names = ContactLaw::ALL.into_iter().map(|l| match l {
        ContactLaw::KelvinVoigt => PossibleValue::new(l.as_str()).alias("compliant"),
        _ => PossibleValue::new(l.as_str()),
    });
    PossibleValuesParser::new(names).map(|s| ContactLaw::parse(&s).expect("a listed law"))
}

fn parse_method(s: &str) -> Result<MethodName, String> {
    let names: Vec<&str> = MethodName::ALL.iter().map(|m| m.as_str()).collect();
    MethodName::parse(s).ok_or_else(|| format!("not a method; one of {}", names.join(", ")))
}

/// Span of `simulate`: seconds, round trips, or one round trip.
pub fn span(p: &Params, t_end: Option<f64>, cycles: Option<f64>) -> Result<f64, SweepError> {
    use crate::spec::{MAX_CYCLES, MAX_SECONDS};
    let within = |name: &str, v: f64, max: f64, unit: &str| {
        if v > 0.0 && v <= max {
            Ok(v)
        } else {
            Err(SweepError::Usage(format!("{name} must be in (0, {max:e}] {unit}, got {v:?}")))
        }
    };
    Ok(match (t_end, cycles) {
        (Some(t), _) => within("--t-end", t, MAX_SECONDS, "s")?,
        (None, Some(c)) => within("--cycles", c, MAX_CYCLES, "round trips")? * p.period(),
        (None, None) => p.period(),
    })
}

/// `base` with the solver options `NAME=VALUE` set ([`wiper_core::OPTIONS`]), each checked.
pub fn solver_options(base: SolverOptions, sets: &[String]) -> Result<SolverOptions, SweepError> {
    let mut o = base;
    for s in sets {
        let names: Vec<&str> = wiper_core::OPTIONS.iter().map(|o| o.name).collect();
        let usage = |why: String| SweepError::Usage(format!("--solver {s}: {why}"));
        let (name, value) = s.split_once('=').ok_or_else(|| usage("expected NAME=VALUE".into()))?;
        let info = wiper_core::option_info(name.trim())
            .ok_or_else(|| usage(format!("no solver option `{name}` (one of {})", names.join(", "))))?;
        let v = info.parse(value).map_err(|why| usage(format!("{why}, got {value:?}")))?;
        info.set(&mut o, v).expect("a value of the option's kind");
    }
    o.validate()?;
    Ok(o)
}

/// The contact can be run with the span, and every parameter `--set` away from its default
/// acts on the run (as a spec's are checked: [`crate::spec::inert`]).
fn check_acting(p: &Params, continued: bool) -> Result<(), SweepError> {
    use crate::spec::{Front, contact_inert, inert};
    if let Some(why) = contact_inert(p, continued, Front::Cli) {
        return Err(SweepError::Usage(format!("--contact {why}")));
    }
    let table1 = Params::table1();
    for info in PARAMS.iter().filter(|i| i.get(p) != i.get(&table1)) {
        if let Some(why) = inert(p, info.name, continued, Front::Cli) {
            return Err(SweepError::Usage(format!("--set {} {why}", info.name)));
        }
    }
    Ok(())
}

/// `sweep simulate`: one run; the summary as pretty JSON, and the trace if asked.
pub fn simulate(a: &Simulate) -> Result<String, SweepError> {
    Ok(simulate_into(a, false)?.0)
}

/// A trace in memory: its schema (with the run's summary in the metadata) and record batches.
pub type TraceTable = (Arc<arrow_schema::Schema>, Vec<arrow_array::RecordBatch>);

/// [`simulate`] with the trace as Arrow record batches in memory (`a.trace` is not used).
pub fn simulate_traced(a: &Simulate) -> Result<(String, TraceTable), SweepError> {
    let (json, table) = simulate_into(a, true)?;
    Ok((json, table.expect("traced in memory")))
}

fn simulate_into(a: &Simulate, memory: bool) -> Result<(String, Option<TraceTable>), SweepError> {
    let Simulate { set: sets, profile, t_end, cycles, after_jump, contact, trace, dt, rtol, atol, method, solver } = a;
    let (t_end, cycles, after_jump, dt) = (*t_end, *cycles, *after_jump, *dt);
    let opts = solver_options(
        SolverOptions { method: *method, rtol: *rtol, atol: *atol, ..SolverOptions::default() },
        solver,
    )?;
    let trace = if memory { None } else { trace.as_deref() };
    let mut p = Params::table1();
    p.contact = *contact;
    crate::overrides::apply(&mut p, sets)?;
    if let Some(text) = profile {
        let v: serde_json::Value = serde_json::from_str(text).map_err(|e| {
            SweepError::Usage(format!("--profile must be JSON like '{{\"points\": [[0, 0], [1, 5]]}}': {e}"))
        })?;
        p.profile = crate::spec::parse_profile(&v, "--profile")?;
    }
    p.validate()?;
    check_acting(&p, after_jump == AfterJump::Continue)?;
    if let Some(path) = trace {
        crate::trace::output_path(path)?;
    }
    let t_end = span(&p, t_end, cycles)?;
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(SweepError::Usage(format!("--dt must be a positive number, got {dt}")));
    }
    let span = wiper_core::Span { t_end, after_jump };
    // The trace streams to disk as the run makes it (memory stays flat), or into record
    // batches, within a size limit.
    if memory || trace.is_some() {
        crate::trace::check_size(t_end, dt)?;
    }
    let lip = p.contact.is_compliant();
    let mut writer = trace.map(|path| crate::trace::TraceWriter::create(path, lip)).transpose()?;
    let mut batches = memory.then(|| crate::trace::TraceBatches::new(lip));
    let run = match (&mut writer, &mut batches) {
        (Some(w), _) => wiper_core::simulate_streamed(&p, &opts, span, dt, &mut |point| w.push(point))?,
        (_, Some(b)) => wiper_core::simulate_streamed(&p, &opts, span, dt, &mut |point| b.push(point))?,
        _ => wiper_core::simulate(&p, &opts, span, None)?,
    };
    let row = RunRow {
        run_id: crate::id::run_id(&p, &opts, span),
        index: 0,
        params: p,
        options: opts,
        after_jump,
        summary: run.summary,
        seconds: None,
    };
    let json = to_json(&row);
    if let Some(w) = writer {
        w.finish(json.to_string())?;
    }
    let table = batches.map(|b| b.finish(json.to_string())).transpose()?;
    Ok((pretty(&json), table))
}
