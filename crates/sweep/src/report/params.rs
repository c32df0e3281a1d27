//! The text of `sweep params`.

use std::fmt::Write as _;

use wiper_core::PARAMS;

/// `sweep params`: every parameter with unit, default and range, in aligned columns; then the
/// contact laws.
pub fn params() -> String {
    let rows: Vec<[String; 5]> = PARAMS
        .iter()
        .map(|p| {
            let doc = p.doc.split(" (").next().unwrap_or(p.doc);
            [
                p.name.to_string(),
                p.unit.to_string(),
                wiper_core::params::shown(p.default),
                p.range.to_string(),
                doc.to_string(),
            ]
        })
        .collect();
    let head = ["name", "unit", "default", "range", "meaning"].map(String::from);
    let w: Vec<usize> = (0..4)
        .map(|c| rows.iter().chain(std::iter::once(&head)).map(|r| r[c].chars().count()).max().unwrap_or(0))
        .collect();
    let mut s = String::new();
    for r in std::iter::once(&head).chain(&rows) {
        let _ = writeln!(
            s,
            "{:<a$}  {:<b$}  {:>c$}  {:<d$}  {}",
            r[0],
            r[1],
            r[2],
            r[3],
            r[4],
            a = w[0],
            b = w[1],
            c = w[2],
            d = w[3]
        );
    }
    let _ = writeln!(
        s,
        "\nThe contact law (a spec's `contact`, simulate's --contact; rigid by default) is one of {}; the contact_* parameters set its lip.",
        crate::spec::law_names()
    );
    s
}
