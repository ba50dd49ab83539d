//! Exemplars from CSV files, for `graspbench tree`: a header row, real-valued feature
//! columns and a 0/1 label column. Every problem is reported with the file, the line (the
//! header is line 1) and the column.

use crate::error::{Error, Result};
use crate::learn::Dataset;
use std::path::Path;

/// Which columns to read and which rows to keep.
#[derive(Debug, Clone, Default)]
pub struct CsvSpec {
    /// The 0/1 label column.
    pub label: String,
    /// Feature columns; `None` means every column except the label.
    pub features: Option<Vec<String>>,
    /// Keep only rows whose column equals the value (e.g. `role = learn`), all must hold.
    pub filters: Vec<(String, String)>,
}

/// Exemplars read from one file.
#[derive(Debug, Clone)]
pub struct ExemplarTable {
    /// Feature names, in column order of the file.
    pub features: Vec<String>,
    /// Feature values per row.
    pub rows: Vec<Vec<f64>>,
    /// Labels per row (`true` = 1).
    pub labels: Vec<bool>,
}

impl ExemplarTable {
    /// The rows as a [`Dataset`].
    pub fn to_dataset(&self, path: &Path) -> Result<Dataset> {
        let mut d = Dataset::new(self.features.clone());
        for (row, &label) in self.rows.iter().zip(&self.labels) {
            d.push(row, label).map_err(|e| data_error(path, None, None, e.to_string()))?;
        }
        Ok(d)
    }

    /// `(row, label)` pairs, for scoring a tree.
    pub fn pairs(&self) -> impl Iterator<Item = (&[f64], bool)> + '_ {
        self.rows.iter().map(Vec::as_slice).zip(self.labels.iter().copied())
    }
}

fn data_error(path: &Path, row: Option<usize>, column: Option<&str>, reason: impl Into<String>) -> Error {
    Error::Data { path: path.to_path_buf(), row, column: column.map(str::to_string), reason: reason.into() }
}

/// Reads exemplars from `path` according to `spec`.
pub fn read_exemplars(path: &Path, spec: &CsvSpec) -> Result<ExemplarTable> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    if bytes.iter().all(u8::is_ascii_whitespace) {
        return Err(data_error(path, None, None, "empty file: expected a header row and data rows"));
    }
    let mut reader = csv::ReaderBuilder::new().trim(csv::Trim::All).from_reader(bytes.as_slice());
    let headers = reader.headers().map_err(|e| data_error(path, Some(1), None, e.to_string()))?.clone();
    let names: Vec<&str> = headers.iter().collect();
    if let Some(dup) = names.iter().enumerate().find(|(i, n)| names[..*i].contains(n)).map(|(_, n)| n) {
        return Err(data_error(path, Some(1), Some(dup), "duplicate column name"));
    }
    let find = |name: &str| {
        names
            .iter()
            .position(|&h| h == name)
            .ok_or_else(|| data_error(path, Some(1), Some(name), format!("no such column (columns: {})", names.join(", "))))
    };
    let label = find(&spec.label)?;
    let feature_cols: Vec<usize> = match &spec.features {
        Some(list) => list.iter().map(|f| find(f)).collect::<Result<_>>()?,
        None => (0..names.len()).filter(|&c| c != label).collect(),
    };
    if feature_cols.is_empty() {
        return Err(data_error(path, Some(1), None, "no feature columns besides the label"));
    }
    if let Some(&c) = feature_cols.iter().find(|&&c| c == label) {
        return Err(data_error(path, Some(1), Some(names[c]), "the label column cannot also be a feature"));
    }
    let filters: Vec<(usize, &str)> = spec.filters.iter().map(|(c, v)| Ok((find(c)?, v.as_str()))).collect::<Result<_>>()?;

    let mut table =
        ExemplarTable { features: feature_cols.iter().map(|&c| names[c].to_string()).collect(), rows: Vec::new(), labels: Vec::new() };
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map(|p| p.line() as usize);
            data_error(path, line, None, csv_reason(&e))
        })?;
        let line = record.position().map_or(0, |p| p.line() as usize);
        if filters.iter().any(|&(c, v)| &record[c] != v) {
            continue;
        }
        let row = feature_cols.iter().map(|&c| parse_real(path, line, names[c], &record[c])).collect::<Result<Vec<f64>>>()?;
        let value = &record[label];
        let label_value = match value {
            "0" | "0.0" => false,
            "1" | "1.0" => true,
            _ => return Err(data_error(path, Some(line), Some(names[label]), format!("label '{value}' is not 0 or 1"))),
        };
        table.rows.push(row);
        table.labels.push(label_value);
    }
    if table.rows.is_empty() {
        let why = if filters.is_empty() { "no data rows after the header" } else { "no data rows match the filters" };
        return Err(data_error(path, None, None, why));
    }
    Ok(table)
}

/// The csv crate's message without its own position prefix (we print our own).
fn csv_reason(e: &csv::Error) -> String {
    match e.kind() {
        csv::ErrorKind::UnequalLengths { expected_len, len, .. } => format!("{len} fields where the header has {expected_len}"),
        csv::ErrorKind::Utf8 { .. } => "invalid UTF-8".to_string(),
        _ => e.to_string(),
    }
}

fn parse_real(path: &Path, line: usize, column: &str, cell: &str) -> Result<f64> {
    if cell.is_empty() {
        return Err(data_error(path, Some(line), Some(column), "empty cell"));
    }
    match cell.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(v) => Err(data_error(path, Some(line), Some(column), format!("'{cell}' is not a finite number ({v})"))),
        Err(_) => Err(data_error(path, Some(line), Some(column), format!("'{cell}' is not a number"))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `text` as the file `name` in a fresh temporary folder, deleted when the guard drops.
    fn write(name: &str, text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        (dir, p)
    }

    fn spec(label: &str) -> CsvSpec {
        CsvSpec { label: label.into(), ..CsvSpec::default() }
    }

    #[test]
    fn reads_features_and_labels() {
        let (_dir, p) = write("ok.csv", "a,b,y\n1,2,0\n3, 4 ,1\n");
        let t = read_exemplars(&p, &spec("y")).unwrap();
        assert_eq!(t.features, ["a", "b"]);
        assert_eq!(t.rows, vec![vec![1.0, 2.0], vec![3.0, 4.0]]);
        assert_eq!(t.labels, [false, true]);
    }

    #[test]
    fn filters_and_feature_lists_skip_text_columns() {
        let (_dir, p) = write("log.csv", "learner,role,x,success\nie_id3,learn,1,1\nrandom,learn,2,0\nie_id3,probe,3,0\n");
        let s = CsvSpec {
            label: "success".into(),
            features: Some(vec!["x".into()]),
            filters: vec![("learner".into(), "ie_id3".into()), ("role".into(), "learn".into())],
        };
        let t = read_exemplars(&p, &s).unwrap();
        assert_eq!(t.rows, vec![vec![1.0]]);
    }

    #[test]
    fn errors_name_the_row_and_column() {
        let cases = [
            ("nolabel.csv", "a,b\n1,2\n", "y", "line 1, column 'y'"),
            ("text.csv", "a,y\n1,0\nabc,1\n", "y", "line 3, column 'a': 'abc' is not a number"),
            ("nan.csv", "a,y\nNaN,0\n", "y", "line 2, column 'a': 'NaN' is not a finite number"),
            ("label.csv", "a,y\n1,2\n", "y", "line 2, column 'y': label '2' is not 0 or 1"),
            ("empty.csv", "", "y", "empty file"),
            ("header.csv", "a,y\n", "y", "no data rows"),
            ("ragged.csv", "a,y\n1,0\n1,0,5\n", "y", "line 3: 3 fields where the header has 2"),
        ];
        for (name, text, label, expected) in cases {
            let (_dir, p) = write(name, text);
            let e = read_exemplars(&p, &spec(label)).unwrap_err().to_string();
            assert!(e.contains(expected), "{name}: {e}");
            assert!(e.contains(name), "{name}: the message names the file: {e}");
        }
    }
}
