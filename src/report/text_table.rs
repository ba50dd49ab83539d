//! Plain-text tables for the terminal: every column as wide as its widest cell, so a long
//! learner name (an `exec:` command line, a spec with parameters) widens its column instead of
//! pushing the rest of its row out of line.

/// A column's alignment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Align {
    /// Text, padded on the right.
    Left,
    /// Numbers, padded on the left.
    Right,
}

/// `header` and `rows` laid out in columns two spaces apart, aligned by `align` (one per
/// column; missing entries are left-aligned), one line each, with no trailing spaces.
pub fn text_table(header: &[&str], rows: &[Vec<String>], align: &[Align]) -> String {
    let columns = header.len().max(rows.iter().map(Vec::len).max().unwrap_or(0));
    let cell = |row: &[String], c: usize| row.get(c).map_or("", String::as_str).to_string();
    let header: Vec<String> = header.iter().map(|h| h.to_string()).collect();
    let all: Vec<&[String]> = std::iter::once(header.as_slice()).chain(rows.iter().map(Vec::as_slice)).collect();
    let widths: Vec<usize> = (0..columns).map(|c| all.iter().map(|r| cell(r, c).chars().count()).max().unwrap_or(0)).collect();
    let mut out = String::new();
    for row in all {
        let line: Vec<String> = (0..columns)
            .map(|c| {
                let (text, w) = (cell(row, c), widths[c]);
                match align.get(c).copied().unwrap_or(Align::Left) {
                    Align::Left => format!("{text:<w$}"),
                    Align::Right => format!("{text:>w$}"),
                }
            })
            .collect();
        out.push_str(line.join("  ").trim_end());
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_name_widens_its_column_and_keeps_the_others_aligned() {
        let long = "exec:python3 /home/someone/learners/knn_with_a_long_name.py --k 7".to_string();
        let rows = vec![vec!["ie_id3".to_string(), "0.736".to_string()], vec![long.clone(), "0.851".to_string()]];
        let table = text_table(&["learner", "mean hit rate"], &rows, &[Align::Left, Align::Right]);
        let lines: Vec<&str> = table.lines().collect();
        assert_eq!(lines.len(), 3);
        // Every line ends at the same column: the numbers stay right-aligned under their header.
        let ends: Vec<usize> = lines.iter().map(|l| l.chars().count()).collect();
        assert!(ends.iter().all(|&e| e == ends[0]), "{table}");
        assert!(lines[2].starts_with(&long) && lines[1].ends_with("0.736"), "{table}");
    }
}
