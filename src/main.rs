//! `evtol`: run a pipeline, or check catalog files. Parses, runs, maps outcomes to exit codes:
//! 0 all good, 1 an input or I/O error, 2 a usage error (clap), 3 a run in which some cases failed.

use clap::{Parser, Subcommand};
use evtol_mission::{catalog, output, pipeline};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "evtol",
    version,
    about = "Whole-mission power, energy and range of eVTOL aircraft"
)]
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
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Print nothing but errors.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Validate aircraft files, or every *.toml in a folder.
    Check {
        #[arg(required = true)]
        paths: Vec<PathBuf>,
    },
}

fn main() -> ExitCode {
    match Cli::parse().command {
        Command::Run {
            pipeline,
            out,
            threads,
            quiet,
        } => run(&pipeline, out, threads, quiet),
        Command::Check { paths } => check(&paths),
    }
}

fn run(path: &Path, out: Option<PathBuf>, threads: Option<usize>, quiet: bool) -> ExitCode {
    if let Some(n) = threads {
        if let Err(e) = rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build_global()
        {
            eprintln!("evtol: cannot set {n} threads: {e}");
            return ExitCode::from(1);
        }
    }
    let plan = match pipeline::Plan::load(path) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(1);
        }
    };
    let started = std::time::Instant::now();
    let outcomes = plan.run();
    let dir = out.unwrap_or_else(|| Path::new("outputs").join(&plan.name));
    if let Err(e) = output::fleet::write(&dir, &plan, &outcomes) {
        eprintln!("{}: cannot write outputs: {e}", dir.display());
        return ExitCode::from(1);
    }
    let rows = output::fleet::summary_rows(&outcomes);
    if !quiet {
        print!("{}", output::fleet::table(&rows));
        println!(
            "wrote {} ({} rows) in {:.2} s",
            dir.display(),
            rows.len(),
            started.elapsed().as_secs_f64()
        );
    }
    for o in &outcomes {
        if let pipeline::Outcome::Invalid { error, .. } = o {
            eprintln!("{error}");
        }
    }
    if rows.iter().any(|r| r.status == "failed") {
        ExitCode::from(3)
    } else {
        ExitCode::SUCCESS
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
        match catalog::load(f) {
            Ok(a) => println!("ok {} ({})", f.display(), a.name),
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
