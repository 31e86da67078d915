//! Text columns of few distinct values held as runs of equal values, and their Parquet column
//! chunks written from the runs: a dictionary page and one data page of keys in Parquet's
//! run-length / bit-packed hybrid (RLE_DICTIONARY), costing nothing per row.
//!
//! The per-step tables' keys (case, mission, landing, segment, rotor group and role) are such
//! columns: constant over a segment's hundreds of rows. The parquet crate's writer takes them
//! row by row, either copying each row's text (PLAIN) or hashing it into a dictionary; measured on
//! fleet-sweep with traces, that was an eighth of the whole run's CPU. Its run-length encoder is
//! not public, so the pages are built here, following the format's specification
//! (parquet-format Encodings.md: "Run Length Encoding / Bit-Packing Hybrid", "Dictionary
//! Encoding"; DataPageHeader v1: definition levels prefixed by their 4-byte length).

use bytes::Bytes;
use parquet::basic::{Compression, Encoding, PageType};
use parquet::column::page::{CompressedPage, Page, PageWriter};
use parquet::column::writer::ColumnCloseResult;
use parquet::errors::Result;
use parquet::file::metadata::{ColumnChunkMetaData, OffsetIndexBuilder, PageEncodingStats};
use parquet::file::writer::{SerializedPageWriter, TrackedWrite};
use parquet::schema::types::ColumnDescPtr;

/// A text column as its distinct values and runs of (key, rows) in row order.
#[derive(Debug, Clone, Default)]
pub struct Coded {
    pub dict: Vec<String>,
    pub runs: Vec<(u32, u32)>,
}

impl Coded {
    /// Builds the column from runs of (value, rows); adjacent equal values merge. A value is
    /// usually the very text (same address) of an earlier run, found without comparing bytes.
    pub fn from_runs<'s>(runs: impl IntoIterator<Item = (&'s str, usize)>) -> Self {
        let mut c = Coded::default();
        let mut seen: Vec<&str> = Vec::new();
        for (v, n) in runs {
            if n == 0 {
                continue;
            }
            let key = match seen.iter().position(|d| std::ptr::eq(*d, v)) {
                Some(k) => k as u32,
                None => {
                    let k = c.key(v);
                    if k as usize == seen.len() {
                        seen.push(v);
                    }
                    k
                }
            };
            c.push(key, u32::try_from(n).expect("a run longer than 2^32 rows"));
        }
        c
    }

    /// The key of a text, added to the dictionary if new.
    pub fn key(&mut self, v: &str) -> u32 {
        (self.dict.iter().position(|d| d == v).unwrap_or_else(|| {
            self.dict.push(v.to_string());
            self.dict.len() - 1
        })) as u32
    }

    /// `n` more rows of `key`, merged with the last run when it has the same key.
    pub fn push(&mut self, key: u32, n: u32) {
        match self.runs.last_mut() {
            Some((k, m)) if *k == key && m.checked_add(n).is_some() => *m += n,
            _ => self.runs.push((key, n)),
        }
    }

    /// Rows.
    pub fn rows(&self) -> usize {
        self.runs.iter().map(|&(_, n)| n as usize).sum()
    }

    /// Rows `start..start + len` as runs (the dictionary unchanged).
    pub fn slice(&self, start: usize, len: usize) -> Vec<(u32, u32)> {
        let (end, mut at) = (start + len, 0usize);
        let mut out = Vec::new();
        for &(k, n) in &self.runs {
            let (a, b) = (at.max(start), (at + n as usize).min(end));
            if a < b {
                out.push((k, (b - a) as u32));
            }
            at += n as usize;
            if at >= end {
                break;
            }
        }
        out
    }
}

/// ULEB128, the hybrid encoding's run headers.
fn varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

/// Bits to write keys below `n` (at least 1: a zero width is legal but not every reader takes it).
fn bit_width(n: usize) -> u8 {
    (usize::BITS - n.saturating_sub(1).leading_zeros()).max(1) as u8
}

/// Bit-packed runs cover groups of 8 values; at most 63 groups per header, as parquet-mr writes.
const MAX_GROUPS: usize = 63;

/// The run-length / bit-packed hybrid of `runs` at `width` bits: runs of 16 or more rows as
/// run-length runs, shorter ones gathered into bit-packed groups of 8 (the last group padded
/// with zeros, which a reader ignores past the page's value count).
pub fn hybrid(runs: &[(u32, u32)], width: u8) -> Vec<u8> {
    let mut out = Vec::new();
    let value_bytes = (width as usize).div_ceil(8);
    let mut literal: Vec<u32> = Vec::new();
    let flush = |out: &mut Vec<u8>, literal: &mut Vec<u32>| {
        for chunk in literal.chunks(MAX_GROUPS * 8) {
            let groups = chunk.len().div_ceil(8);
            varint(out, ((groups as u64) << 1) | 1);
            let (mut acc, mut bits) = (0u64, 0u32);
            for i in 0..groups * 8 {
                acc |= (*chunk.get(i).unwrap_or(&0) as u64) << bits;
                bits += width as u32;
                while bits >= 8 {
                    out.push(acc as u8);
                    acc >>= 8;
                    bits -= 8;
                }
            }
        }
        literal.clear();
    };
    for &(key, n) in runs {
        let mut n = n as usize;
        if n < 16 {
            literal.extend(std::iter::repeat_n(key, n));
            continue;
        }
        // Complete the pending literals' last group from this run, then run-length the rest.
        let fill = (8 - literal.len() % 8) % 8;
        literal.extend(std::iter::repeat_n(key, fill));
        n -= fill;
        if !literal.is_empty() {
            flush(&mut out, &mut literal);
        }
        varint(&mut out, (n as u64) << 1);
        out.extend_from_slice(&key.to_le_bytes()[..value_bytes]);
    }
    if !literal.is_empty() {
        flush(&mut out, &mut literal);
    }
    out
}

/// Pages above this size are compressed, in a file that is (zstd at its `level`; None: the file is
/// uncompressed): a key alternating row by row (a rotor group) bit-packs to a quarter byte a
/// row, which zstd shrinks a hundredfold; a segment's keys take a few bytes, left as they are.
const COMPRESS_ABOVE: usize = 4096;

/// The column chunk of rows `start..start + len` of `coded`, with its offset index, ready for
/// `SerializedRowGroupWriter::append_column`.
pub fn chunk(
    descr: ColumnDescPtr,
    coded: &Coded,
    start: usize,
    len: usize,
    level: Option<i32>,
) -> Result<(Bytes, ColumnCloseResult)> {
    // Written for the flat, nullable columns `Columns` makes, whose rows the caller counts.
    if descr.max_def_level() != 1 || descr.max_rep_level() != 0 {
        return Err(parquet::errors::ParquetError::General(format!(
            "coded column {}: only a flat nullable column can be written from runs",
            descr.path()
        )));
    }
    let rows = coded.rows();
    if start + len > rows {
        return Err(parquet::errors::ParquetError::General(format!(
            "coded column {}: rows {start}..{} asked of {rows}",
            descr.path(),
            start + len
        )));
    }
    let sliced;
    let runs = if start == 0 && len == rows {
        &coded.runs
    } else {
        sliced = coded.slice(start, len);
        &sliced
    };
    let mut dict_page = Vec::new();
    for v in &coded.dict {
        dict_page.extend_from_slice(&(v.len() as u32).to_le_bytes());
        dict_page.extend_from_slice(v.as_bytes());
    }
    // Every row is defined: one run of `len` ones at 1 bit, after its length in 4 bytes.
    let mut data_page = Vec::new();
    let mut levels = Vec::new();
    varint(&mut levels, (len as u64) << 1);
    levels.push(1);
    data_page.extend_from_slice(&(levels.len() as u32).to_le_bytes());
    data_page.extend_from_slice(&levels);
    let width = bit_width(coded.dict.len());
    data_page.push(width);
    data_page.extend_from_slice(&hybrid(runs, width));

    let level = level.filter(|_| dict_page.len().max(data_page.len()) > COMPRESS_ABOVE);
    let compression = match level {
        Some(l) => Compression::ZSTD(parquet::basic::ZstdLevel::try_new(l)?),
        None => Compression::UNCOMPRESSED,
    };
    let pack = |page: Vec<u8>| -> Result<Bytes> {
        Ok(Bytes::from(match level {
            None => page,
            Some(l) => {
                zstd::bulk::compress(&page, l).map_err(|e| parquet::errors::ParquetError::External(Box::new(e)))?
            }
        }))
    };

    let mut sink = TrackedWrite::new(Vec::new());
    let (dict_spec, data_spec) = {
        let mut pages = SerializedPageWriter::new(&mut sink);
        let size = dict_page.len();
        let dict_spec = pages.write_page(CompressedPage::new(
            Page::DictionaryPage {
                buf: pack(dict_page)?,
                num_values: coded.dict.len() as u32,
                encoding: Encoding::PLAIN,
                is_sorted: false,
            },
            size,
        ))?;
        let size = data_page.len();
        let data_spec = pages.write_page(CompressedPage::new(
            Page::DataPage {
                buf: pack(data_page)?,
                num_values: len as u32,
                encoding: Encoding::RLE_DICTIONARY,
                def_level_encoding: Encoding::RLE,
                rep_level_encoding: Encoding::RLE,
                statistics: None,
            },
            size,
        ))?;
        pages.close()?;
        (dict_spec, data_spec)
    };
    let bytes = Bytes::from(sink.into_inner()?);
    let total = bytes.len() as i64;
    // The pages' sizes include their headers; compressed, they are the chunk's bytes.
    let uncompressed = (dict_spec.uncompressed_size + data_spec.uncompressed_size) as i64;
    let metadata = ColumnChunkMetaData::builder(descr)
        .set_compression(compression)
        .set_encodings(vec![Encoding::PLAIN, Encoding::RLE, Encoding::RLE_DICTIONARY])
        .set_page_encoding_stats(vec![
            PageEncodingStats { page_type: PageType::DICTIONARY_PAGE, encoding: Encoding::PLAIN, count: 1 },
            PageEncodingStats { page_type: PageType::DATA_PAGE, encoding: Encoding::RLE_DICTIONARY, count: 1 },
        ])
        .set_num_values(len as i64)
        .set_total_compressed_size(total)
        .set_total_uncompressed_size(uncompressed)
        .set_dictionary_page_offset(Some(dict_spec.offset as i64))
        .set_data_page_offset(data_spec.offset as i64)
        .build()?;
    let mut offsets = OffsetIndexBuilder::new();
    offsets.append_row_count(len as i64);
    offsets.append_offset_and_size(data_spec.offset as i64, data_spec.bytes_written as i32);
    let close = ColumnCloseResult {
        bytes_written: total as u64,
        rows_written: len as u64,
        metadata,
        bloom_filter: None,
        column_index: None,
        offset_index: Some(offsets.build()),
    };
    Ok((bytes, close))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Decodes the hybrid (the format's definition, independently of `hybrid`'s choices).
    fn decode(mut b: &[u8], width: u8, count: usize) -> Vec<u32> {
        let mut out = Vec::new();
        let read_varint = |b: &mut &[u8]| {
            let (mut v, mut shift) = (0u64, 0);
            loop {
                let byte = b[0];
                *b = &b[1..];
                v |= ((byte & 0x7f) as u64) << shift;
                shift += 7;
                if byte < 0x80 {
                    return v;
                }
            }
        };
        while out.len() < count {
            let h = read_varint(&mut b);
            if h & 1 == 0 {
                let nb = (width as usize).div_ceil(8);
                let mut v = [0u8; 4];
                v[..nb].copy_from_slice(&b[..nb]);
                b = &b[nb..];
                out.extend(std::iter::repeat_n(u32::from_le_bytes(v), (h >> 1) as usize));
            } else {
                let n = (h >> 1) as usize * 8;
                let bits = &b[..n * width as usize / 8];
                b = &b[n * width as usize / 8..];
                for i in 0..n {
                    let mut v = 0u32;
                    for j in 0..width as usize {
                        let bit = i * width as usize + j;
                        v |= (((bits[bit / 8] >> (bit % 8)) & 1) as u32) << j;
                    }
                    out.push(v);
                }
            }
        }
        out.truncate(count);
        out
    }

    fn expand(runs: &[(u32, u32)]) -> Vec<u32> {
        runs.iter().flat_map(|&(k, n)| std::iter::repeat_n(k, n as usize)).collect()
    }

    #[test]
    fn the_hybrid_round_trips_long_runs_alternations_and_their_mixtures() {
        let alternating: Vec<(u32, u32)> = (0..1000).map(|i| (i % 3, 1)).collect();
        let cases: Vec<Vec<(u32, u32)>> = vec![
            vec![(0, 1)],
            vec![(0, 171_456)],
            vec![(1, 5), (0, 20), (2, 3), (1, 17), (0, 1)],
            alternating,
            (0..300).map(|i| (i % 7, 1 + i % 19)).collect(),
        ];
        for runs in &cases {
            for width in [1u8, 3, 8, 9, 17] {
                let runs: Vec<(u32, u32)> = runs.iter().map(|&(k, n)| (k % (1 << width.min(16)), n)).collect();
                let want = expand(&runs);
                assert_eq!(decode(&hybrid(&runs, width), width, want.len()), want, "width {width}");
            }
        }
        // A long run costs its header and one value, whatever its length.
        assert_eq!(hybrid(&[(1, 171_456)], 1).len(), 4);
        // Alternation bit-packs: 1,000 rows at 2 bits take about 250 bytes, not 2 per row.
        assert!(hybrid(&(0..1000).map(|i| (i % 3, 1)).collect::<Vec<_>>(), 2).len() < 270);
    }

    /// A file of two row groups (300,000 rows) with coded keys of long runs, one key alternating
    /// row by row, and a float column, read back by two independent decoders: the parquet
    /// crate's (with its page index) and polars'.
    #[test]
    fn coded_columns_read_back_through_the_parquet_crate_and_polars() {
        use arrow::array::AsArray;
        use arrow::datatypes::UInt32Type;
        use parquet::arrow::arrow_reader::{ArrowReaderOptions, ParquetRecordBatchReaderBuilder};
        let rows = 300_000;
        let cases: Vec<String> = (0..40).map(|i| format!("case-{i:03}")).collect();
        let case_runs: Vec<(&str, usize)> = (0..rows / 7_500).map(|i| (cases[i % 40].as_str(), 7_500)).collect();
        let groups = ["front", "rear", "pusher"];
        let mut c = crate::output::write::columns::Columns::new();
        c.category_runs("case", case_runs.iter().copied())
            .category_runs("group", (0..rows).map(|i| (groups[i % 3], 1)))
            .dense("t_s", "s", (0..rows).map(|i| i as f64 * 0.1).collect());
        let bytes = Bytes::from(c.encode(&[], 1).unwrap());

        let options =
            ArrowReaderOptions::new().with_page_index_policy(parquet::file::metadata::PageIndexPolicy::Required);
        let builder = ParquetRecordBatchReaderBuilder::try_new_with_options(bytes.clone(), options).unwrap();
        assert_eq!(builder.metadata().num_row_groups(), 2);
        assert!(builder.metadata().offset_index().is_some());
        let (mut case, mut group, mut t) = (Vec::new(), Vec::new(), Vec::new());
        for batch in builder.build().unwrap() {
            let batch = batch.unwrap();
            let text = |i: usize| {
                let d = batch.column(i).as_dictionary::<UInt32Type>();
                let values = d.values().as_string::<i32>().clone();
                d.keys().iter().map(move |k| values.value(k.unwrap() as usize).to_string()).collect::<Vec<_>>()
            };
            case.extend(text(0));
            group.extend(text(1));
            t.extend(batch.column(2).as_primitive::<arrow::datatypes::Float32Type>().values().iter().copied());
        }
        assert_eq!(case.len(), rows);
        assert!(case.iter().enumerate().all(|(i, v)| *v == cases[(i / 7_500) % 40]));
        assert!(group.iter().enumerate().all(|(i, v)| *v == groups[i % 3]));
        assert!(t.iter().enumerate().all(|(i, &v)| v == (i as f64 * 0.1) as f32));

        use polars::prelude::*;
        let df = ParquetReader::new(std::io::Cursor::new(bytes.to_vec())).finish().unwrap();
        assert_eq!(df.height(), rows);
        let texts = |name: &str| {
            let s = df.column(name).unwrap().cast(&DataType::String).unwrap();
            s.str().unwrap().iter().map(|v| v.unwrap().to_string()).collect::<Vec<_>>()
        };
        assert_eq!(texts("case"), case);
        assert_eq!(texts("group"), group);
    }

    /// Columns of unequal lengths are refused, as an Arrow record batch refused them.
    #[test]
    fn a_coded_column_of_another_length_is_an_error_not_a_file() {
        let mut c = crate::output::write::columns::Columns::new();
        c.category_runs("case", [("a", 10)]).dense("t_s", "s", vec![0.0; 9]);
        let e = c.encode(&[], 1).unwrap_err().to_string();
        assert!(e.contains("t_s has 9 rows, the first 10"), "{e}");
    }

    #[test]
    fn runs_merge_and_slice_on_row_boundaries() {
        let c = Coded::from_runs([("a", 3), ("a", 2), ("b", 0), ("b", 4), ("a", 1)]);
        assert_eq!(c.dict, ["a", "b"]);
        assert_eq!(c.runs, [(0, 5), (1, 4), (0, 1)]);
        assert_eq!(c.rows(), 10);
        assert_eq!(c.slice(4, 3), [(0, 1), (1, 2)]);
        assert_eq!(c.slice(9, 1), [(0, 1)]);
        assert_eq!(bit_width(1), 1);
        assert_eq!(bit_width(2), 1);
        assert_eq!(bit_width(3), 2);
        assert_eq!(bit_width(256), 8);
        assert_eq!(bit_width(257), 9);
    }
}
