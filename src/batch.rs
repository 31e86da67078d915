//! The batch job: a plan's cases (or one shard of them) evaluated chunk by chunk, each chunk
//! written as part files by a writer thread while the next is computed, then a manifest, then
//! (for a whole run) the polars aggregation. A whole run is staged in a hidden folder and moved
//! into place only when complete, so a run killed at any moment leaves the previous outputs whole.

use crate::output::manifest::Manifest;
use crate::output::parts::PartWriter;
use crate::output::place::{self, Staging};
use crate::pipeline::file::Study as Kind;
use crate::pipeline::Plan;
use crate::study::Study;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// How a run reports and where it writes.
#[derive(Debug, Clone)]
pub struct Options {
    pub out: PathBuf,
    /// (K, N): this process evaluates shard K of N (1-based).
    pub shard: Option<(usize, usize)>,
    pub quiet: bool,
    pub verbose: bool,
    /// Record the traces for the rerun viewer into this file.
    pub rerun: Option<PathBuf>,
    /// Which cases the recording holds (all, up to `select::RECORD_ALL_MAX`, without one).
    pub rerun_select: Option<crate::output::select::Selection>,
    /// Replace `out` even when it is not an evtol output folder.
    pub force: bool,
}

/// What a run did.
#[derive(Debug, Clone)]
pub struct Report {
    pub cases: usize,
    pub failed: usize,
    pub elapsed: Duration,
    /// The fleet table (whole runs only).
    pub table: Option<String>,
    /// "case (aircraft): reason" for the first failed cases.
    pub failures: Vec<String>,
    /// Charts written, relative to the output folder.
    pub plots: Vec<String>,
    /// The recording written, with its entities and rows.
    pub recording: Option<(PathBuf, usize, usize)>,
}

/// Failed cases named in a report, at most.
pub const FAILURES_SHOWN: usize = 20;

/// Reports progress: a bar on a terminal, a log line every few seconds elsewhere.
struct Progress {
    bar: Option<ProgressBar>,
    plain: bool,
    verbose: bool,
    total: usize,
    done: usize,
    started: Instant,
    last: Instant,
}

impl Progress {
    fn new(total: usize, quiet: bool, verbose: bool) -> Self {
        let tty = std::io::stderr().is_terminal();
        let bar = (!quiet && tty).then(|| {
            let b = ProgressBar::with_draw_target(Some(total as u64), ProgressDrawTarget::stderr());
            b.set_style(
                ProgressStyle::with_template("{bar:40} {pos}/{len} cases  {per_sec}  ETA {eta}  {msg}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            b
        });
        let now = Instant::now();
        Progress { bar, plain: !quiet && !tty, verbose, total, done: 0, started: now, last: now }
    }

    fn advance(&mut self, n: usize, failed: usize) {
        self.done += n;
        if let Some(b) = &self.bar {
            b.set_position(self.done as u64);
            if failed > 0 {
                b.set_message(format!("{failed} failed"));
            }
        } else if self.plain
            && (self.verbose || self.last.elapsed() >= Duration::from_secs(2) || self.done == self.total)
        {
            let t = self.started.elapsed().as_secs_f64();
            let rate = self.done as f64 / t.max(1e-9);
            let eta = (self.total - self.done) as f64 / rate.max(1e-9);
            eprintln!("evtol: {}/{} cases, {rate:.0} cases/s, ETA {eta:.0} s, {failed} failed", self.done, self.total);
            self.last = Instant::now();
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// Removes what an earlier run left that this shard would otherwise mix with: its own earlier
/// parts, and parts and manifests of runs split into another number of shards.
fn clean_for_shard(dir: &Path, k: usize, n: usize) -> std::io::Result<()> {
    let keep_other_shards = format!("of{n}-");
    let own = format!("part-{k}of{n}-");
    for kind in crate::output::parts::KINDS {
        let Ok(folders) = std::fs::read_dir(dir.join(kind)) else { continue };
        for f in folders.filter_map(|e| e.ok()) {
            for p in std::fs::read_dir(f.path())?.filter_map(|e| e.ok()) {
                let name = p.file_name().to_string_lossy().to_string();
                if name.starts_with(&own) || !name.contains(&keep_other_shards) {
                    std::fs::remove_file(p.path())?;
                }
            }
        }
    }
    if let Ok(ms) = std::fs::read_dir(dir.join(crate::output::manifest::DIR)) {
        for m in ms.filter_map(|e| e.ok()) {
            let name = m.file_name().to_string_lossy().to_string();
            // Only finished manifests (`shard-KofN.toml`): another shard's temporary file is not ours.
            let is_manifest = name.starts_with("shard-") && name.ends_with(".toml");
            if is_manifest && (name == Manifest::file_name(k, n) || !name.ends_with(&format!("of{n}.toml"))) {
                std::fs::remove_file(m.path())?;
            }
        }
    }
    Ok(())
}

/// Runs a plan (or a shard of it) into `opts.out`, with the study it names.
pub fn run(plan: &Plan, opts: &Options) -> Result<Report, String> {
    match plan.study {
        Kind::Missions => run_study(plan, opts, &crate::study::mission::Missions),
        Kind::Tilt => run_study(plan, opts, &crate::study::tilt::Tilt),
        Kind::Oei => run_study(plan, opts, &crate::study::oei::Oei),
        Kind::OptimalTransition => run_study(plan, opts, &crate::study::optimal::Optimal),
    }
}

/// Runs any study: its cases (or one shard of them) evaluated chunk by chunk, each chunk's
/// tables written as parts while the next is computed, a manifest, and for a whole run the
/// study's consolidation and figures, staged and swapped into place.
pub fn run_study<S: Study>(plan: &Plan, opts: &Options, study: &S) -> Result<Report, String> {
    let started = Instant::now();
    let (k, n) = opts.shard.unwrap_or((1, 1));
    if k == 0 || k > n {
        return Err(format!("--shard {k}/{n}: K must be within 1..=N"));
    }
    // Before anything is computed: where the run goes, and that nothing foreign is there.
    let out = place::resolve_out(&opts.out, opts.force)?;
    let cases = plan.shard(k, n);
    study.check(plan, cases.len())?;
    if opts.rerun.is_some() {
        match &opts.rerun_select {
            None if cases.len() > crate::output::select::RECORD_ALL_MAX => {
                return Err(format!(
                    "--rerun records every case only up to {}; this run has {}: choose with --rerun-select \
                     (ids or globs, failed, best:N:COLUMN, worst:N:COLUMN)",
                    crate::output::select::RECORD_ALL_MAX,
                    cases.len()
                ))
            }
            Some(s) if s.ranks() && opts.shard.is_some() => {
                return Err("--rerun-select best:/worst: ranks the whole fleet: not with --shard".into())
            }
            _ => {}
        }
    }
    #[cfg(feature = "rerun")]
    let mut recorded: std::collections::BTreeSet<String> = Default::default();
    #[cfg(feature = "rerun")]
    let mut recorder = match &opts.rerun {
        Some(_) if study.recordable(&[]).is_none() => {
            return Err(format!("the {} study flies no missions to record (--rerun)", study.kind().name()))
        }
        Some(p) => Some(crate::output::record::Recorder::create(p)?),
        None => None,
    };
    #[cfg(not(feature = "rerun"))]
    if opts.rerun.is_some() {
        return Err("this build has no rerun support (cargo feature `rerun`)".into());
    }
    let mut kept: Vec<S::Outcome> = Vec::new();
    let mut side_error: Option<String> = None;
    let staging = match opts.shard {
        Some(_) => None,
        None => Some(Staging::create(&out)?),
    };
    let dir = match &staging {
        None => {
            let fail = |e: std::io::Error| format!("{}: cannot prepare the shard's folder: {e}", out.display());
            place::write_marker(&out, &plan.name).map_err(fail)?;
            // An earlier whole run's consolidated files would be stale beside the new parts.
            place::remove_aggregates(&out).map_err(fail)?;
            clean_for_shard(&out, k, n).map_err(fail)?;
            out.clone()
        }
        Some(s) => {
            place::write_marker(&s.dir, &plan.name).map_err(|e| format!("{}: {e}", s.dir.display()))?;
            s.dir.clone()
        }
    };
    let manifest = |parts: Vec<crate::output::manifest::Part>, cases: usize, failed: usize| Manifest {
        study: study.kind().name().into(),
        shard: k,
        shards: n,
        run: plan.name.clone(),
        version: env!("CARGO_PKG_VERSION").into(),
        // The file name only: shards started from another folder still aggregate to the same bytes.
        pipeline: plan
            .path
            .file_name()
            .map_or_else(|| plan.path.display().to_string(), |n| n.to_string_lossy().to_string()),
        pipeline_sha256: plan.sha256.clone(),
        catalog_sha256: plan.catalog_hashes(),
        settings: settings(plan),
        cases,
        failed,
        parts,
    };
    let meta = manifest(Vec::new(), 0, 0).metadata("");

    let mut progress = Progress::new(cases.len(), opts.quiet, opts.verbose);
    // Rendezvous: one chunk is written while the next is encoded and the one after computed.
    let (tx, rx) = std::sync::mpsc::sync_channel::<Vec<crate::output::parts::Encoded>>(0);
    let writer_dir = dir.clone();
    let keeps = study.keeps(plan);
    // A chunk's tables, per aircraft in the chunk's order, built and encoded on the pool.
    let encode = |chunk: &[S::Outcome]| -> Result<Vec<crate::output::parts::Encoded>, String> {
        use rayon::prelude::*;
        let mut ids: Vec<&str> = Vec::new();
        for o in chunk {
            let id = study.ids(o).0;
            if !ids.contains(&id) {
                ids.push(id);
            }
        }
        let tables = ids
            .par_iter()
            .map(|id| {
                let of: Vec<&S::Outcome> = chunk.iter().filter(|o| study.ids(o).0 == *id).collect();
                (id.to_string(), study.tables(plan, &of))
            })
            .collect();
        crate::output::parts::encode(tables, &meta).map_err(|e| format!("cannot encode parts: {e}"))
    };
    let result = std::thread::scope(|s| {
        let writer = s.spawn(move || -> Result<Vec<crate::output::manifest::Part>, String> {
            let mut w = PartWriter::new(&writer_dir, (k, n));
            for chunk in rx {
                w.write_chunk(chunk).map_err(|e| format!("{}: cannot write parts: {e}", writer_dir.display()))?;
            }
            Ok(w.written)
        });
        let mut failed_cases = 0;
        let mut failures = Vec::new();
        let sent = plan.run(
            &cases,
            |c| study.evaluate(plan, c),
            encode,
            |chunk, encoded| {
                for o in &chunk {
                    let Some(why) = study.failure(o) else { continue };
                    failed_cases += 1;
                    let (id, case) = study.ids(o);
                    let line = format!("case {case} ({id}): {why}");
                    if opts.verbose {
                        eprintln!("evtol: {line}");
                    }
                    if failures.len() < FAILURES_SHOWN {
                        failures.push(line);
                    }
                }
                progress.advance(chunk.len(), failed_cases);
                if place::interrupted() {
                    side_error.get_or_insert("interrupted".into());
                    return Err(());
                }
                #[cfg(feature = "rerun")]
                if let (Some(r), Some(missions)) = (recorder.as_mut(), study.recordable(&chunk)) {
                    let picked: Vec<&crate::pipeline::CaseResult> = missions
                        .iter()
                        .filter(|m| {
                            opts.rerun_select.as_ref().is_none_or(|s| {
                                s.streams(&m.aircraft_id, &m.case.id, crate::study::mission::failure(m).is_some())
                            })
                        })
                        .collect();
                    recorded.extend(picked.iter().map(|m| m.case.id.clone()));
                    if let Err(e) = r.add(picked) {
                        side_error.get_or_insert(e);
                        return Err(());
                    }
                }
                if keeps {
                    kept.extend(chunk.iter().cloned());
                }
                match encoded {
                    Ok(parts) => tx.send(parts).map_err(|_| ()),
                    Err(e) => {
                        side_error.get_or_insert(e);
                        Err(())
                    }
                }
            },
        );
        drop(tx);
        let written = writer.join().map_err(|_| "the writer thread panicked".to_string())?;
        match (sent, written) {
            (_, Err(e)) => Err(e),
            (Err(()), Ok(_)) => Err(side_error.take().unwrap_or_else(|| "the writer stopped early".into())),
            (Ok(()), Ok(parts)) => Ok((parts, failed_cases, failures)),
        }
    });
    progress.finish();
    // On an error the staging folder goes with `staging`.
    let (parts, failed_cases, failures) = result?;
    manifest(parts, cases.len(), failed_cases)
        .write(&dir)
        .map_err(|e| format!("{}: cannot write manifest: {e}", dir.display()))?;

    let table = if opts.shard.is_none() {
        let consolidated = crate::study::consolidate(&dir, study.kind())?;
        let table = study.finish(plan, &dir, &kept)?.unwrap_or(consolidated);
        // Cases the selection ranks from the whole fleet: flown again and recorded.
        #[cfg(feature = "rerun")]
        if let (Some(r), Some(sel)) = (recorder.as_mut(), opts.rerun_select.as_ref().filter(|s| s.ranks())) {
            let ids = ranked_cases(&dir, sel)?;
            let again: Vec<&crate::pipeline::Case> =
                plan.cases.iter().filter(|c| ids.contains(&c.id) && !recorded.contains(&c.id)).collect();
            let flown: Vec<S::Outcome> = {
                use rayon::prelude::*;
                again.par_iter().map(|c| study.evaluate(plan, c)).collect()
            };
            if let Some(missions) = study.recordable(&flown) {
                r.add(missions)?;
            }
        }
        if let Some(s) = &staging {
            s.swap_into_place(&out)?;
        }
        Some(table)
    } else {
        None
    };
    drop(staging);
    let plots = if opts.shard.is_none() { list_plots(&out.join("plots")) } else { Vec::new() };
    #[cfg(feature = "rerun")]
    let recording = match (recorder, &opts.rerun) {
        (Some(r), Some(p)) => r.finish().map(|s| Some((p.clone(), s.entities, s.rows)))?,
        _ => None,
    };
    #[cfg(not(feature = "rerun"))]
    let recording = None;
    Ok(Report {
        cases: cases.len(),
        failed: failed_cases,
        elapsed: started.elapsed(),
        table,
        failures,
        plots,
        recording,
    })
}

/// The settings two runs must share to be compared (the manifest's `settings`): the steps the run
/// flew. The tolerance only where it sized them (a run that keeps per-step rows flies every step
/// at `dt_s` whatever its file says), so earlier runs' settings still match and a traced run is
/// not mistaken for one whose steps were sized by accuracy.
fn settings(plan: &Plan) -> String {
    let p = &plan.params;
    let mut s =
        format!("power_basis={:?},atmosphere={:?},dt_s={}", plan.settings.basis, plan.settings.atmosphere, p.dt_s);
    if plan.settings.steps_by_tolerance(p) {
        s += &format!(",tolerance={},max_dt_s={}", p.tolerance, p.max_dt_s);
    }
    s.to_lowercase()
}

/// The case ids a selection's ranks pick from a finished run's fleet table (main missions that
/// did not fail).
#[cfg(feature = "rerun")]
fn ranked_cases(dir: &Path, sel: &crate::output::select::Selection) -> Result<Vec<String>, String> {
    let fleet = crate::output::report::read_fleet(dir)?;
    let text = |n: &str| crate::output::aggregate::texts(&fleet, n, "fleet.parquet");
    let (case, mission, status) = (text("case")?, text("mission")?, text("status")?);
    let mut ids = Vec::new();
    for column in sel.columns() {
        let c = fleet
            .column(&column)
            .and_then(|c| c.cast(&polars::prelude::DataType::Float64))
            .map_err(|_| format!("--rerun-select: fleet.parquet has no numeric column {column:?}"))?;
        let values = c.f64().map_err(|e| format!("{column}: {e}"))?;
        let rows: Vec<(String, f64)> = (0..fleet.height())
            .filter(|&i| mission[i] == "main" && status[i] != "failed")
            .filter_map(|i| Some((case[i].clone(), values.get(i)?)))
            .collect();
        ids.extend(sel.ranked(&rows, &column));
    }
    Ok(ids)
}

/// PNG files in a folder, relative to its parent, sorted.
pub fn list_plots(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| format!("plots/{}", e.file_name().to_string_lossy()))
        .filter(|n| n.ends_with(".png"))
        .collect();
    v.sort();
    v
}

/// Aggregates a finished run's folder (all shards done): writes the consolidated files and
/// returns the fleet table.
pub fn aggregate_dir(dir: &Path) -> Result<String, String> {
    let manifests = crate::output::manifest::read_complete(dir)?;
    let name = &manifests[0].study;
    let kind =
        Kind::parse(name).ok_or_else(|| format!("{}: the manifests name an unknown study {name:?}", dir.display()))?;
    crate::study::consolidate(dir, kind)
}
