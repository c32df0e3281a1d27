//! What a command tells, and in which form.

use crate::exit;

/// What a command tells: its text (a report, or JSON) and its exit status ([`crate::exit`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Told {
    pub text: String,
    pub status: u8,
}

impl Told {
    /// The report of a command that writes a dataset: exit status 1 when it was interrupted.
    pub(super) fn report(text: String, interrupted: bool) -> Told {
        Told { text, status: if interrupted { exit::INTERRUPTED } else { exit::SUCCESS } }
    }
}

/// The form of what `status`, `summary` and `params` tell: text for people, or JSON.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Output {
    Text,
    Json,
}

impl Output {
    /// JSON with `--json`, text without.
    pub fn json_if(json: bool) -> Output {
        if json { Output::Json } else { Output::Text }
    }
}

/// JSON as the commands print it: pretty, with a final newline.
pub(super) fn pretty(v: &impl serde::Serialize) -> String {
    serde_json::to_string_pretty(v).expect("plain values") + "\n"
}
