//! The user's manual stays true: every result column (with its type and unit), trace column,
//! status, error kind and subcommand is documented, in README.md or the docs/ page it points to.

fn doc(path: &str) -> String {
    std::fs::read_to_string(format!("{}/../../{path}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

fn readme() -> String {
    doc("README.md")
}

/// The cells of the rows of the Markdown table in `doc` under the header line `header`.
fn table<'a>(doc: &'a str, header: &str) -> Vec<Vec<&'a str>> {
    let start = doc.find(header).unwrap_or_else(|| panic!("no table {header}"));
    doc[start..]
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.split(" | ").map(|c| c.trim_matches(|x| x == '|' || x == ' ')).collect())
        .collect()
}

#[test]
fn every_result_and_trace_column_is_in_the_manual() {
    let r = doc("docs/output.md");
    // The runs table: every column in schema order, with its type, nullability and unit.
    let rows = table(&r, "| column | type | unit | meaning |");
    let cols = sweep::columns::columns();
    assert_eq!(rows.len(), cols.len(), "docs/output.md's column table has {} rows", rows.len());
    for (row, c) in rows.iter().zip(cols) {
        let kind = match c.kind {
            sweep::columns::Kind::F64 => "float64",
            sweep::columns::Kind::I64 => "int64",
            sweep::columns::Kind::Bool => "bool",
            sweep::columns::Kind::Str => "string",
            sweep::columns::Kind::Cat => "categorical",
        };
        let kind = if c.nullable { format!("{kind}, nullable") } else { kind.to_string() };
        assert_eq!(
            (row[0], row[1], row[2]),
            (format!("`{}`", c.name).as_str(), kind.as_str(), c.unit),
            "docs/output.md"
        );
    }
    let cli = doc("docs/cli.md");
    for (name, _) in sweep::trace::trace_columns() {
        assert!(cli.contains(&format!("`{name}`")), "docs/cli.md lacks the trace column `{name}`");
    }
}

/// The backticked names in `text`.
fn ticked(text: &str) -> Vec<&str> {
    text.split('`').skip(1).step_by(2).collect()
}

#[test]
fn the_manual_lists_exactly_the_statuses_and_error_kinds() {
    let r = doc("docs/output.md");
    let row = |name: &str| r.lines().find(|l| l.starts_with(&format!("| `{name}` |"))).unwrap().to_string();
    // The description cell (the last) of each row: its backticked names are the code's.
    let cell = |name: &str| row(name).rsplit('|').nth(1).unwrap().to_string();
    let statuses: Vec<&str> = wiper_core::Status::ALL.iter().map(|s| s.as_str()).collect();
    assert_eq!(ticked(&cell("status")).to_vec(), statuses, "docs/output.md's status row");
    // The error kinds in the manual's order (most common first), as a set.
    let mut kinds: Vec<&str> = wiper_core::ErrorKind::ALL.iter().map(|k| k.as_str()).collect();
    let kind_cell = cell("error_kind");
    let mut listed = ticked(&kind_cell);
    kinds.sort();
    listed.sort();
    assert_eq!(listed, kinds, "docs/output.md's error_kind row");
    // The boundary table's status column: the names in the parentheses after `status`.
    let b = &r[r.find("## Boundary (`boundary.parquet`)").unwrap()..];
    let after = &b[b.find("`status` (").unwrap() + "`status` (".len()..];
    let listed = ticked(&after[..after.find(");").unwrap()]);
    let states: Vec<&str> = sweep::bisect::BracketState::ALL.iter().map(|s| s.as_str()).collect();
    assert_eq!(listed, states, "docs/output.md's boundary status list");
}

#[test]
fn the_manual_lists_exactly_the_exit_statuses() {
    let cli = doc("docs/cli.md");
    let table = &cli[cli.find("| exit status | meaning |").unwrap()..];
    let codes: Vec<u8> = table
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.split('|').nth(1).unwrap().trim().parse().unwrap())
        .collect();
    assert_eq!(codes, sweep::exit::ALL, "docs/cli.md's exit status table");
}

#[test]
fn every_subcommand_is_in_the_manual() {
    let (r, cli) = (readme(), doc("docs/cli.md"));
    // The subcommands as the binary lists them.
    let help = std::process::Command::new(env!("CARGO_BIN_EXE_sweep")).arg("--help").output().unwrap();
    let help = String::from_utf8(help.stdout).unwrap();
    let cmds: Vec<&str> = help
        .split("Commands:")
        .nth(1)
        .unwrap()
        .split("Options:")
        .next()
        .unwrap()
        .lines()
        .filter(|l| l.starts_with("  ") && !l.starts_with("   "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .collect();
    assert_eq!(cmds.len(), 11, "{help}");
    for cmd in cmds {
        assert!(cli.contains(&format!("## `sweep {cmd}")), "docs/cli.md lacks a section for `sweep {cmd}`");
        assert!(r.contains(&format!("| `sweep {cmd}")), "README.md's tour lacks `sweep {cmd}`");
    }
}

#[test]
fn every_solver_option_is_in_the_manual_with_its_default_and_range() {
    use wiper_core::{OPTIONS, OptionValue};
    let s = doc("docs/spec.md");
    let rows = table(&s, "| option | default | allowed | meaning |");
    assert_eq!(rows.len(), OPTIONS.len(), "docs/spec.md's solver options table");
    for (info, row) in OPTIONS.iter().zip(&rows) {
        assert_eq!(row[0], format!("`{}`", info.name));
        let default = row[1].trim_matches('`');
        let same = match info.default_value() {
            OptionValue::Method(m) => default == m.as_str(),
            OptionValue::Real(x) => default.parse::<f64>() == Ok(x),
            OptionValue::MaybeReal(None) => default == info.unset,
            OptionValue::MaybeReal(Some(x)) => default.parse::<f64>() == Ok(x),
            OptionValue::Count(n) => default.parse::<u64>() == Ok(n),
        };
        assert!(same, "{}: the manual's default {default:?}, the code's {:?}", info.name, info.default_value());
        assert_eq!(row[2], info.range, "{}'s range", info.name);
    }
}
