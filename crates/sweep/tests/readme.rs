//! README.md stays true: every result column, trace column and subcommand is documented.

fn readme() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md")).unwrap()
}

#[test]
fn every_result_and_trace_column_is_in_the_readme() {
    let r = readme();
    // The runs table: every column in schema order, with its type, nullability and unit.
    let start = r.find("| column | type | unit | meaning |").expect("the column table");
    let rows: Vec<Vec<&str>> = r[start..]
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.split(" | ").map(|c| c.trim_matches(|x| x == '|' || x == ' ')).collect())
        .collect();
    let cols = sweep::columns::columns();
    assert_eq!(rows.len(), cols.len(), "README.md's column table has {} rows", rows.len());
    for (row, c) in rows.iter().zip(cols) {
        let kind = match c.kind {
            sweep::columns::Kind::F64 => "float64",
            sweep::columns::Kind::I64 => "int64",
            sweep::columns::Kind::Bool => "bool",
            sweep::columns::Kind::Str => "string",
            sweep::columns::Kind::Cat => "categorical",
        };
        let kind = if c.nullable { format!("{kind}, nullable") } else { kind.to_string() };
        assert_eq!((row[0], row[1], row[2]), (format!("`{}`", c.name).as_str(), kind.as_str(), c.unit), "README.md");
    }
    for (name, _) in sweep::trace::trace_columns() {
        assert!(r.contains(&format!("`{name}`")), "README.md lacks the trace column `{name}`");
    }
}

#[test]
fn every_status_and_error_kind_is_in_the_readme() {
    let r = readme();
    let row = |name: &str| r.lines().find(|l| l.starts_with(&format!("| `{name}` |"))).unwrap().to_string();
    for s in [wiper_core::Status::NoJump, wiper_core::Status::Jumped, wiper_core::Status::Failed] {
        assert!(row("status").contains(&format!("`{}`", s.as_str())), "README.md's status row lacks {}", s.as_str());
    }
    for k in wiper_core::ErrorKind::ALL {
        assert!(
            row("error_kind").contains(&format!("`{}`", k.as_str())),
            "README.md's error_kind lacks {}",
            k.as_str()
        );
    }
}

#[test]
fn every_subcommand_is_in_the_readme() {
    let r = readme();
    for cmd in ["simulate", "params", "plan", "run", "boundary", "status", "compact", "merge"] {
        assert!(r.contains(&format!("### `sweep {cmd}")), "README.md lacks a section for `sweep {cmd}`");
    }
}
