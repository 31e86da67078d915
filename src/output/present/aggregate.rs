//! Aggregation with polars over what a run wrote: the consolidated `summary.parquet` and
//! `segments.parquet`, and `fleet.parquet` (a row per aircraft x case x mission x landing with
//! range, energy share per segment, powers and the case's parameters). Reads only the part files
//! the manifests list, so shards aggregate to the same bytes as one run.

use crate::output::write::manifest::{self, Manifest};
use crate::vocab::SegmentKind;
use polars::prelude::*;
use std::path::Path;

/// What a person is shown of a run's fleet table (gathered as it was written).
pub struct Fleet {
    pub shown: super::table::Shown,
    pub manifests: Vec<Manifest>,
}

fn err(e: impl std::fmt::Display) -> String {
    format!("aggregation: {e}")
}

/// Parts of one kind listed by the manifests, grouped by aircraft folder, in name order.
fn listed(manifests: &[Manifest], kind: &str) -> Vec<(String, Vec<String>)> {
    let mut by: std::collections::BTreeMap<String, Vec<String>> = Default::default();
    for m in manifests {
        for p in m.parts.iter().map(|p| &p.path).filter(|p| p.starts_with(&format!("{kind}/"))) {
            let folder = p.split('/').nth(1).unwrap_or("");
            let id = folder.strip_prefix("aircraft=").unwrap_or(folder).to_string();
            by.entry(id).or_default().push(p.clone());
        }
    }
    by.into_iter()
        .map(|(id, mut v)| {
            v.sort();
            (id, v)
        })
        .collect()
}

/// Part files on disk, relative to `dir`: every `<kind>/aircraft=<id>/*.parquet`, whichever
/// study wrote them.
fn on_disk(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let Ok(kinds) = std::fs::read_dir(dir) else { return out };
    for kind in kinds.filter_map(|e| e.ok()).filter(|e| e.path().is_dir()) {
        let kind = kind.file_name().to_string_lossy().to_string();
        let Ok(folders) = std::fs::read_dir(dir.join(&kind)) else { continue };
        for f in folders.filter_map(|e| e.ok()) {
            let folder = f.file_name().to_string_lossy().to_string();
            if !folder.starts_with("aircraft=") {
                continue;
            }
            let Ok(files) = std::fs::read_dir(f.path()) else { continue };
            for p in files.filter_map(|e| e.ok()) {
                let name = p.file_name().to_string_lossy().to_string();
                if name.ends_with(".parquet") && !name.starts_with('.') {
                    out.push(format!("{kind}/{folder}/{name}"));
                }
            }
        }
    }
    out.sort();
    out
}

/// A lazy scan of one kind's parts with the aircraft column from the folder name.
fn scan(dir: &Path, manifests: &[Manifest], kind: &str) -> Result<Option<LazyFrame>, String> {
    scan_groups(dir, &listed(manifests, kind))
}

/// A lazy scan of parts grouped by aircraft, with the aircraft column from the group's id.
fn scan_groups(dir: &Path, groups: &[(String, Vec<String>)]) -> Result<Option<LazyFrame>, String> {
    let mut frames = Vec::new();
    for (id, parts) in groups {
        let paths: Vec<PlRefPath> =
            parts.iter().map(|p| PlRefPath::new(dir.join(p).to_string_lossy().to_string())).collect();
        // The aircraft comes from the folder name, added here: no hive inference from paths.
        let args = ScanArgsParquet {
            hive_options: HiveOptions { enabled: Some(false), ..Default::default() },
            ..Default::default()
        };
        let lf = LazyFrame::scan_parquet_files(paths.into_iter().collect(), args).map_err(err)?;
        frames.push(lf.with_column(lit(id.clone()).alias("aircraft")));
    }
    if frames.is_empty() {
        return Ok(None);
    }
    Ok(Some(concat(frames, UnionArgs::default()).map_err(err)?))
}

/// A text column of a frame, nulls as "" (an error says `what` and why).
pub fn texts(df: &DataFrame, name: &str, what: &str) -> Result<Vec<String>, String> {
    let c = df.column(name).and_then(|c| c.str().cloned()).map_err(|e| format!("{what}: {e}"))?;
    Ok(c.iter().map(|v| v.unwrap_or("").to_string()).collect())
}

/// A float column of a frame, nulls as NaN (an error says `what` and why).
pub fn floats(df: &DataFrame, name: &str, what: &str) -> Result<Vec<f64>, String> {
    let c = df.column(name).and_then(|c| c.f64().cloned()).map_err(|e| format!("{what}: {e}"))?;
    Ok(c.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
}

/// A boolean column of a frame, nulls as false (an error says `what` and why).
pub fn bools(df: &DataFrame, name: &str, what: &str) -> Result<Vec<bool>, String> {
    let c = df.column(name).and_then(|c| c.bool().cloned()).map_err(|e| format!("{what}: {e}"))?;
    Ok(c.iter().map(|v| v.unwrap_or(false)).collect())
}

/// Moves `aircraft` to the front.
fn aircraft_first(df: &DataFrame) -> Result<DataFrame, String> {
    let mut names: Vec<String> = vec!["aircraft".into()];
    names.extend(df.get_column_names().iter().map(|s| s.to_string()).filter(|n| n != "aircraft"));
    df.select(names).map_err(err)
}

/// A Parquet writer of the consolidated tables: zstd, the run's metadata and the columns' units.
fn parquet_writer<W: std::io::Write>(out: W, df: &DataFrame, manifest: &Manifest) -> ParquetWriter<W> {
    let meta = KeyValueMetadata::from_static(manifest.metadata(&units(df)));
    ParquetWriter::new(out).with_compression(ParquetCompression::Zstd(None)).with_key_value_metadata(Some(meta))
}

/// Writes a frame with the run's metadata and its columns' units, atomically.
fn write(df: &mut DataFrame, path: &Path, manifest: &Manifest) -> Result<(), String> {
    crate::output::write::atomic::write_atomically(path, |f| {
        parquet_writer(f, df, manifest).finish(df).map(|_| ()).map_err(std::io::Error::other)
    })
    .map_err(|e| format!("{}: {e}", path.display()))
}

/// Units of the consolidated columns (`evtol.units`).
fn units(df: &DataFrame) -> String {
    df.get_column_names().iter().filter_map(|n| unit_of(n).map(|u| format!("{n}={u}"))).collect::<Vec<_>>().join(",")
}

/// A column's unit, from the naming convention: the suffix is the unit.
pub fn unit_of(name: &str) -> Option<&'static str> {
    [
        ("_kwh", "kWh"),
        ("_kw", "kW"),
        ("_km", "km"),
        ("_m", "m"),
        ("_s", "s"),
        ("_mps", "m/s"),
        ("_share", "1"),
        ("_kg", "kg"),
        ("_deg", "deg"),
        ("_n", "N"),
    ]
    .iter()
    .find(|(suffix, _)| name.ends_with(suffix))
    .map(|(_, u)| *u)
}

/// The complete manifests of a finished run, checked against the files on disk: no part file
/// that no manifest lists, none missing, each as its manifest says it was written.
pub fn verified(dir: &Path) -> Result<Vec<Manifest>, String> {
    let manifests = manifest::read_complete(dir)?;
    let mut listed_all: Vec<String> = manifests.iter().flat_map(|m| m.parts.iter().map(|p| p.path.clone())).collect();
    listed_all.sort();
    let disk = on_disk(dir);
    let stray: Vec<&String> = disk.iter().filter(|p| listed_all.binary_search(p).is_err()).collect();
    if let Some(p) = stray.first() {
        return Err(format!(
            "{}: {} part files belong to no finished shard (first: {p}); remove them or rerun",
            dir.display(),
            stray.len()
        ));
    }
    let absent: Vec<&String> = listed_all.iter().filter(|p| disk.binary_search(p).is_err()).collect();
    if let Some(p) = absent.first() {
        return Err(format!("{}: {} listed part files are missing (first: {p})", dir.display(), absent.len()));
    }
    // Every listed part as its manifest says it was written, before polars reads any.
    {
        use rayon::prelude::*;
        let all: Vec<(&Manifest, &manifest::Part)> =
            manifests.iter().flat_map(|m| m.parts.iter().map(move |p| (m, p))).collect();
        all.par_iter().try_for_each(|(m, p)| manifest::verify_part(dir, m, p))?;
    }
    Ok(manifests)
}

/// One kind's parts consolidated into `<kind>.parquet`, `aircraft` first, sorted by `by`
/// (ties in part order); None if the run wrote none.
pub fn consolidate_kind(
    dir: &Path,
    manifests: &[Manifest],
    kind: &str,
    by: &[&str],
) -> Result<Option<DataFrame>, String> {
    let Some(lf) = scan(dir, manifests, kind)? else { return Ok(None) };
    let order = SortMultipleOptions::default().with_maintain_order(true);
    let mut df = aircraft_first(&lf.sort(by.to_vec(), order).collect().map_err(err)?)?;
    write(&mut df, &dir.join(format!("{kind}.parquet")), &manifests[0])?;
    Ok(Some(df))
}

/// Rows per row group of the consolidated tables: fixed, so that their bytes do not depend on
/// how the run was chunked, sharded or threaded.
const ROW_GROUP: usize = 32_768;

/// Part files grouped by aircraft: (aircraft id, paths in name order).
type Groups = Vec<(String, Vec<String>)>;

/// The chunk number J of a part file `part-KofN-JJJJJ.parquet`.
fn chunk_of(path: &str) -> Option<u64> {
    path.rsplit('/').next()?.strip_suffix(".parquet")?.rsplit('-').next()?.parse().ok()
}

/// Rows of the first kind (summary) a generation gathers, at least, from consecutive chunk
/// numbers: polars' per-query and per-file costs dominate a generation of a few rows (the
/// 8-case chunks of a traced run), and a bound keeps the memory flat.
const GENERATION_ROWS: u64 = 8_192;

/// The parts of `kinds` in generations of consecutive chunk numbers: chunk J of every shard
/// holds the cases J x C .. (J + 1) x C of that shard's strided share, so together the cases
/// J x C x N .. (J + 1) x C x N of the run, disjoint from every other chunk number's, and so
/// are runs of consecutive chunk numbers (`aggregate` checks it as it goes). A generation ends
/// once it holds `GENERATION_ROWS` rows of the first kind.
fn generations(manifests: &[Manifest], kinds: &[&str]) -> Result<Vec<Vec<Groups>>, String> {
    let rows: std::collections::HashMap<&str, u64> =
        manifests.iter().flat_map(|m| m.parts.iter().map(|p| (p.path.as_str(), p.rows))).collect();
    let mut by: std::collections::BTreeMap<u64, Vec<Groups>> = Default::default();
    for (k, kind) in kinds.iter().enumerate() {
        for (id, parts) in listed(manifests, kind) {
            for p in parts {
                let j = chunk_of(&p).ok_or_else(|| format!("{p}: not a part file's name (part-KofN-J.parquet)"))?;
                let g = by.entry(j).or_insert_with(|| vec![Vec::new(); kinds.len()]);
                match g[k].last_mut() {
                    Some((last, v)) if *last == id => v.push(p),
                    _ => g[k].push((id.clone(), vec![p])),
                }
            }
        }
    }
    let mut out: Vec<Vec<Groups>> = Vec::new();
    let mut held = u64::MAX;
    for g in by.into_values() {
        let n: u64 =
            g[0].iter().flat_map(|(_, ps)| ps.iter()).map(|p| rows.get(p.as_str()).copied().unwrap_or(0)).sum();
        match out.last_mut() {
            Some(last) if held < GENERATION_ROWS => {
                for (k, groups) in g.into_iter().enumerate() {
                    for (id, paths) in groups {
                        match last[k].iter_mut().find(|(i, _)| *i == id) {
                            Some((_, v)) => v.extend(paths),
                            None => last[k].push((id, paths)),
                        }
                    }
                }
                held += n;
            }
            _ => {
                out.push(g);
                held = n;
            }
        }
    }
    Ok(out)
}

/// A Parquet file written a row group of `group` rows at a time (`ROW_GROUP`), whatever the
/// sizes of the frames pushed.
struct Sink<'m, W: std::io::Write> {
    writer: Option<polars::io::parquet::write::BatchedWriter<W>>,
    out: Option<W>,
    manifest: &'m Manifest,
    pending: Option<DataFrame>,
    rows: usize,
    group: usize,
}

impl<'m, W: std::io::Write> Sink<'m, W> {
    fn new(out: W, manifest: &'m Manifest) -> Self {
        Sink { writer: None, out: Some(out), manifest, pending: None, rows: 0, group: ROW_GROUP }
    }

    fn push(&mut self, df: DataFrame) -> Result<(), String> {
        self.rows += df.height();
        let mut all = match self.pending.take() {
            Some(mut p) => {
                p.vstack_mut(&df).map_err(err)?;
                p
            }
            None => df,
        };
        while all.height() >= self.group {
            let rest = all.slice(self.group as i64, all.height() - self.group);
            self.write(all.slice(0, self.group))?;
            all = rest;
        }
        self.pending = Some(all);
        Ok(())
    }

    fn write(&mut self, mut df: DataFrame) -> Result<(), String> {
        df.rechunk_mut_par();
        if self.writer.is_none() {
            let out = self.out.take().ok_or("aggregation: the writer is gone")?;
            let w = parquet_writer(out, &df, self.manifest).batched(df.schema()).map_err(err)?;
            self.writer = Some(w);
        }
        self.writer.as_mut().map(|w| w.write_batch(&df)).transpose().map_err(err)?;
        Ok(())
    }

    /// Writes what is pending and the footer; returns the rows written.
    fn finish(mut self) -> Result<usize, String> {
        if let Some(p) = self.pending.take().filter(|p| p.height() > 0 || self.writer.is_none()) {
            self.write(p)?;
        }
        if let Some(w) = &self.writer {
            w.finish().map_err(err)?;
        }
        Ok(self.rows)
    }
}

/// The fleet rows of a set of cases: their summary rows with each segment's energy share (its
/// energy over the mission's total) from their segment rows.
fn fleet_rows(summary: &DataFrame, segments: Option<&DataFrame>) -> Result<DataFrame, String> {
    let keys = ["aircraft", "case", "case_index", "mission", "landing"];
    let order = SortMultipleOptions::default().with_maintain_order(true);
    let mut fleet = summary.clone().lazy();
    if let Some(segments) = segments {
        let mut shares: Vec<Expr> = Vec::new();
        for k in SegmentKind::ALL {
            shares.push(
                col("energy_kwh")
                    .filter(col("segment").eq(lit(k.name())))
                    .sum()
                    .alias(format!("{}_energy_kwh", k.name())),
            );
        }
        let per = segments.clone().lazy().group_by(keys.iter().map(|k| col(*k)).collect::<Vec<_>>()).agg(shares);
        fleet = fleet.join(
            per,
            keys.iter().map(|k| col(*k)).collect::<Vec<_>>(),
            keys.iter().map(|k| col(*k)).collect::<Vec<_>>(),
            JoinArgs { nulls_equal: true, maintain_order: MaintainOrderJoin::Left, ..JoinArgs::new(JoinType::Left) },
        );
        let share_cols: Vec<Expr> = SegmentKind::ALL
            .iter()
            .map(|k| {
                (col(format!("{}_energy_kwh", k.name())) / col("total_energy_kwh"))
                    .alias(format!("{}_energy_share", k.name()))
            })
            .collect();
        fleet = fleet.with_columns(share_cols);
        fleet = fleet.drop(by_name(SegmentKind::ALL.iter().map(|k| format!("{}_energy_kwh", k.name())), true, false));
    }
    fleet.sort(["case_index", "mission", "landing"], order).collect().map_err(err)
}

/// One generation's parts of a kind, read, `aircraft` first, sorted by `by` (ties in part order).
fn read_sorted(dir: &Path, groups: &[(String, Vec<String>)], by: &[&str]) -> Result<Option<DataFrame>, String> {
    let Some(lf) = scan_groups(dir, groups)? else { return Ok(None) };
    let order = SortMultipleOptions::default().with_maintain_order(true);
    Ok(Some(aircraft_first(&lf.sort(by.to_vec(), order).collect().map_err(err)?)?))
}

/// Consolidates one kind's parts into `<kind>.parquet` streamed, a generation of chunk numbers
/// at a time (each sorted by `by`: a chunk number's cases follow those of the one before, so the
/// whole is in case order), handing each generation's frame to `each` before it is written.
/// The rows written, or None where the run wrote no part of the kind. At most a generation and a
/// row group in memory, however many rows the table has.
pub fn consolidate_streamed(
    dir: &Path,
    manifests: &[Manifest],
    kind: &str,
    by: &[&str],
    each: &mut dyn FnMut(&DataFrame) -> Result<(), String>,
) -> Result<Option<usize>, String> {
    let gens = generations(manifests, &[kind])?;
    if gens.iter().all(|g| g[0].is_empty()) {
        return Ok(None);
    }
    let path = dir.join(format!("{kind}.parquet"));
    let mut rows = 0;
    crate::output::write::atomic::write_atomically(&path, |f| {
        let stream = || -> Result<usize, String> {
            let mut sink = Sink::new(f, &manifests[0]);
            for g in &gens {
                let Some(df) = read_sorted(dir, &g[0], by)? else { continue };
                each(&df)?;
                sink.push(df)?;
            }
            sink.finish()
        };
        rows = stream().map_err(std::io::Error::other)?;
        Ok(())
    })
    .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(Some(rows))
}

/// Checks the manifests against the files, consolidates and writes the aggregate outputs:
/// `summary.parquet`, `segments.parquet` and `fleet.parquet`, streamed a chunk number at a time
/// (at most the run's shards x one chunk of cases in memory, however many cases the run has).
pub fn aggregate(dir: &Path) -> Result<Fleet, String> {
    let manifests = verified(dir)?;
    let gens = generations(&manifests, &["summary", "segments"])?;
    if gens.iter().all(|g| g[0].is_empty()) {
        return Err("the run wrote no summary parts".into());
    }
    let with_segments = gens.iter().any(|g| !g[1].is_empty());
    let m = &manifests[0];
    let mut shown = super::table::Shown::default();
    let file = |name: &str| dir.join(name);
    let mut stream = |summary: &mut std::io::BufWriter<std::fs::File>,
                      segments: Option<&mut std::io::BufWriter<std::fs::File>>,
                      fleet: &mut std::io::BufWriter<std::fs::File>|
     -> Result<(), String> {
        let mut sinks = (Sink::new(summary, m), segments.map(|s| Sink::new(s, m)), Sink::new(fleet, m));
        let mut last: Option<i64> = None;
        for g in &gens {
            let Some(summary) = read_sorted(dir, &g[0], &["case_index", "mission", "landing"])? else { continue };
            let segments = read_sorted(dir, &g[1], &["case_index", "mission", "landing", "segment_index"])?;
            let index = summary.column("case_index").and_then(|c| c.cast(&DataType::Int64)).map_err(err)?;
            let index = index.i64().map_err(err)?;
            if let (Some(prev), Some(first)) = (last, index.first()) {
                if first <= prev {
                    return Err(format!(
                        "{}: the part files' cases are not in chunk order (case index {first} after {prev})",
                        dir.display()
                    ));
                }
            }
            last = index.last().or(last);
            let fleet = fleet_rows(&summary, segments.as_ref())?;
            sinks.0.push(summary)?;
            if let (Some(sink), Some(s)) = (sinks.1.as_mut(), segments) {
                sink.push(s)?;
            }
            let fleet = aircraft_first(&fleet)?;
            shown.add(&fleet)?;
            sinks.2.push(fleet)?;
        }
        sinks.0.finish()?;
        if let Some(s) = sinks.1 {
            s.finish()?;
        }
        sinks.2.finish()?;
        Ok(())
    };
    let io = |e: String| std::io::Error::other(e);
    let paths = (file("summary.parquet"), file("segments.parquet"), file("fleet.parquet"));
    crate::output::write::atomic::write_atomically(&paths.0, |s| {
        crate::output::write::atomic::write_atomically(&paths.2, |f| {
            if with_segments {
                crate::output::write::atomic::write_atomically(&paths.1, |g| stream(s, Some(g), f).map_err(io))
            } else {
                stream(s, None, f).map_err(io)
            }
        })
    })
    .map_err(|e| format!("{}: {e}", dir.display()))?;
    Ok(Fleet { shown, manifests })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_part_names_its_chunk() {
        assert_eq!(chunk_of("summary/aircraft=a/part-2of4-00017.parquet"), Some(17));
        assert_eq!(chunk_of("summary/aircraft=a/part-1of1-00000.parquet"), Some(0));
        assert_eq!(chunk_of("summary/aircraft=a/notes.txt"), None);
    }

    #[test]
    fn a_sink_writes_row_groups_of_its_size_whatever_the_frames_pushed() {
        let m = Manifest {
            study: "mission".into(),
            shard: 1,
            shards: 1,
            run: "t".into(),
            version: "0".into(),
            pipeline: "t.toml".into(),
            pipeline_sha256: String::new(),
            catalog_sha256: String::new(),
            settings: crate::pipeline::RunSettings::from_text("dt_s=0.1").unwrap(),
            cases: 0,
            failed: 0,
            parts: Vec::new(),
        };
        // 3 + 11 + 0 + 7 + 4 = 25 rows in groups of 10: 10, 10, 5, in order.
        let mut bytes = Vec::new();
        let mut sink = Sink { group: 10, ..Sink::new(&mut bytes, &m) };
        let mut next = 0i64;
        for n in [3, 11, 0, 7, 4] {
            let v: Vec<i64> = (next..next + n).collect();
            next += n;
            sink.push(DataFrame::new(n as usize, vec![Column::new("case_index".into(), v)]).unwrap()).unwrap();
        }
        assert_eq!(sink.finish().unwrap(), 25);
        let back = ParquetReader::new(std::io::Cursor::new(bytes.clone())).finish().unwrap();
        let got: Vec<i64> = back.column("case_index").unwrap().i64().unwrap().into_no_null_iter().collect();
        assert_eq!(got, (0..25).collect::<Vec<_>>());
        let mut reader = ParquetReader::new(std::io::Cursor::new(bytes));
        let groups: Vec<usize> = reader.get_metadata().unwrap().row_groups.iter().map(|g| g.num_rows()).collect();
        assert_eq!(groups, vec![10, 10, 5]);
    }
}
