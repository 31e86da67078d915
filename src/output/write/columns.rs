//! A batch of named, unit-tagged columns written as one zstd Parquet file, atomically: the file
//! is written under a temporary name in the same folder and renamed into place when complete.

pub use super::coded::Coded;
use arrow::array::{Array, ArrayRef, BooleanArray, Float32Array, Float64Array, StringArray, UInt32Array};
use arrow::datatypes::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, Encoding, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::{EnabledStatistics, WriterProperties};
use parquet::schema::types::ColumnPath;
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

/// Columns under construction.
#[derive(Default)]
pub struct Columns {
    fields: Vec<Field>,
    data: Vec<Data>,
    units: Vec<(String, String)>,
}

/// A column's values: an Arrow array, or a text column held as runs (`category_runs`), whose
/// Parquet chunk is built from the runs (`coded::chunk`).
enum Data {
    Array(ArrayRef),
    Coded(Coded),
}

impl Data {
    fn len(&self) -> usize {
        match self {
            Data::Array(a) => a.len(),
            Data::Coded(c) => c.rows(),
        }
    }
}

impl Columns {
    pub fn new() -> Self {
        Self::default()
    }

    /// Every column is nullable, so a schema never depends on the data (a failed row is nulls).
    fn push(&mut self, name: &str, unit: &str, data_type: DataType, nullable: bool, data: Data) {
        let mut field = Field::new(name, data_type, nullable);
        if !unit.is_empty() {
            field = field.with_metadata(HashMap::from([("unit".to_string(), unit.to_string())]));
            self.units.push((name.to_string(), unit.to_string()));
        }
        self.fields.push(field);
        self.data.push(data);
    }

    /// A text column.
    pub fn text<S: AsRef<str>>(&mut self, name: &str, values: impl IntoIterator<Item = Option<S>>) -> &mut Self {
        let array: StringArray = values.into_iter().collect();
        self.push(name, "", DataType::Utf8, true, Data::Array(Arc::new(array)));
        self
    }

    /// A text column of few distinct values (keys of per-step rows) from runs of equal values,
    /// (value, rows), held as runs and written as a Parquet dictionary (read back as a
    /// dictionary of texts).
    pub fn category_runs<'s>(&mut self, name: &str, runs: impl IntoIterator<Item = (&'s str, usize)>) -> &mut Self {
        self.coded(name, Coded::from_runs(runs))
    }

    /// `category_runs` of a column already coded.
    pub fn coded(&mut self, name: &str, coded: Coded) -> &mut Self {
        let data_type = DataType::Dictionary(Box::new(DataType::UInt32), Box::new(DataType::Utf8));
        self.push(name, "", data_type, true, Data::Coded(coded));
        self
    }

    /// A float column without nulls, stored as 32-bit floats (7 significant digits): for the
    /// per-step tables, where it halves the volume and no plot or sum needs more.
    /// A value that is not finite in 32 bits is written as null (its case has failed).
    pub fn dense(&mut self, name: &str, unit: &str, values: Vec<f64>) -> &mut Self {
        self.dense32(name, unit, values.into_iter().map(|v| v as f32).collect())
    }

    /// `dense`, for values already narrowed to 32 bits.
    pub fn dense32(&mut self, name: &str, unit: &str, narrow: Vec<f32>) -> &mut Self {
        // A fold, not `all`: without the early exit the check vectorizes.
        let array: Float32Array = if narrow.iter().fold(true, |ok, v| ok & v.is_finite()) {
            narrow.into()
        } else {
            narrow.into_iter().map(|v| v.is_finite().then_some(v)).collect()
        };
        self.push(name, unit, DataType::Float32, true, Data::Array(Arc::new(array)));
        self
    }

    /// A float column with its unit ("" for dimensionless); a value that is not finite is
    /// written as null (its case has failed, and says why).
    pub fn float(&mut self, name: &str, unit: &str, values: impl IntoIterator<Item = Option<f64>>) -> &mut Self {
        let array: Float64Array = values.into_iter().map(|v| v.filter(|x| x.is_finite())).collect();
        self.push(name, unit, DataType::Float64, true, Data::Array(Arc::new(array)));
        self
    }

    /// A boolean column.
    pub fn boolean(&mut self, name: &str, values: impl IntoIterator<Item = Option<bool>>) -> &mut Self {
        let array: BooleanArray = values.into_iter().collect();
        self.push(name, "", DataType::Boolean, true, Data::Array(Arc::new(array)));
        self
    }

    /// An unsigned integer column.
    pub fn uint(&mut self, name: &str, values: impl IntoIterator<Item = Option<u32>>) -> &mut Self {
        let array: UInt32Array = values.into_iter().collect();
        self.push(name, "", DataType::UInt32, true, Data::Array(Arc::new(array)));
        self
    }

    /// An unsigned integer column without nulls.
    pub fn uint_dense(&mut self, name: &str, values: Vec<u32>) -> &mut Self {
        self.push(name, "", DataType::UInt32, true, Data::Array(Arc::new(UInt32Array::from(values))));
        self
    }

    /// Rows (the length of the columns).
    /// The names of the numeric columns.
    pub fn numeric_names(&self) -> Vec<String> {
        self.fields.iter().filter(|f| f.data_type().is_numeric()).map(|f| f.name().clone()).collect()
    }

    pub fn rows(&self) -> usize {
        self.data.first().map_or(0, Data::len)
    }

    /// "column=unit" pairs, comma separated, for the file's key-value metadata.
    pub fn units(&self) -> String {
        self.units.iter().map(|(c, u)| format!("{c}={u}")).collect::<Vec<_>>().join(",")
    }

    /// The schema, with `metadata` and the units on it.
    fn schema(&self, metadata: &[(String, String)]) -> SchemaRef {
        let mut meta: HashMap<String, String> = metadata.iter().cloned().collect();
        meta.insert("evtol.units".into(), self.units());
        Arc::new(Schema::new(self.fields.clone()).with_metadata(meta))
    }

    /// The zstd level of the file's columns, coded ones included: none below `SMALL_ROWS` rows.
    fn zstd_level(&self, level: i32) -> Option<i32> {
        (self.rows() >= SMALL_ROWS).then_some(level)
    }

    /// Writer settings: zstd (none below `SMALL_ROWS` rows); dictionaries for text columns
    /// (the per-step keys' built from their runs, `coded::chunk`), none for floats (they do not
    /// repeat); floats byte-stream-split, which lets zstd see the slowly varying exponent bytes
    /// together.
    fn properties(&self, level: i32, metadata: &[(String, String)]) -> std::io::Result<WriterProperties> {
        // The run's provenance and the units as the file's own key-value metadata, where
        // DuckDB's parquet_kv_metadata and polars read them (the Arrow schema carries them too).
        let mut kv: Vec<KeyValue> = metadata.iter().map(|(k, v)| KeyValue::new(k.clone(), v.clone())).collect();
        kv.retain(|k| k.key != "evtol.units");
        kv.push(KeyValue::new("evtol.units".into(), self.units()));
        let mut b = WriterProperties::builder()
            .set_key_value_metadata(Some(kv))
            .set_compression(match self.zstd_level(level) {
                None => Compression::UNCOMPRESSED,
                Some(l) => Compression::ZSTD(ZstdLevel::try_new(l).map_err(std::io::Error::other)?),
            })
            .set_dictionary_enabled(false)
            .set_max_row_group_row_count(Some(ROW_GROUP_ROWS));
        for f in &self.fields {
            let path = ColumnPath::from(f.name().as_str());
            match f.data_type() {
                // Summary and segment texts (statuses, reasons, flags repeat): a dictionary.
                DataType::Utf8 => b = b.set_column_dictionary_enabled(path, true),
                // Per-step keys, written from their runs (`coded::chunk`) without statistics
                // (every part holds whole missions: they could prune nothing). The crate's
                // writer for them is made but not used: no zstd context for it.
                DataType::Dictionary(_, _) => {
                    b = b
                        .set_column_statistics_enabled(path.clone(), EnabledStatistics::None)
                        .set_column_compression(path, Compression::UNCOMPRESSED)
                }
                DataType::Float64 => b = b.set_column_encoding(path, Encoding::BYTE_STREAM_SPLIT),
                // Per-step values: every part holds whole missions, so min/max prune nothing a
                // query asks, and computing them compares every value.
                DataType::Float32 => {
                    b = b
                        .set_column_encoding(path.clone(), Encoding::BYTE_STREAM_SPLIT)
                        .set_column_statistics_enabled(path, EnabledStatistics::None)
                }
                _ => {}
            }
        }
        Ok(b.build())
    }

    /// Writes the batch to `path` atomically, zstd level 3.
    pub fn write(&self, path: &Path, metadata: &[(String, String)]) -> std::io::Result<()> {
        self.write_with(path, metadata, 3)
    }

    /// Writes the batch to `path` atomically at a zstd level (1 is fastest).
    pub fn write_with(&self, path: &Path, metadata: &[(String, String)], level: i32) -> std::io::Result<()> {
        let bytes = self.encode(metadata, level)?;
        super::atomic::write_atomically(path, |file| std::io::Write::write_all(file, &bytes))
    }

    /// The whole Parquet file in memory, its columns (and row groups) encoded and compressed in
    /// parallel on the rayon pool of the caller. Each column chunk is encoded alone and the file
    /// is assembled in column order, so the bytes do not depend on the number of threads.
    pub fn encode(&self, metadata: &[(String, String)], level: i32) -> std::io::Result<Vec<u8>> {
        use parquet::arrow::arrow_writer::{compute_leaves, ArrowColumnChunk};
        use rayon::prelude::*;
        /// A column chunk encoded by the parquet crate, or built from runs.
        enum Chunk {
            Arrow(ArrowColumnChunk),
            Coded(bytes::Bytes, parquet::column::writer::ColumnCloseResult),
        }
        fn io(e: impl std::error::Error + Send + Sync + 'static) -> std::io::Error {
            std::io::Error::other(e)
        }
        let schema = self.schema(metadata);
        let props = self.properties(level, metadata)?;
        let writer = ArrowWriter::try_new(Vec::new(), schema.clone(), Some(props)).map_err(io)?;
        let (mut file, factory) = writer.into_serialized_writer().map_err(io)?;
        // A flat schema: column i is leaf i.
        let leaves: Vec<_> = (0..self.fields.len()).map(|i| file.schema_descr().column(i)).collect();
        let rows = self.rows();
        // What RecordBatch::try_new checked: every column as long as the first.
        if let Some((f, d)) = self.fields.iter().zip(&self.data).find(|(_, d)| d.len() != rows) {
            return Err(std::io::Error::other(format!("column {} has {} rows, the first {rows}", f.name(), d.len())));
        }
        let compressed = self.zstd_level(level);
        let groups: Vec<(usize, usize)> =
            (0..rows).step_by(ROW_GROUP_ROWS).map(|start| (start, ROW_GROUP_ROWS.min(rows - start))).collect();
        let encoded: Vec<Vec<Chunk>> = groups
            .par_iter()
            .enumerate()
            .map(|(g, &(start, len))| {
                let writers = factory.create_column_writers(g)?;
                writers
                    .into_par_iter()
                    .zip(schema.fields().par_iter().zip(self.data.par_iter().zip(leaves.par_iter())))
                    .map(|(mut w, (field, (data, leaf)))| match data {
                        Data::Array(array) => {
                            for leaf in compute_leaves(field, &array.slice(start, len))? {
                                w.write(&leaf)?;
                            }
                            Ok(Chunk::Arrow(w.close()?))
                        }
                        Data::Coded(coded) => {
                            let (bytes, close) = super::coded::chunk(leaf.clone(), coded, start, len, compressed)?;
                            Ok(Chunk::Coded(bytes, close))
                        }
                    })
                    .collect::<parquet::errors::Result<Vec<_>>>()
            })
            .collect::<parquet::errors::Result<Vec<_>>>()
            .map_err(io)?;
        for group in encoded {
            let mut row_group = file.next_row_group().map_err(io)?;
            for chunk in group {
                match chunk {
                    Chunk::Arrow(chunk) => chunk.append_to_row_group(&mut row_group).map_err(io)?,
                    Chunk::Coded(bytes, close) => row_group.append_column(&bytes, close).map_err(io)?,
                }
            }
            row_group.close().map_err(io)?;
        }
        file.into_inner().map_err(io)
    }
}

/// Below this many rows a file is written uncompressed: a zstd context per column, made to
/// write it and again to read it back, cost more than the bytes it saved (a traced run's
/// summary parts hold a few dozen rows; its consolidation spent a tenth of its time making
/// decompression contexts).
const SMALL_ROWS: usize = 1024;

/// Rows per Parquet row group, at most (a part of a large chunk holds several).
const ROW_GROUP_ROWS: usize = 256 * 1024;
