//! A run's logged trials as an offline dataset: `trials.csv` rewritten as one Parquet file
//! (Apache Arrow's writer), with typed columns and the run's identity (task, task hash,
//! manifest) in the file's metadata, for pandas, pyarrow and offline learners.
//!
//! The export streams: a first pass over the CSV settles every column's type, a second writes
//! row groups of [`ROWS_PER_BATCH`] rows, so memory does not grow with the run. Whatever
//! columns a study writes travel through (percept attributes, outcome modes, grasp qualities
//! and labels as later studies add them): the counters and names below have fixed types, every
//! other column is a 64-bit float where all its cells are numbers and text otherwise.

use super::trial_log::data;
use crate::error::{Error, Result};
use arrow_array::builder::{BooleanBuilder, Float64Builder, Int64Builder, StringBuilder};
use arrow_array::{ArrayRef, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;
use serde::Serialize;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Rows per record batch (and so per Parquet row group, at most).
pub const ROWS_PER_BATCH: usize = 65_536;

/// Columns that count (epochs, interactions, object indices, laboratory runs and trials).
const INTEGER_COLUMNS: &[&str] = &["epoch", "interaction", "object", "run", "trial", "attempt"];
/// Columns that name (learners, roles, conditions, objects, outcome modes).
const TEXT_COLUMNS: &[&str] = &["learner", "role", "condition", "object_name", "mode", "reason"];
/// Columns of 0 or 1 that are outcomes.
const BOOLEAN_COLUMNS: &[&str] = &["success"];

/// The metadata keys the export writes into the Parquet file's schema.
pub mod keys {
    /// The task id, where the run is a benchmark run (its `summary.json`'s `task`).
    pub const TASK: &str = "graspbench.task";
    /// The task's definition hash (`summary.json`'s `task_hash`).
    pub const TASK_HASH: &str = "graspbench.task_hash";
    /// The run's whole `manifest.json` (configuration, seed, version, commit, dirty flag).
    pub const MANIFEST: &str = "graspbench.manifest";
    /// The graspbench version that wrote the file.
    pub const EXPORTER: &str = "graspbench.exporter_version";
}

/// A column's type in the dataset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ColumnKind {
    /// A signed 64-bit integer.
    Integer,
    /// A 64-bit float (an empty cell is null).
    Float,
    /// True or false (`1` or `0` in the CSV).
    Boolean,
    /// UTF-8 text.
    Text,
}

impl ColumnKind {
    fn data_type(self) -> DataType {
        match self {
            ColumnKind::Integer => DataType::Int64,
            ColumnKind::Float => DataType::Float64,
            ColumnKind::Boolean => DataType::Boolean,
            ColumnKind::Text => DataType::Utf8,
        }
    }
}

/// What an export wrote.
#[derive(Debug, Clone, Serialize)]
pub struct DatasetExport {
    /// The Parquet file.
    pub path: PathBuf,
    /// Rows written (the CSV's records).
    pub rows: usize,
    /// Each column's name and type, in the CSV's order.
    pub columns: Vec<(String, ColumnKind)>,
    /// The task id, where the run names one.
    pub task: Option<String>,
    /// The task hash, where the run names one.
    pub task_hash: Option<String>,
}

/// Writes `run`'s `trials.csv` as the Parquet file `out` (atomically: a reader sees no
/// half-written file), typed as the module says, with the run's identity in the metadata.
pub fn export_parquet(run: &Path, out: &Path) -> Result<DatasetExport> {
    let csv_path = run.join("trials.csv");
    if !csv_path.is_file() {
        return Err(Error::Results { path: run.to_path_buf(), reason: "no trials.csv here (is this a run folder?)".into() });
    }
    let columns = column_kinds(&csv_path)?;
    let (task, task_hash) = task_identity(run)?;
    let metadata = metadata(run, task.as_deref(), task_hash.as_deref())?;
    let fields: Vec<Field> = columns.iter().map(|(name, kind)| Field::new(name, kind.data_type(), true)).collect();
    let schema = Arc::new(Schema::new_with_metadata(fields, metadata));
    let mut rows = 0;
    crate::files::write_atomic_send(out, |w| {
        let properties = WriterProperties::builder().set_compression(Compression::SNAPPY).build();
        let mut writer = ArrowWriter::try_new(w, schema.clone(), Some(properties)).map_err(other)?;
        rows = write_batches(&csv_path, &columns, &schema, &mut writer)?;
        writer.close().map_err(other)?;
        Ok(())
    })?;
    Ok(DatasetExport { path: out.to_path_buf(), rows, columns, task, task_hash })
}

/// A Parquet error as an I/O error of the file being written (the atomic writer names it).
fn other(e: impl std::fmt::Display) -> std::io::Error {
    std::io::Error::other(e.to_string())
}

/// Every column's kind, from a first pass over the file: fixed for the known columns,
/// otherwise a float where every cell is a number (or empty), text where one is not.
fn column_kinds(path: &Path) -> Result<Vec<(String, ColumnKind)>> {
    let mut reader = csv::Reader::from_path(path).map_err(|e| data(path, None, None, e.to_string()))?;
    let header = reader.headers().map_err(|e| data(path, Some(1), None, e.to_string()))?.clone();
    let mut numeric = vec![true; header.len()];
    for (i, record) in reader.records().enumerate() {
        let record = record.map_err(|e| data(path, Some(i + 2), None, e.to_string()))?;
        for (flag, cell) in numeric.iter_mut().zip(record.iter()) {
            *flag &= cell.is_empty() || cell.parse::<f64>().is_ok();
        }
    }
    let kind = |name: &str, numeric: bool| {
        if INTEGER_COLUMNS.contains(&name) {
            ColumnKind::Integer
        } else if TEXT_COLUMNS.contains(&name) || !numeric {
            ColumnKind::Text
        } else if BOOLEAN_COLUMNS.contains(&name) {
            ColumnKind::Boolean
        } else {
            ColumnKind::Float
        }
    };
    Ok(header.iter().zip(numeric).map(|(name, n)| (name.to_string(), kind(name, n))).collect())
}

/// One column's values for the batch being built.
enum ColumnBuilder {
    Integer(Int64Builder),
    Float(Float64Builder),
    Boolean(BooleanBuilder),
    Text(StringBuilder),
}

impl ColumnBuilder {
    fn new(kind: ColumnKind) -> Self {
        match kind {
            ColumnKind::Integer => ColumnBuilder::Integer(Int64Builder::with_capacity(ROWS_PER_BATCH)),
            ColumnKind::Float => ColumnBuilder::Float(Float64Builder::with_capacity(ROWS_PER_BATCH)),
            ColumnKind::Boolean => ColumnBuilder::Boolean(BooleanBuilder::with_capacity(ROWS_PER_BATCH)),
            ColumnKind::Text => ColumnBuilder::Text(StringBuilder::new()),
        }
    }

    /// Appends `cell` (empty: null), or says why it does not fit the column.
    fn push(&mut self, cell: &str) -> std::result::Result<(), String> {
        match self {
            ColumnBuilder::Text(b) => b.append_value(cell),
            _ if cell.is_empty() => self.push_null(),
            ColumnBuilder::Integer(b) => b.append_value(cell.parse().map_err(|_| format!("'{cell}' is not an integer"))?),
            ColumnBuilder::Float(b) => b.append_value(cell.parse().map_err(|_| format!("'{cell}' is not a number"))?),
            ColumnBuilder::Boolean(b) => b.append_value(match cell {
                "1" | "true" => true,
                "0" | "false" => false,
                _ => return Err(format!("'{cell}' is not 0 or 1")),
            }),
        }
        Ok(())
    }

    fn push_null(&mut self) {
        match self {
            ColumnBuilder::Integer(b) => b.append_null(),
            ColumnBuilder::Float(b) => b.append_null(),
            ColumnBuilder::Boolean(b) => b.append_null(),
            ColumnBuilder::Text(b) => b.append_null(),
        }
    }

    fn finish(&mut self) -> ArrayRef {
        match self {
            ColumnBuilder::Integer(b) => Arc::new(b.finish()),
            ColumnBuilder::Float(b) => Arc::new(b.finish()),
            ColumnBuilder::Boolean(b) => Arc::new(b.finish()),
            ColumnBuilder::Text(b) => Arc::new(b.finish()),
        }
    }
}

/// The second pass: the CSV's records in batches into `writer`; the number of rows.
fn write_batches<W: std::io::Write + Send>(
    path: &Path,
    columns: &[(String, ColumnKind)],
    schema: &Arc<Schema>,
    writer: &mut ArrowWriter<W>,
) -> std::io::Result<usize> {
    let mut reader = csv::Reader::from_path(path).map_err(other)?;
    let mut builders: Vec<ColumnBuilder> = columns.iter().map(|(_, k)| ColumnBuilder::new(*k)).collect();
    let (mut rows, mut pending) = (0, 0);
    let flush = |builders: &mut Vec<ColumnBuilder>, writer: &mut ArrowWriter<W>| -> std::io::Result<()> {
        let arrays = builders.iter_mut().map(ColumnBuilder::finish).collect();
        let batch = RecordBatch::try_new(schema.clone(), arrays).map_err(other)?;
        writer.write(&batch).map_err(other)
    };
    for (i, record) in reader.records().enumerate() {
        let line = i + 2;
        let record = record.map_err(|e| other(data(path, Some(line), None, e.to_string())))?;
        for (at, builder) in builders.iter_mut().enumerate() {
            let cell = record.get(at).unwrap_or("");
            builder.push(cell).map_err(|reason| other(data(path, Some(line), Some(&columns[at].0), reason)))?;
        }
        rows += 1;
        pending += 1;
        if pending == ROWS_PER_BATCH {
            flush(&mut builders, writer)?;
            pending = 0;
        }
    }
    if pending > 0 || rows == 0 {
        flush(&mut builders, writer)?;
    }
    Ok(rows)
}

/// The run's task id and hash from its `summary.json`, where it has them (benchmark runs do;
/// a `paper sim` run has neither).
fn task_identity(run: &Path) -> Result<(Option<String>, Option<String>)> {
    let path = run.join("summary.json");
    let Ok(text) = std::fs::read_to_string(&path) else { return Ok((None, None)) };
    let summary: serde_json::Value = serde_json::from_str(&text).map_err(|e| data(&path, None, None, e.to_string()))?;
    let field = |name: &str| summary.get(name).and_then(|v| v.as_str()).map(String::from);
    Ok((field("task"), field("task_hash")))
}

/// The schema's metadata: the task, its hash, the run's manifest and the exporter's version.
fn metadata(run: &Path, task: Option<&str>, task_hash: Option<&str>) -> Result<HashMap<String, String>> {
    let mut m = HashMap::from([(keys::EXPORTER.to_string(), env!("CARGO_PKG_VERSION").to_string())]);
    for (key, value) in [(keys::TASK, task), (keys::TASK_HASH, task_hash)] {
        if let Some(v) = value {
            m.insert(key.to_string(), v.to_string());
        }
    }
    let manifest = run.join("manifest.json");
    if manifest.is_file() {
        m.insert(keys::MANIFEST.into(), std::fs::read_to_string(&manifest).map_err(|e| Error::io(&manifest, e))?);
    }
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use arrow_array::Array;
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

    fn run_with(csv: &str) -> tempfile::TempDir {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("trials.csv"), csv).unwrap();
        std::fs::write(dir.path().join("summary.json"), r#"{"task": "sim-kinematic-v1", "task_hash": "abc"}"#).unwrap();
        dir
    }

    #[test]
    fn columns_are_typed_and_rows_kept_with_the_task_in_the_metadata() {
        let csv =
            "learner,epoch,role,theta_deg,success,propensity,mode\nrandom,0,learn,10,1,0.5,Success\nrandom,1,test,12.5,0,,EmptyClose\n";
        let run = run_with(csv);
        let out = run.path().join("d.parquet");
        let e = export_parquet(run.path(), &out).unwrap();
        assert_eq!(e.rows, 2);
        let kinds: Vec<ColumnKind> = e.columns.iter().map(|c| c.1).collect();
        use ColumnKind::*;
        assert_eq!(kinds, [Text, Integer, Text, Float, Boolean, Float, Text]);
        let reader = ParquetRecordBatchReaderBuilder::try_new(std::fs::File::open(&out).unwrap()).unwrap();
        let meta = reader.schema().metadata().clone();
        assert_eq!(meta[keys::TASK], "sim-kinematic-v1");
        assert_eq!(meta[keys::TASK_HASH], "abc");
        let batch = reader.build().unwrap().next().unwrap().unwrap();
        assert_eq!(batch.num_rows(), 2);
        let propensity = batch.column(5).as_any().downcast_ref::<arrow_array::Float64Array>().unwrap();
        assert_eq!(propensity.value(0), 0.5);
        assert!(propensity.is_null(1));
    }

    #[test]
    fn a_bad_cell_names_the_file_line_and_column_and_leaves_no_file() {
        let run = run_with("learner,epoch,success\nrandom,0,1\nrandom,x,0\n");
        let out = run.path().join("d.parquet");
        let err = export_parquet(run.path(), &out).unwrap_err().to_string();
        assert!(err.contains("trials.csv") && err.contains("line 3") && err.contains("'epoch'") && err.contains("not an integer"), "{err}");
        assert!(!out.exists());
        let run = run_with("learner,success\nrandom,2\n");
        let err = export_parquet(run.path(), &run.path().join("e.parquet")).unwrap_err().to_string();
        assert!(err.contains("line 2") && err.contains("'success'") && err.contains("not 0 or 1"), "{err}");
    }

    #[test]
    fn a_folder_without_trials_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let err = export_parquet(dir.path(), &dir.path().join("d.parquet")).unwrap_err().to_string();
        assert!(err.contains("no trials.csv"), "{err}");
    }
}
