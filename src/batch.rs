//! The batch job: a plan's cases (or one shard of them) evaluated chunk by chunk, each chunk
//! written as part files by a writer thread while the next is computed, then a manifest, then
//! (for a whole run) the polars aggregation. A whole run is staged in a hidden folder and moved
//! into place only when complete, so a run killed at any moment leaves the previous outputs whole.

use crate::mission::evaluate::Status;
use crate::output::{aggregate, manifest::Manifest, parts::PartWriter, table};
use crate::pipeline::{CaseResult, Outcome, Plan};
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
}

/// Most cases a run may plot (one line each).
pub const PLOT_CASES: usize = 32;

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
    /// The recording written and its rows per entity.
    pub recording: Option<(PathBuf, std::collections::BTreeMap<String, usize>)>,
}

/// Failed cases named in a report, at most.
pub const FAILURES_SHOWN: usize = 20;

fn failed(r: &CaseResult) -> bool {
    match &r.outcome {
        Outcome::Invalid { .. } => true,
        Outcome::Flown { results, .. } => results.iter().any(|m| m.status == Status::Failed),
    }
}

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

/// Runs a plan (or a shard of it) into `opts.out`.
pub fn run(plan: &Plan, opts: &Options) -> Result<Report, String> {
    let started = Instant::now();
    let (k, n) = opts.shard.unwrap_or((1, 1));
    if k == 0 || k > n {
        return Err(format!("--shard {k}/{n}: K must be within 1..=N"));
    }
    if plan.study == crate::pipeline::file::Study::Tilt {
        if opts.shard.is_some() || opts.rerun.is_some() {
            return Err("the tilt study runs whole, without --shard or --rerun".into());
        }
        return crate::output::tilt::run(plan, &opts.out, started, staging(&opts.out), swap_into_place);
    }
    let cases = plan.shard(k, n);
    if plan.outputs.plots && cases.len() > PLOT_CASES {
        return Err(format!(
            "outputs.plots draws one line per case: at most {PLOT_CASES} cases, this run has {}",
            cases.len()
        ));
    }
    #[cfg(feature = "rerun")]
    let mut recorder = match &opts.rerun {
        Some(p) => Some(crate::output::record::Recorder::create(p)?),
        None => None,
    };
    #[cfg(not(feature = "rerun"))]
    if opts.rerun.is_some() {
        return Err("this build has no rerun support (cargo feature `rerun`)".into());
    }
    let mut kept: Vec<CaseResult> = Vec::new();
    let mut side_error: Option<String> = None;
    let dir = match opts.shard {
        Some(_) => {
            std::fs::create_dir_all(&opts.out).map_err(|e| format!("{}: {e}", opts.out.display()))?;
            clean_for_shard(&opts.out, k, n)
                .map_err(|e| format!("{}: cannot clean old parts: {e}", opts.out.display()))?;
            opts.out.clone()
        }
        None => staging(&opts.out),
    };
    let manifest = |parts: Vec<String>, cases: usize, failed: usize| Manifest {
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
        settings: format!(
            "power_basis={:?},atmosphere={:?},dt_s={}",
            plan.settings.basis, plan.settings.atmosphere, plan.params.dt_s
        )
        .to_lowercase(),
        cases,
        failed,
        parts,
    };
    let meta = manifest(Vec::new(), 0, 0).metadata("");

    let mut progress = Progress::new(cases.len(), opts.quiet, opts.verbose);
    // Rendezvous: one chunk is written while the next is computed; no more are held.
    let (tx, rx) = std::sync::mpsc::sync_channel::<Vec<CaseResult>>(0);
    let writer_dir = dir.clone();
    let result = std::thread::scope(|s| {
        let writer = s.spawn(move || -> Result<Vec<String>, String> {
            let mut w = PartWriter::new(&writer_dir, plan, (k, n), meta);
            for chunk in rx {
                w.write_chunk(&chunk).map_err(|e| format!("{}: cannot write parts: {e}", writer_dir.display()))?;
            }
            Ok(w.written)
        });
        let mut failed_cases = 0;
        let mut failures = Vec::new();
        let sent = plan.run(&cases, |chunk| {
            for r in chunk.iter().filter(|r| failed(r)) {
                failed_cases += 1;
                let line = format!("case {} ({}): {}", r.case.id, r.aircraft_id, reason(r));
                if opts.verbose {
                    eprintln!("evtol: {line}");
                }
                if failures.len() < FAILURES_SHOWN {
                    failures.push(line);
                }
            }
            progress.advance(chunk.len(), failed_cases);
            #[cfg(feature = "rerun")]
            if let Some(r) = recorder.as_mut() {
                if let Err(e) = r.add(&chunk) {
                    side_error.get_or_insert(e);
                    return Err(());
                }
            }
            if plan.outputs.plots {
                kept.extend(chunk.iter().cloned());
            }
            tx.send(chunk).map_err(|_| ())
        });
        drop(tx);
        let written = writer.join().map_err(|_| "the writer thread panicked".to_string())?;
        match (sent, written) {
            (_, Err(e)) => Err(e),
            (Err(()), Ok(_)) => Err(side_error.take().unwrap_or_else(|| "the writer stopped early".into())),
            (Ok(()), Ok(parts)) => Ok((parts, failed_cases, failures)),
        }
    });
    progress.finish();
    let (parts, failed_cases, failures) = match result {
        Ok(v) => v,
        Err(e) => {
            if opts.shard.is_none() {
                let _ = std::fs::remove_dir_all(&dir);
            }
            return Err(e);
        }
    };
    manifest(parts, cases.len(), failed_cases)
        .write(&dir)
        .map_err(|e| format!("{}: cannot write manifest: {e}", dir.display()))?;

    let table = if opts.shard.is_none() {
        let fleet = aggregate::aggregate(&dir);
        let fleet = match fleet {
            Ok(f) => f,
            Err(e) => {
                let _ = std::fs::remove_dir_all(&dir);
                return Err(e);
            }
        };
        if plan.outputs.plots {
            if let Err(e) = crate::output::figures::mission_figures(&dir.join("plots"), &kept) {
                let _ = std::fs::remove_dir_all(&dir);
                return Err(e);
            }
        }
        swap_into_place(&dir, &opts.out)?;
        Some(table::render(&fleet.frame)?)
    } else {
        None
    };
    let plots =
        if plan.outputs.plots && opts.shard.is_none() { list_plots(&opts.out.join("plots")) } else { Vec::new() };
    #[cfg(feature = "rerun")]
    let recording = match (recorder, &opts.rerun) {
        (Some(r), Some(p)) => Some((p.clone(), r.finish()?)),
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

fn reason(r: &CaseResult) -> String {
    match &r.outcome {
        Outcome::Invalid { error } => error.clone(),
        Outcome::Flown { results, .. } => results
            .iter()
            .filter(|m| m.status == Status::Failed)
            .map(|m| m.reason.clone())
            .collect::<Vec<_>>()
            .join("; "),
    }
}

/// A fresh hidden folder beside `out`; staging folders of runs that died are removed.
pub(crate) fn staging(out: &Path) -> PathBuf {
    let parent = out.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = out.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_else(|| "run".into());
    // A run killed between the two renames of the fallback swap leaves the outputs aside: put
    // them back before anything else.
    if !out.exists() {
        for e in std::fs::read_dir(parent).into_iter().flatten().flatten() {
            if e.file_name().to_string_lossy().starts_with(&format!(".{name}.old-")) {
                let _ = std::fs::rename(e.path(), out);
                break;
            }
        }
    }
    for prefix in [format!(".{name}.staging-"), format!(".{name}.old-")] {
        for e in std::fs::read_dir(parent).into_iter().flatten().flatten() {
            let file = e.file_name().to_string_lossy().to_string();
            let alive = file
                .strip_prefix(&prefix)
                .and_then(|pid| pid.parse::<u32>().ok())
                .map(|pid| Path::new(&format!("/proc/{pid}")).exists());
            if alive == Some(false) {
                let _ = std::fs::remove_dir_all(e.path());
            }
        }
    }
    parent.join(format!(".{name}.staging-{}", std::process::id()))
}

/// Replaces `out` by the complete `staged` folder. On Linux the two are exchanged in one
/// atomic rename (RENAME_EXCHANGE), so `out` always names a whole run; elsewhere, or on a file
/// system without it, the old folder is moved aside first and put back if the second rename fails.
pub(crate) fn swap_into_place(staged: &Path, out: &Path) -> Result<(), String> {
    if out.exists() && exchange(staged, out) {
        let _ = std::fs::remove_dir_all(staged);
        return Ok(());
    }
    let old = out.with_file_name(format!(
        ".{}.old-{}",
        out.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default(),
        std::process::id()
    ));
    if out.exists() {
        std::fs::rename(out, &old).map_err(|e| format!("{}: cannot move aside: {e}", out.display()))?;
    }
    if let Err(e) = std::fs::rename(staged, out) {
        let _ = std::fs::rename(&old, out);
        return Err(format!("{}: cannot move into place: {e}", out.display()));
    }
    if old.exists() {
        let _ = std::fs::remove_dir_all(&old);
    }
    Ok(())
}

/// Atomically exchanges two paths (Linux renameat2 with RENAME_EXCHANGE).
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> bool {
    use std::os::unix::ffi::OsStrExt;
    let (Ok(ca), Ok(cb)) =
        (std::ffi::CString::new(a.as_os_str().as_bytes()), std::ffi::CString::new(b.as_os_str().as_bytes()))
    else {
        return false;
    };
    // SAFETY: two valid NUL-terminated paths, relative to the working directory.
    unsafe { libc::renameat2(libc::AT_FDCWD, ca.as_ptr(), libc::AT_FDCWD, cb.as_ptr(), libc::RENAME_EXCHANGE) == 0 }
}

#[cfg(not(target_os = "linux"))]
fn exchange(_: &Path, _: &Path) -> bool {
    false
}

/// Aggregates a finished run's folder (all shards done): writes the consolidated files and
/// returns the fleet table.
pub fn aggregate_dir(dir: &Path) -> Result<String, String> {
    let fleet = aggregate::aggregate(dir)?;
    table::render(&fleet.frame)
}
