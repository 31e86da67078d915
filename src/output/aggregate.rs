//! Aggregation with polars over what a run wrote: the consolidated `summary.parquet` and
//! `segments.parquet`, and `fleet.parquet` (a row per aircraft x case x mission x landing with
//! range, energy share per segment, powers and the case's parameters). Reads only the part files
//! the manifests list, so shards aggregate to the same bytes as one run.

use super::manifest::{self, Manifest};
use super::parts::KINDS;
use crate::mission::plan::SegmentKind;
use polars::prelude::*;
use std::path::Path;

/// The fleet table of a run.
pub struct Fleet {
    pub frame: DataFrame,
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

/// Part files on disk, relative to `dir`.
fn on_disk(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for kind in KINDS {
        let Ok(folders) = std::fs::read_dir(dir.join(kind)) else { continue };
        for f in folders.filter_map(|e| e.ok()) {
            let Ok(files) = std::fs::read_dir(f.path()) else { continue };
            for p in files.filter_map(|e| e.ok()) {
                let name = p.file_name().to_string_lossy().to_string();
                if name.ends_with(".parquet") && !name.starts_with('.') {
                    out.push(format!("{kind}/{}/{name}", f.file_name().to_string_lossy()));
                }
            }
        }
    }
    out.sort();
    out
}

/// A lazy scan of one kind's parts with the aircraft column from the folder name.
fn scan(dir: &Path, manifests: &[Manifest], kind: &str) -> Result<Option<LazyFrame>, String> {
    let mut frames = Vec::new();
    for (id, parts) in listed(manifests, kind) {
        let paths: Vec<PlRefPath> =
            parts.iter().map(|p| PlRefPath::new(dir.join(p).to_string_lossy().to_string())).collect();
        // The aircraft comes from the folder name, added here: no hive inference from paths.
        let args = ScanArgsParquet {
            hive_options: HiveOptions { enabled: Some(false), ..Default::default() },
            ..Default::default()
        };
        let lf = LazyFrame::scan_parquet_files(paths.into_iter().collect(), args).map_err(err)?;
        frames.push(lf.with_column(lit(id).alias("aircraft")));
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

/// Moves `aircraft` to the front.
fn aircraft_first(df: &DataFrame) -> Result<DataFrame, String> {
    let mut names: Vec<String> = vec!["aircraft".into()];
    names.extend(df.get_column_names().iter().map(|s| s.to_string()).filter(|n| n != "aircraft"));
    df.select(names).map_err(err)
}

/// Writes a frame with the run's metadata and its columns' units, atomically.
fn write(df: &mut DataFrame, path: &Path, manifest: &Manifest) -> Result<(), String> {
    let meta = manifest.metadata(&units(df));
    super::columns::write_atomically(path, |f| {
        ParquetWriter::new(f)
            .with_compression(ParquetCompression::Zstd(None))
            .with_key_value_metadata(Some(KeyValueMetadata::from_static(meta)))
            .finish(df)
            .map(|_| ())
            .map_err(std::io::Error::other)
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

/// Checks the manifests against the files, consolidates and writes the aggregate outputs.
pub fn aggregate(dir: &Path) -> Result<Fleet, String> {
    let manifests = verified(dir)?;
    let keys = ["aircraft", "case", "case_index", "mission", "landing"];
    let order = SortMultipleOptions::default().with_maintain_order(true);
    let summary = scan(dir, &manifests, "summary")?.ok_or("the run wrote no summary parts")?;
    let mut summary =
        aircraft_first(&summary.sort(["case_index", "mission", "landing"], order.clone()).collect().map_err(err)?)?;
    let segments = scan(dir, &manifests, "segments")?;
    let mut segments = match segments {
        Some(s) => aircraft_first(
            &s.sort(["case_index", "mission", "landing", "segment_index"], order.clone()).collect().map_err(err)?,
        )?,
        None => DataFrame::empty(),
    };

    // Energy share per segment: segment energy over the mission's total.
    let mut shares: Vec<Expr> = Vec::new();
    for k in SegmentKind::ALL {
        shares.push(
            col("energy_kwh").filter(col("segment").eq(lit(k.name()))).sum().alias(format!("{}_energy_kwh", k.name())),
        );
    }
    let mut fleet = summary.clone().lazy();
    if segments.height() > 0 {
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
    let mut fleet = fleet.sort(["case_index", "mission", "landing"], order).collect().map_err(err)?;

    let m = &manifests[0];
    write(&mut summary, &dir.join("summary.parquet"), m)?;
    if segments.height() > 0 {
        write(&mut segments, &dir.join("segments.parquet"), m)?;
    }
    write(&mut fleet, &dir.join("fleet.parquet"), m)?;
    Ok(Fleet { frame: fleet, manifests })
}
