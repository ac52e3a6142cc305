//! Every report table also as CSV and as a LaTeX `booktabs` table a paper can `\input`.

use super::Table;
use super::svg::csv_field;
use std::fmt::Write as _;

/// The table as CSV (header first).
pub(super) fn to_csv(table: &Table) -> String {
    let line = |cells: &[String]| {
        cells
            .iter()
            .map(|c| csv_field(c))
            .collect::<Vec<_>>()
            .join(",")
    };
    let mut out = line(&table.header);
    out.push('\n');
    for row in &table.rows {
        out.push_str(&line(row));
        out.push('\n');
    }
    out
}

/// Text as LaTeX: special characters escaped, the few non-ASCII symbols the report uses
/// spelled as LaTeX (accented letters are left to `\usepackage[utf8]{inputenc}`).
pub(super) fn latex_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '\\' => out.push_str("\\textbackslash{}"),
            '&' | '%' | '$' | '#' | '_' | '{' | '}' => {
                out.push('\\');
                out.push(c);
            }
            '~' => out.push_str("\\textasciitilde{}"),
            '^' => out.push_str("\\textasciicircum{}"),
            '≥' => out.push_str("$\\geq$"),
            '≤' => out.push_str("$\\leq$"),
            '–' => out.push_str("--"),
            '·' => out.push_str("$\\cdot$"),
            '±' => out.push_str("$\\pm$"),
            _ => out.push(c),
        }
    }
    out
}

/// The table as a `booktabs` `tabular` in a `table` float: the first two columns left
/// aligned (names), the others right aligned (numbers); `\label{tab:NAME}`.
pub(super) fn to_latex(table: &Table) -> String {
    let columns: String = (0..table.header.len())
        .map(|i| if i < 2 { 'l' } else { 'r' })
        .collect();
    let row = |cells: &[String]| {
        cells
            .iter()
            .map(|c| latex_escape(c))
            .collect::<Vec<_>>()
            .join(" & ")
    };
    let mut out = String::new();
    let _ = writeln!(
        out,
        "% artrack report table `{}`; needs \\usepackage{{booktabs}}",
        table.name
    );
    let _ = writeln!(out, "\\begin{{table}}[t]\n\\centering\\small");
    let _ = writeln!(
        out,
        "\\caption{{{}}}\n\\label{{tab:{}}}",
        latex_escape(&table.name.replace('_', " ")),
        table.name
    );
    let _ = writeln!(out, "\\begin{{tabular}}{{{columns}}}\n\\toprule");
    let _ = writeln!(out, "{} \\\\\n\\midrule", row(&table.header));
    for r in &table.rows {
        let _ = writeln!(out, "{} \\\\", row(r));
    }
    let _ = writeln!(out, "\\bottomrule\n\\end{{tabular}}\n\\end{{table}}");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> Table {
        Table {
            name: "leaderboard_kuka_cm".into(),
            header: vec!["tracker".into(), "scenario".into(), "error, cm".into()],
            rows: vec![vec![
                "oracle (reference)".into(),
                "kuka_grasp_box".into(),
                "1.20 [1.01, 1.45]".into(),
            ]],
        }
    }

    #[test]
    fn csv_quotes_cells_with_commas() {
        assert_eq!(
            to_csv(&table()),
            "tracker,scenario,\"error, cm\"\noracle (reference),kuka_grasp_box,\"1.20 [1.01, 1.45]\"\n"
        );
    }

    #[test]
    fn latex_is_a_booktabs_table_with_escaped_cells() {
        let tex = to_latex(&table());
        assert!(tex.contains("\\begin{tabular}{llr}\n\\toprule\n"), "{tex}");
        assert!(
            tex.contains("kuka\\_grasp\\_box & 1.20 [1.01, 1.45] \\\\\n\\bottomrule"),
            "{tex}"
        );
        assert!(tex.contains("\\label{tab:leaderboard_kuka_cm}"), "{tex}");
        assert_eq!(
            latex_escape("occluded ≥30% & 5$"),
            "occluded $\\geq$30\\% \\& 5\\$"
        );
    }
}
