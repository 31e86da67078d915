//! Shard manifests: `_manifest/shard-<K>of<N>.toml`, written last by each shard, list its part
//! files. Aggregation trusts only a complete, consistent set of them.

use crate::pipeline::{Plan, RunSettings};
use serde::{Deserialize, Deserializer, Serialize};
use std::path::Path;

pub const DIR: &str = "_manifest";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// The study that wrote the parts (`missions` for folders written before studies were named).
    #[serde(default = "missions")]
    pub study: String,
    pub shard: usize,
    pub shards: usize,
    pub run: String,
    pub version: String,
    pub pipeline: String,
    pub pipeline_sha256: String,
    pub catalog_sha256: String,
    /// What two runs must share to be compared (a `key=value,...` text in earlier versions).
    #[serde(deserialize_with = "settings")]
    pub settings: RunSettings,
    pub cases: usize,
    pub failed: usize,
    pub parts: Vec<Part>,
}

fn missions() -> String {
    "missions".into()
}

/// A manifest's settings: a table, or the text of earlier versions.
fn settings<'de, D: Deserializer<'de>>(d: D) -> Result<RunSettings, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Written {
        Table(RunSettings),
        Text(String),
    }
    match Written::deserialize(d)? {
        Written::Table(s) => Ok(s),
        Written::Text(t) => RunSettings::from_text(&t).map_err(serde::de::Error::custom),
    }
}

/// A part file as written: `aggregate` checks each against the file on disk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Part {
    /// Relative to the run's folder.
    pub path: String,
    pub rows: u64,
    pub bytes: u64,
    /// The file's BLAKE3 hash (absent in manifests of earlier versions): a part swapped for
    /// another of the same size is told apart by it. BLAKE3, not SHA-256: as collision-resistant,
    /// and some 20 times faster without SHA instructions (SHA-256 ran at 137 MB/s on the 2-core
    /// VM, 40 % of a traced `fleet-sweep`'s time to write and verify its parts).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub blake3: Option<String>,
}

impl Manifest {
    /// The manifest of shard `shard` of `shards` of a run of `plan` by the study `study`, before
    /// its cases and parts are counted.
    pub fn of(plan: &Plan, study: &str, (shard, shards): (usize, usize)) -> Manifest {
        Manifest {
            study: study.into(),
            shard,
            shards,
            run: plan.name.clone(),
            version: env!("CARGO_PKG_VERSION").into(),
            // The file name only: shards started from another folder still aggregate to the same bytes.
            pipeline: plan
                .path
                .file_name()
                .map_or_else(|| plan.path.display().to_string(), |n| n.to_string_lossy().to_string()),
            pipeline_sha256: plan.sha256.clone(),
            catalog_sha256: plan.catalog_hashes(),
            settings: plan.run_settings(),
            cases: 0,
            failed: 0,
            parts: Vec::new(),
        }
    }

    pub fn file_name(shard: usize, shards: usize) -> String {
        format!("shard-{shard}of{shards}.toml")
    }

    /// Writes the manifest into `dir/_manifest/` atomically.
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        let text = toml::to_string(self).map_err(std::io::Error::other)?;
        let path = dir.join(DIR).join(Self::file_name(self.shard, self.shards));
        super::atomic::write_atomically(&path, |f| std::io::Write::write_all(f, text.as_bytes()))
    }

    /// Key-value metadata that every output derived from this run carries (no shard detail).
    pub fn metadata(&self, units: &str) -> Vec<(String, String)> {
        vec![
            ("evtol.version".into(), self.version.clone()),
            ("evtol.study".into(), self.study.clone()),
            ("evtol.run".into(), self.run.clone()),
            ("evtol.pipeline".into(), self.pipeline.clone()),
            ("evtol.pipeline_sha256".into(), self.pipeline_sha256.clone()),
            ("evtol.catalog_sha256".into(), self.catalog_sha256.clone()),
            ("evtol.settings".into(), self.settings.to_string()),
            ("evtol.units".into(), units.to_string()),
            ("evtol.power_basis".into(), power_basis_note(&self.settings)),
        ]
    }
}

/// The basis of every power and energy column, in words.
pub fn power_basis_note(settings: &RunSettings) -> String {
    let b = settings.power_basis;
    format!(
        "{}: every power (_kw) and energy (_kwh) column is drawn power, {}, except the *_rotor_power_kw \
         columns and the rotors table's power_kw, induced_kw, profile_kw and motion_kw, which are rotor shaft power",
        b.name(),
        b.describe()
    )
}

/// Reads every manifest in `dir` and checks that they make one complete run: one manifest per
/// shard (its file named for it), all of the same run, pipeline, catalog, settings and version,
/// no part listed twice, no shard missing.
pub fn read_complete(dir: &Path) -> Result<Vec<Manifest>, String> {
    let mdir = dir.join(DIR);
    let entries = std::fs::read_dir(&mdir)
        .map_err(|e| format!("{}: no manifests ({e}): is this a run's output folder?", mdir.display()))?;
    let mut manifests: Vec<(std::path::PathBuf, Manifest)> = Vec::new();
    for e in entries.filter_map(|e| e.ok()) {
        let p = e.path();
        let name = e.file_name().to_string_lossy().into_owned();
        // Hidden files are a shard's manifest being written.
        if name.starts_with('.') {
            continue;
        }
        if p.extension().is_none_or(|x| x != "toml") {
            return Err(format!("{}: not a manifest; only shard-<K>of<N>.toml belong in {DIR}/", p.display()));
        }
        let text = std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
        let m: Manifest = toml::from_str(&text).map_err(|e| format!("{}: {}", p.display(), e.message()))?;
        if name != Manifest::file_name(m.shard, m.shards) {
            return Err(format!(
                "{}: holds the manifest of shard {}/{}, which belongs in {}: a copy or a conflicting manifest",
                p.display(),
                m.shard,
                m.shards,
                Manifest::file_name(m.shard, m.shards)
            ));
        }
        manifests.push((p, m));
    }
    manifests.sort_by_key(|(_, m)| (m.shards, m.shard));
    let (first_path, first) = manifests.first().ok_or_else(|| format!("{}: no manifests", mdir.display()))?.clone();
    let mut listed: std::collections::HashMap<&str, &Path> = Default::default();
    for (p, m) in &manifests {
        if m.shards != first.shards {
            return Err(format!(
                "{}: manifests of {} and {} shards are mixed ({} and {})",
                mdir.display(),
                first.shards,
                m.shards,
                first_path.display(),
                p.display()
            ));
        }
        let differs = [
            ("run", m.run != first.run),
            ("pipeline", m.pipeline_sha256 != first.pipeline_sha256),
            ("catalog", m.catalog_sha256 != first.catalog_sha256),
            ("settings", m.settings != first.settings),
            ("version", m.version != first.version),
        ];
        if let Some((what, _)) = differs.iter().find(|(_, d)| *d) {
            return Err(format!(
                "{}: shard {} ran another {what} than shard {} ({})",
                p.display(),
                m.shard,
                first.shard,
                first_path.display()
            ));
        }
        for part in &m.parts {
            if let Some(other) = listed.insert(part.path.as_str(), p) {
                return Err(format!("{}: lists {}, which {} lists too", p.display(), part.path, other.display()));
            }
        }
    }
    let missing: Vec<String> = (1..=first.shards)
        .filter(|k| !manifests.iter().any(|(_, m)| m.shard == *k))
        .map(|k| format!("{k}/{}", first.shards))
        .collect();
    if !missing.is_empty() {
        return Err(format!("{}: shards not finished: {}", mdir.display(), missing.join(", ")));
    }
    Ok(manifests.into_iter().map(|(_, m)| m).collect())
}

/// Checks one listed part against the file on disk: its size, a readable Parquet footer, its
/// row count, and the pipeline and catalog hashes it carries against the manifest's.
pub fn verify_part(dir: &Path, m: &Manifest, part: &Part) -> Result<(), String> {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let path = dir.join(&part.path);
    let shown = path.display();
    let file = std::fs::File::open(&path).map_err(|e| format!("{shown}: {e}"))?;
    let bytes = file.metadata().map_err(|e| format!("{shown}: {e}"))?.len();
    let listed_in = Manifest::file_name(m.shard, m.shards);
    if bytes != part.bytes {
        return Err(format!(
            "{shown}: {bytes} bytes where {DIR}/{listed_in} lists {}: truncated or replaced",
            part.bytes
        ));
    }
    if let Some(want) = &part.blake3 {
        let mut hasher = blake3::Hasher::new();
        let whole = std::fs::File::open(&path).map_err(|e| format!("{shown}: {e}"))?;
        hasher.update_reader(whole).map_err(|e| format!("{shown}: {e}"))?;
        let have = hasher.finalize().to_hex().to_string();
        if have != *want {
            return Err(format!(
                "{shown}: its content is not the part {DIR}/{listed_in} lists (BLAKE3 {} where it lists {}): \
                 replaced or swapped with another part; run the shard again",
                &have[..12],
                &want[..want.len().min(12)]
            ));
        }
    }
    let reader = SerializedFileReader::new(file).map_err(|e| format!("{shown}: not a readable Parquet file: {e}"))?;
    let meta = reader.metadata().file_metadata();
    if meta.num_rows() as u64 != part.rows {
        return Err(format!("{shown}: {} rows where {DIR}/{listed_in} lists {}", meta.num_rows(), part.rows));
    }
    let kv = |key: &str| {
        meta.key_value_metadata()
            .and_then(|kv| kv.iter().find(|k| k.key == key))
            .and_then(|k| k.value.clone())
            .unwrap_or_default()
    };
    for (key, want) in [("evtol.pipeline_sha256", &m.pipeline_sha256), ("evtol.catalog_sha256", &m.catalog_sha256)] {
        if kv(key) != *want {
            return Err(format!("{shown}: written by another run ({key} differs from {DIR}/{listed_in})"));
        }
    }
    Ok(())
}

/// A Parquet file's key-value metadata (None: not a readable Parquet file).
pub fn metadata_of(path: &Path) -> Option<Vec<(String, String)>> {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let reader = SerializedFileReader::new(std::fs::File::open(path).ok()?).ok()?;
    let kv = reader.metadata().file_metadata().key_value_metadata().cloned().unwrap_or_default();
    Some(kv.into_iter().map(|k| (k.key, k.value.unwrap_or_default())).collect())
}
