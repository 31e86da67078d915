//! `evtol`: run a pipeline, aggregate a sharded run, compare two runs, or check catalog files.
//! Parses, runs, maps outcomes to exit codes: 0 all good, 1 an input or I/O error, 2 a usage
//! error (clap), 3 a run in which some cases failed (their rows say why), 4 a comparison that
//! alerts (a regression, or a change over `--fail-above`).

use clap::{Parser, Subcommand};
use evtol_mission::{batch, catalog, pipeline};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "evtol", version, about = "Whole-mission power, energy and range of eVTOL aircraft")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a pipeline file (e.g. pipelines/fleet.toml); writes outputs/<name>/.
    Run {
        pipeline: PathBuf,
        /// Output folder (default: outputs/<pipeline file stem>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads, 1 to 1024 (default: all cores).
        #[arg(long, value_parser = parse_threads, allow_hyphen_values = true)]
        threads: Option<usize>,
        /// Evaluate shard K of N (K/N, 1-based) into part files; then `evtol aggregate`.
        #[arg(long, value_parser = parse_shard)]
        shard: Option<(usize, usize)>,
        /// Write no per-step traces or rotor rows (summaries only).
        #[arg(long)]
        no_traces: bool,
        /// Record the traces for the rerun viewer (open with `rerun FILE.rrd`).
        #[arg(long, value_name = "FILE.rrd")]
        rerun: Option<PathBuf>,
        /// Which cases to record: ids or globs, `failed`, `best:N:COLUMN`, `worst:N:COLUMN`,
        /// comma-separated (needed past 32 cases).
        #[arg(long, value_name = "PICKS", requires = "rerun", value_parser = parse_selection)]
        rerun_select: Option<evtol_mission::output::present::select::Selection>,
        /// Print nothing but errors.
        #[arg(long, short, conflicts_with = "verbose")]
        quiet: bool,
        /// Log every chunk and every failed case.
        #[arg(long, short)]
        verbose: bool,
        /// Replace --out even if it is not an evtol output folder (its contents are deleted).
        #[arg(long)]
        force: bool,
        /// Refuse a run estimated to need more memory than this, GB (default: half of the
        /// machine's or the container's memory).
        #[arg(long, value_name = "GB")]
        max_memory_gb: Option<f64>,
    },
    /// Build summary, segments and fleet Parquet from the part files of a (sharded) run.
    Aggregate {
        dir: PathBuf,
        #[arg(long, short)]
        quiet: bool,
    },
    /// Compare two mission runs' fleet tables: new, missing and changed rows, regressions
    /// (ok -> failed), which inputs changed. Writes NEW/compare.parquet; exits 4 on a regression
    /// or, with --fail-above, on any relative change beyond it.
    Compare {
        base: PathBuf,
        new: PathBuf,
        /// Alert (exit 4) when any value changes by more than this fraction (0.01: 1 %).
        #[arg(long, value_name = "FRACTION", allow_negative_numbers = true)]
        fail_above: Option<f64>,
        /// Compare runs whose settings (power basis, atmosphere, step, attitude law) differ.
        #[arg(long)]
        allow_settings_change: bool,
        /// Where to write the comparison (default NEW/compare.parquet).
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long, short)]
        quiet: bool,
    },
    /// Validate aircraft files, or every *.toml in a folder.
    Check {
        #[arg(required = true)]
        paths: Vec<PathBuf>,
    },
}

fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let (k, n) = s.split_once('/').ok_or("expected K/N, e.g. 2/8")?;
    let (k, n): (usize, usize) =
        (k.trim().parse().map_err(|_| "K is not a number")?, n.trim().parse().map_err(|_| "N is not a number")?);
    if n == 0 || k == 0 || k > n {
        return Err(format!("{k}/{n}: need 1 <= K <= N"));
    }
    Ok((k, n))
}

fn parse_selection(s: &str) -> Result<evtol_mission::output::present::select::Selection, String> {
    evtol_mission::output::present::select::Selection::parse(s)
}

/// Most worker threads a run takes: each holds a stack and a share of the chunk in flight, and
/// past the cores they only take turns (4294967297 threads once made 5,500 before any work).
const MAX_THREADS: usize = 1024;

fn parse_threads(s: &str) -> Result<usize, String> {
    match s.trim().parse::<i128>() {
        Ok(n) if n < 1 => Err(format!("{n} threads cannot run anything: give at least 1")),
        Ok(n) if n > MAX_THREADS as i128 => Err(format!("{n} threads: at most {MAX_THREADS}")),
        Ok(n) => Ok(n as usize),
        Err(_) => Err(format!("{s:?} is not a whole number")),
    }
}

fn main() -> ExitCode {
    // A closed pipe ends the run as it ends any Unix tool (`evtol run ... | head`): SIGPIPE,
    // not a panic on the next message. The staging goes with the next run; the previous
    // outputs stay as they were.
    // SAFETY: restoring a signal's default action has no preconditions.
    unsafe { libc::signal(libc::SIGPIPE, libc::SIG_DFL) };
    if let Err(e) = evtol_mission::output::write::place::on_interrupt_clean_up() {
        eprintln!("evtol: cannot install the interrupt handler: {e}");
        return ExitCode::from(1);
    }
    match Cli::parse().command {
        Command::Run {
            pipeline,
            out,
            threads,
            shard,
            no_traces,
            rerun,
            rerun_select,
            quiet,
            verbose,
            force,
            max_memory_gb,
        } => {
            let args =
                RunArgs { out, threads, shard, no_traces, rerun, rerun_select, quiet, verbose, force, max_memory_gb };
            run(&pipeline, args)
        }
        Command::Aggregate { dir, quiet } => match batch::aggregate_dir(&dir) {
            Ok(table) => {
                if !quiet {
                    print!("{table}");
                    println!("wrote {}", dir.display());
                }
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("evtol aggregate: {e}");
                ExitCode::from(1)
            }
        },
        Command::Compare { base, new, fail_above, allow_settings_change, out, quiet } => {
            if fail_above.is_some_and(|f| !(f.is_finite() && f >= 0.0)) {
                eprintln!("evtol compare: --fail-above must be a fraction >= 0 (0.01 is 1 %)");
                return ExitCode::from(2);
            }
            let out = out.unwrap_or_else(|| new.join("compare.parquet"));
            match evtol_mission::output::present::compare::run(&base, &new, &out, fail_above, allow_settings_change) {
                Ok(report) => {
                    if !quiet {
                        print!("{}", report.text);
                    }
                    ExitCode::from(if report.alert { 4 } else { 0 })
                }
                Err(e) => {
                    eprintln!("evtol compare: {e}");
                    ExitCode::from(1)
                }
            }
        }
        Command::Check { paths } => check(&paths),
    }
}

struct RunArgs {
    out: Option<PathBuf>,
    threads: Option<usize>,
    shard: Option<(usize, usize)>,
    no_traces: bool,
    rerun: Option<PathBuf>,
    rerun_select: Option<evtol_mission::output::present::select::Selection>,
    quiet: bool,
    verbose: bool,
    force: bool,
    max_memory_gb: Option<f64>,
}

fn run(path: &Path, args: RunArgs) -> ExitCode {
    let RunArgs { out, threads, shard, no_traces, rerun, rerun_select, quiet, verbose, force, max_memory_gb } = args;
    if let Some(n) = threads {
        if let Err(e) = rayon::ThreadPoolBuilder::new().num_threads(n).build_global() {
            eprintln!("evtol: cannot set {n} threads: {e}");
            return ExitCode::from(1);
        }
    }
    let (mut limit, mut source) = match max_memory_gb {
        Some(gb) if gb.is_finite() && gb > 0.0 => ((gb * 1e9) as u64, "--max-memory-gb"),
        Some(gb) => {
            eprintln!("evtol: --max-memory-gb {gb}: must be a positive number of GB");
            return ExitCode::from(2);
        }
        None => (pipeline::budget::default_limit(), "half the machine's memory; raise it with --max-memory-gb"),
    };
    // A process limit binds whatever the flag says: past it an allocation aborts the run.
    if let Some((room, which)) = pipeline::budget::rlimit_room(rayon::current_num_threads()) {
        if room < limit {
            (limit, source) = (room, which);
        }
    }
    let (mut plan, study) = match evtol_mission::study::load_within(path, limit) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(1);
        }
    };
    if no_traces {
        plan.outputs.traces = false;
        plan.outputs.rotors = false;
        plan.settings.keep_traces = false;
    }
    for a in &plan.aircraft {
        if let Err(e) = &a.table {
            eprintln!("{e}");
        }
    }
    let out = out.unwrap_or_else(|| Path::new("outputs").join(&plan.name));
    if rerun.is_some() && no_traces {
        eprintln!("evtol: --rerun records the traces: it cannot go with --no-traces");
        return ExitCode::from(2);
    }
    if rerun.is_some() {
        plan.settings.keep_traces = true;
    }
    let mut need = pipeline::budget::estimate(&plan, shard, study.flies(), study.keeps(&plan));
    if rerun.is_some() {
        let (k, n) = shard.unwrap_or((1, 1));
        let cases = plan.shard(k, n);
        let recorded = match &rerun_select {
            Some(s) => s.most_recorded(cases.iter().map(|c| (plan.aircraft[c.aircraft].id.as_str(), c.id.as_str()))),
            None => cases.len(),
        };
        need = need.with_recording(recorded);
    }
    if need.total() > limit {
        eprintln!(
            "evtol: {}: the run would need about {} ({}); the limit is {} ({source}). Use fewer cases or \
             steps, smaller [outputs] chunk_cases or --no-traces",
            path.display(),
            pipeline::budget::gb(need.total()),
            need.describe(),
            pipeline::budget::gb(limit)
        );
        return ExitCode::from(1);
    }
    if verbose {
        eprintln!(
            "evtol: estimated peak memory {} ({}); limit {}",
            pipeline::budget::gb(need.total()),
            need.describe(),
            pipeline::budget::gb(limit)
        );
    }
    let opts = batch::Options { out: out.clone(), shard, quiet, verbose, rerun, rerun_select, force };
    match batch::run(&plan, &study, &opts) {
        Ok(report) => {
            if !quiet {
                if let Some(t) = &report.table {
                    print!("{t}");
                }
                if !report.plots.is_empty() {
                    println!("plots: {} charts in {}", report.plots.len(), out.join("plots").display());
                }
                if let Some((p, 0, _)) = &report.recording {
                    eprintln!(
                        "evtol: warning: {}: the recording holds no case (--rerun-select picked none)",
                        p.display()
                    );
                }
                if let Some((p, entities, rows)) = &report.recording {
                    println!(
                        "recording: {} ({} entities, {} rows); open with `rerun {}`",
                        p.display(),
                        entities,
                        rows,
                        p.display()
                    );
                }
                let rate = batch::rate(report.cases, report.elapsed.as_secs_f64());
                let shard = shard.map_or(String::new(), |(k, n)| format!(" (shard {k}/{n})"));
                println!(
                    "wrote {}{shard}: {} cases, {} failed, {:.2} s, {rate}",
                    out.display(),
                    report.cases,
                    report.failed,
                    report.elapsed.as_secs_f64()
                );
            }
            if !quiet {
                for f in &report.failures {
                    eprintln!("evtol: failed {f}");
                }
                if report.failed > report.failures.len() {
                    eprintln!(
                        "evtol: ... and {} more failed cases (see status and reason in summary.parquet)",
                        report.failed - report.failures.len()
                    );
                }
            }
            if report.failed > 0 {
                ExitCode::from(3)
            } else {
                ExitCode::SUCCESS
            }
        }
        Err(e) => {
            // Interrupted: the staging went with the run's unwinding; the exit code says why.
            if let Some(code) = evtol_mission::output::write::atomic::interrupted_exit_code() {
                eprintln!("evtol: interrupted; the previous outputs are untouched");
                return ExitCode::from(code);
            }
            eprintln!("evtol: {e}");
            ExitCode::from(1)
        }
    }
}

fn check(paths: &[PathBuf]) -> ExitCode {
    let mut files = Vec::new();
    for p in paths {
        if p.is_dir() {
            match catalog::files_in(p) {
                Ok(f) => files.extend(f),
                Err(e) => {
                    eprintln!("{}: -: cannot list folder: {e}", p.display());
                    return ExitCode::from(1);
                }
            }
        } else {
            files.push(p.clone());
        }
    }
    let mut bad = 0;
    for f in &files {
        // A cell file is checked as a cell (an aircraft names it in its `[battery]`).
        match catalog::check(f) {
            Ok(what) => println!("ok {} ({})", f.display(), what.escape_debug()),
            Err(e) => {
                eprintln!("{e}");
                bad += 1;
            }
        }
    }
    if bad > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}
