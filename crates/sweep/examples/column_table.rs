//! Prints the result-column table of README.md from the schema (`cargo run -p sweep --example column_table`).
fn main() {
    println!("| column | type | unit | meaning |\n| --- | --- | --- | --- |");
    for c in sweep::columns::columns() {
        let t = match c.kind {
            sweep::columns::Kind::F64 => "float64",
            sweep::columns::Kind::I64 => "int64",
            sweep::columns::Kind::Bool => "bool",
            sweep::columns::Kind::Str => "string",
            sweep::columns::Kind::Cat => "categorical",
        };
        let null = if c.nullable { ", nullable" } else { "" };
        let doc = c.doc.trim().split(" (").next().unwrap_or(c.doc).trim_end_matches('.');
        println!("| `{}` | {t}{null} | {} | {doc} |", c.name, if c.unit.is_empty() { "" } else { c.unit });
    }
}
