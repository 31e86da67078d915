//! Shard manifests: `_manifest/shard-<K>of<N>.toml`, written last by each shard, list its part
//! files. Aggregation trusts only a complete, consistent set of them.

use serde::{Deserialize, Serialize};
use std::path::Path;

pub const DIR: &str = "_manifest";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    pub shard: usize,
    pub shards: usize,
    pub run: String,
    pub version: String,
    pub pipeline: String,
    pub pipeline_sha256: String,
    pub catalog_sha256: String,
    pub settings: String,
    pub cases: usize,
    pub failed: usize,
    pub parts: Vec<String>,
}

impl Manifest {
    pub fn file_name(shard: usize, shards: usize) -> String {
        format!("shard-{shard}of{shards}.toml")
    }

    /// Writes the manifest into `dir/_manifest/` atomically.
    pub fn write(&self, dir: &Path) -> std::io::Result<()> {
        let text = toml::to_string(self).map_err(std::io::Error::other)?;
        let path = dir.join(DIR).join(Self::file_name(self.shard, self.shards));
        super::columns::write_atomically(&path, |f| std::io::Write::write_all(f, text.as_bytes()))
    }

    /// Key-value metadata that every output derived from this run carries (no shard detail).
    pub fn metadata(&self, units: &str) -> Vec<(String, String)> {
        vec![
            ("evtol.version".into(), self.version.clone()),
            ("evtol.run".into(), self.run.clone()),
            ("evtol.pipeline".into(), self.pipeline.clone()),
            ("evtol.pipeline_sha256".into(), self.pipeline_sha256.clone()),
            ("evtol.catalog_sha256".into(), self.catalog_sha256.clone()),
            ("evtol.settings".into(), self.settings.clone()),
            ("evtol.units".into(), units.to_string()),
        ]
    }
}

/// Reads every manifest in `dir` and checks that they make one complete run.
pub fn read_complete(dir: &Path) -> Result<Vec<Manifest>, String> {
    let mdir = dir.join(DIR);
    let entries = std::fs::read_dir(&mdir)
        .map_err(|e| format!("{}: no manifests ({e}): is this a run's output folder?", mdir.display()))?;
    let mut manifests = Vec::new();
    for e in entries.filter_map(|e| e.ok()) {
        let p = e.path();
        if p.extension().is_some_and(|x| x == "toml") {
            let text = std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
            let m: Manifest = toml::from_str(&text).map_err(|e| format!("{}: {}", p.display(), e.message()))?;
            manifests.push(m);
        }
    }
    manifests.sort_by_key(|m| (m.shards, m.shard));
    let first = manifests.first().ok_or_else(|| format!("{}: no manifests", mdir.display()))?.clone();
    for m in &manifests {
        if m.shards != first.shards {
            return Err(format!("{}: manifests of {} and {} shards are mixed", mdir.display(), first.shards, m.shards));
        }
        if m.pipeline_sha256 != first.pipeline_sha256
            || m.catalog_sha256 != first.catalog_sha256
            || m.settings != first.settings
            || m.version != first.version
        {
            return Err(format!(
                "{}: shard {} ran another pipeline, catalog, settings or version than shard {}",
                mdir.display(),
                m.shard,
                first.shard
            ));
        }
    }
    let missing: Vec<String> = (1..=first.shards)
        .filter(|k| !manifests.iter().any(|m| m.shard == *k))
        .map(|k| format!("{k}/{}", first.shards))
        .collect();
    if !missing.is_empty() {
        return Err(format!("{}: shards not finished: {}", mdir.display(), missing.join(", ")));
    }
    Ok(manifests)
}
