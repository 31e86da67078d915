//! Part files: each chunk of cases becomes, per aircraft, one Parquet file per output kind under
//! `<kind>/aircraft=<id>/part-<K>of<N>-<chunk>.parquet` (hive layout; the aircraft lives in the
//! folder name). The study says what the kinds are and builds their columns.

use super::columns::Columns;
use std::path::{Path, PathBuf};

/// Writes the parts of one shard: each chunk's tables, per aircraft and kind.
pub struct PartWriter {
    pub dir: PathBuf,
    pub shard: (usize, usize),
    chunk: usize,
    /// Files written, relative to `dir`, with their rows and sizes.
    pub written: Vec<super::manifest::Part>,
}

impl PartWriter {
    pub fn new(dir: &Path, shard: (usize, usize)) -> Self {
        PartWriter { dir: dir.to_path_buf(), shard, chunk: 0, written: Vec::new() }
    }

    /// Writes one encoded chunk (`encode`): for each aircraft, in the chunk's order, its files by
    /// kind.
    pub fn write_chunk(&mut self, parts: Vec<Encoded>) -> std::io::Result<()> {
        let name = format!("part-{}of{}-{:05}.parquet", self.shard.0, self.shard.1, self.chunk);
        for part in parts {
            let rel = format!("{}/aircraft={}/{name}", part.kind, part.aircraft);
            super::atomic::write_atomically(&self.dir.join(&rel), |f| std::io::Write::write_all(f, &part.bytes))?;
            self.written.push(super::manifest::Part {
                path: rel,
                rows: part.rows,
                bytes: part.bytes.len() as u64,
                blake3: Some(blake3::hash(&part.bytes).to_hex().to_string()),
            });
        }
        self.chunk += 1;
        Ok(())
    }
}

/// One part file, encoded and compressed, not yet written.
pub struct Encoded {
    pub aircraft: String,
    pub kind: &'static str,
    pub rows: u64,
    pub bytes: Vec<u8>,
}

/// Encodes a chunk's tables, per aircraft (in the chunk's order) and kind, at zstd level 1, all
/// files and their columns in parallel on the caller's rayon pool.
pub fn encode(
    tables: Vec<(String, Vec<(&'static str, Columns)>)>,
    metadata: &[(String, String)],
) -> std::io::Result<Vec<Encoded>> {
    use rayon::prelude::*;
    let files: Vec<(String, &'static str, Columns)> =
        tables.into_iter().flat_map(|(id, kinds)| kinds.into_iter().map(move |(k, c)| (id.clone(), k, c))).collect();
    files
        .into_par_iter()
        .map(|(aircraft, kind, cols)| {
            let bytes = cols.encode(metadata, 1)?;
            Ok(Encoded { aircraft, kind, rows: cols.rows() as u64, bytes })
        })
        .collect()
}
