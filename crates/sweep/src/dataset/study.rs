//! What a dataset knows of its study (`_study.json`): what every run in it shares (results
//! version, span, solver options, contact, the parameters that no plan varies) and the plans
//! run into it (each spec with its shard count), from which `sweep status` knows what to expect.
//!
//! A request whose runs would differ from the stored ones in anything but the values of swept
//! parameters is refused, naming each difference. Extending a study stays possible: more axis
//! values, a new swept parameter (the stored runs hold its old value), a boundary search.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};
use wiper_core::{AfterJump, ContactLaw, MethodName, OPTIONS, PARAMS, SolverOptions};

use super::lock::WriterCommand;
use super::names;
use crate::error::SweepError;
use crate::parquet_io::sync_dir;
use crate::spec::{SpanSpec, Spec};

/// The solver options as stored.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolverRecord {
    #[serde(default = "dp5")]
    pub method: String,
    pub rtol: f64,
    pub atol: f64,
    pub h_max: Option<f64>,
    pub max_steps: u64,
    pub max_events: u64,
}

fn dp5() -> String {
    "dp5".into()
}

impl From<&SolverOptions> for SolverRecord {
    fn from(o: &SolverOptions) -> Self {
        SolverRecord {
            method: o.method.as_str().into(),
            rtol: o.rtol,
            atol: o.atol,
            h_max: o.h_max,
            max_steps: o.max_steps,
            max_events: o.max_events,
        }
    }
}

impl SolverRecord {
    /// The options it records; `None` for a method this build does not know.
    pub fn options(&self) -> Option<SolverOptions> {
        Some(SolverOptions {
            method: MethodName::parse(&self.method)?,
            rtol: self.rtol,
            atol: self.atol,
            h_max: self.h_max,
            max_steps: self.max_steps,
            max_events: self.max_events,
        })
    }
}

/// One plan run into the dataset.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanRecord {
    /// `run` (a grid: its runs are expected) or `boundary` (a search: its runs are found as it goes).
    pub command: WriterCommand,
    pub name: String,
    pub spec_hash: String,
    /// The shard count it was last run with (1: unsharded).
    pub shards: usize,
    /// The spec as given.
    pub spec: serde_json::Value,
}

/// The study of a dataset. A key it does not know is refused (a damaged study file: a
/// changed letter in a key name is damage, not an extension).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Study {
    pub format: u32,
    pub results_version: u32,
    pub span: SpanSpec,
    pub solver: SolverRecord,
    /// Parameters held at one value by every plan, with that value.
    pub fixed: BTreeMap<String, f64>,
    /// The attack angle's tabulated shape, `[[s, Δθ0], ...]` (empty: none), which every run
    /// shares.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub profile: Vec<(f64, f64)>,
    /// The contact every run has, as it acts (from results version 14; rigid glass before, and
    /// not written when rigid).
    #[serde(default, skip_serializing_if = "is_rigid", with = "contact_text")]
    pub contact: ContactLaw,
    /// Whether every part carries a seal of its bytes ([`super::seal`]): a dataset begun by a
    /// build that seals its parts refuses an unsealed one; an older dataset's unsealed parts are
    /// verified by their row checksum alone.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub sealed: bool,
    pub plans: Vec<PlanRecord>,
}

fn is_rigid(c: &ContactLaw) -> bool {
    *c == ContactLaw::Rigid
}

/// The contact as its name in JSON.
mod contact_text {
    use wiper_core::ContactLaw;
    pub fn serialize<S: serde::Serializer>(c: &ContactLaw, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(c.as_str())
    }
    pub fn deserialize<'de, D: serde::Deserializer<'de>>(d: D) -> Result<ContactLaw, D::Error> {
        let s = <String as serde::Deserialize>::deserialize(d)?;
        ContactLaw::parse(&s).ok_or_else(|| serde::de::Error::custom(format!("contact `{s}` is not a contact law")))
    }
}

/// The format of `_study.json`: 2 since computed axis values are exact decimals
/// ([`crate::spec::AxisValues::expand`]); the plans of a format-1 study keep their old values.
pub const FORMAT: u32 = 2;

/// Whether a stored spec has an axis whose values are computed (`range`, `linspace`, `logspace`).
fn computes_values(spec: &serde_json::Value) -> bool {
    spec.get("axes").and_then(|a| a.as_object()).is_some_and(|axes| axes.values().any(|a| a.get("values").is_none()))
}

/// The hash of a spec's text, naming it in plans and writer locks.
pub fn spec_hash(spec: &Spec) -> String {
    crate::id::short_hash(&spec.source.to_string())
}

impl Study {
    /// The fingerprint of what every run of the study shares and no extension changes (results
    /// version, span, solver options, attack-angle table and, from version 14, contact), carried
    /// by each of its parts ([`crate::parquet_io::STUDY_KEY`]) so that every command refuses a
    /// part of another study.
    pub fn fingerprint(&self) -> String {
        let mut shared = serde_json::json!([self.results_version, self.span, self.solver, self.profile]);
        if self.results_version >= 14 {
            shared.as_array_mut().expect("a list").push(self.contact.as_str().into());
        }
        format!("{:016x}", crate::id::fnv1a(shared.to_string().as_bytes()))
    }

    /// The study of running `spec` with `command` in `shards` shards; `searched` is the
    /// parameter a boundary search varies besides the spec's axes.
    pub fn of(spec: &Spec, command: WriterCommand, shards: usize, searched: Option<&str>) -> Study {
        let sampled = |n: &str| spec.sample.as_ref().is_some_and(|d| d.params.iter().any(|(p, _)| *p == n));
        let swept = |n: &str| spec.axes.iter().any(|a| a.name == n) || searched == Some(n) || sampled(n);
        let fixed = PARAMS.iter().filter(|p| !swept(p.name)).map(|p| (p.name.to_string(), p.get(&spec.base))).collect();
        Study {
            format: FORMAT,
            results_version: wiper_core::RESULTS_VERSION,
            span: spec.span,
            solver: SolverRecord::from(&spec.solver),
            fixed,
            profile: spec.base.profile.points().to_vec(),
            contact: spec.base.acting_contact(spec.span.after_jump == AfterJump::Continue),
            sealed: true,
            plans: vec![PlanRecord {
                command,
                name: spec.name.clone(),
                spec_hash: spec_hash(spec),
                shards,
                spec: spec.source.clone(),
            }],
        }
    }

    /// Each way in which runs of `new` (`what`: "this spec", "the source", …) would differ from
    /// the runs of this study other than in swept values; empty when `new` may be run into it.
    pub fn differences_from(&self, new: &Study, what: &str) -> Vec<String> {
        self.differences(new).into_iter().map(|d| d.replace("this spec", what)).collect()
    }

    /// [`Study::differences_from`] a spec.
    pub fn differences(&self, new: &Study) -> Vec<String> {
        let mut d = Vec::new();
        let old_plans = |st: &Study| st.format < 2 && st.plans.iter().any(|p| computes_values(&p.spec));
        if (self.format < 2 && new.plans.iter().any(|p| computes_values(&p.spec)))
            || (new.format < 2 && old_plans(new) && self.format >= 2)
        {
            d.push(
                "axis values: the dataset was planned by an older wiper-jump, whose range, linspace and logspace values carry binary rounding noise (0.0045000000000000005 for 0.0045); they are exact decimals now, so this spec's runs are other runs: use another --out (or list the old values with `values`)"
                    .to_string(),
            );
        }
        if self.results_version != new.results_version {
            d.push(format!(
                "results version: the dataset holds results of version {}, this wiper-jump computes version {} (its values or columns differ; the dataset stays readable: run into another --out)",
                self.results_version, new.results_version
            ));
        }
        if self.span != new.span {
            let mut base = wiper_core::Params::table1();
            if let Some(&w) = self.fixed.get("omega") {
                base.omega = w;
            }
            let same_end = self.span.after_jump == new.span.after_jump
                && self.span.t_end(&base).to_bits() == new.span.t_end(&base).to_bits();
            d.push(format!(
                "span: the dataset's runs have {}, this spec {}{}",
                self.span,
                new.span,
                if same_end { " (the same end, written otherwise: write it as the dataset does)" } else { "" }
            ));
        }
        match (self.solver.options(), new.solver.options()) {
            (Some(a), Some(b)) => {
                for info in OPTIONS.iter().filter(|i| i.get(&a) != i.get(&b)) {
                    let (x, y) = (info.show(&a), info.show(&b));
                    d.push(format!("solver.{}: the dataset's runs have {x}, this spec {y}", info.name));
                }
            }
            _ if self.solver != new.solver => d.push(format!(
                "solver.method: the dataset's runs have {}, this spec {} (a method this build does not know)",
                self.solver.method, new.solver.method
            )),
            _ => {}
        }
        if self.contact != new.contact {
            d.push(format!(
                "contact: the dataset's runs have {}, this spec {}",
                self.contact.as_str(),
                new.contact.as_str()
            ));
        }
        let bits = |p: &[(f64, f64)]| p.iter().map(|(s, d)| (s.to_bits(), d.to_bits())).collect::<Vec<_>>();
        if bits(&self.profile) != bits(&new.profile) {
            let show = |p: &[(f64, f64)]| {
                if p.is_empty() { "none".to_string() } else { serde_json::to_string(p).expect("numbers") }
            };
            d.push(format!(
                "profile: the dataset's runs have {}, this spec {}",
                show(&self.profile),
                show(&new.profile)
            ));
        }
        for (k, v) in &new.fixed {
            if let Some(old) = self.fixed.get(k)
                && old.to_bits() != v.to_bits()
            {
                d.push(format!("base.{k}: the dataset's runs have {old}, this spec {v}"));
            }
        }
        d
    }

    /// Adds the plans of `new` (which has no [`Study::differences`]) to this study. A boundary
    /// search supersedes the earlier ones: an output directory holds one boundary table.
    pub fn extend(&mut self, new: &Study) {
        self.fixed.retain(|k, v| new.fixed.get(k).is_some_and(|x| x.to_bits() == v.to_bits()));
        for p in &new.plans {
            if p.command == WriterCommand::Boundary {
                self.plans.retain(|q| q.command != WriterCommand::Boundary || q.spec_hash == p.spec_hash);
            }
            match self.plans.iter_mut().find(|q| q.command == p.command && q.spec_hash == p.spec_hash) {
                Some(q) => q.shards = p.shards,
                None => self.plans.push(p.clone()),
            }
        }
    }

    /// The spec of a plan stored in this study, expanded as the study expanded it.
    pub fn plan_spec(&self, plan: &PlanRecord) -> Result<Spec, SweepError> {
        Spec::from_value_as(plan.spec.clone(), self.format >= 2)
    }

    /// The study of dataset directory `dir`, if it has one (a dataset of the earlier layout is
    /// moved to the present one first: [`super::upgrade`]).
    pub fn load(dir: &Path) -> Result<Option<Study>, SweepError> {
        super::upgrade::upgrade(dir)?;
        let path = names::state_dir(dir).join(names::STUDY);
        let text = match std::fs::read_to_string(&path) {
            Ok(s) => s,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(SweepError::io(&path)(e)),
        };
        let damaged = |why: String| {
            SweepError::dataset(
                dir,
                format!(
                    "{} is damaged ({why}), so the study it describes cannot be trusted; nothing was read or written. `sweep rebuild-study {}` writes it anew from the specs its parts carry (keeping the damaged file), or restore it from a copy",
                    path.display(),
                    dir.display()
                ),
            )
        };
        let mut value: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| damaged(format!("not JSON: {e}")))?;
        let stored = value.as_object_mut().and_then(|o| o.remove(CHECKSUM_KEY));
        match stored {
            Some(stored) => {
                let read = checksum(&value);
                if stored.as_str() != Some(read.as_str()) {
                    return Err(damaged(format!("its checksum is {stored}, its content's {read}")));
                }
            }
            // Written by a build that seals parts, which also writes the checksum.
            None if value.get("sealed").is_some() => return Err(damaged("its checksum is missing".into())),
            None => {}
        }
        serde_json::from_value(value).map(Some).map_err(|e| damaged(format!("not a study: {e}")))
    }

    /// The study of dataset directory `dir`, which must have one.
    pub fn require(dir: &Path) -> Result<Study, SweepError> {
        Study::load(dir)?.ok_or_else(|| {
            let file = names::state_dir(dir).join(names::STUDY);
            let msg = if !dir.exists() {
                "does not exist".to_string()
            } else if super::files::parts(dir).is_ok_and(|p| !p.is_empty()) {
                format!(
                    "holds parts but no study ({}): `sweep rebuild-study {}` writes it from them",
                    file.display(),
                    dir.display()
                )
            } else {
                format!("has no study ({}): not a runs dataset of this wiper-jump", file.display())
            };
            SweepError::dataset(dir, msg)
        })
    }

    /// Writes the study atomically; call it holding the dataset lock.
    pub fn save(&self, dir: &Path) -> Result<(), SweepError> {
        let state = names::state_dir(dir);
        let path = state.join(names::STUDY);
        let tmp = state.join(crate::parquet_io::temp_name(names::STUDY));
        let mut value = serde_json::to_value(self).expect("plain values");
        let sum = checksum(&value);
        value.as_object_mut().expect("a struct").insert(CHECKSUM_KEY.into(), sum.into());
        let text = serde_json::to_string_pretty(&value).expect("plain values") + "\n";
        (|| {
            let mut f = std::fs::File::create(&tmp)?;
            std::io::Write::write_all(&mut f, text.as_bytes())?;
            f.sync_all()?;
            std::fs::rename(&tmp, &path)
        })()
        .map_err(SweepError::io(&path))?;
        sync_dir(&state)
    }
}

/// The key of the study file's checksum: the XXH64 of the rest of it as compact JSON (its keys
/// in their order), so that a changed value anywhere in it is found; study files written before
/// it have none.
const CHECKSUM_KEY: &str = "checksum";

/// The checksum of a study's JSON `value` (without its checksum).
fn checksum(value: &serde_json::Value) -> String {
    format!("xxh64:{:016x}", twox_hash::XxHash64::oneshot(0, value.to_string().as_bytes()))
}

/// The refusal of a request with `diffs` against the study of `dir`.
pub fn refusal(dir: &Path, diffs: &[String]) -> SweepError {
    SweepError::dataset(
        dir,
        format!(
            "holds runs of another study, so this request is refused and nothing was written:\n  {}\nUse another --out, or make the spec agree (to add a parameter's values to a study, sweep it as an axis).",
            diffs.join("\n  ")
        ),
    )
}
