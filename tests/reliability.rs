//! What a nightly job on shared storage is promised (docs/reliability.md): a run
//! never deletes what it did not write, run-level errors leave the previous outputs, staging is
//! unique across hosts and pid namespaces and removed on interrupt, `aggregate` verifies every
//! part, paths cannot escape, and every Parquet file carries its provenance.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn evtol() -> Command {
    Command::new(env!("CARGO_BIN_EXE_evtol"))
}

/// A fresh scratch folder of this test process (removed by the test that made it).
fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("evtol-rel-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn catalog() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("catalog").display().to_string()
}

/// A pipeline file in `dir` over the shipped catalog.
fn pipeline(dir: &Path, name: &str, body: &str) -> PathBuf {
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(&p, format!("catalog = {:?}\n{body}", catalog())).unwrap();
    p
}

const ONE: &str = "aircraft = [\"s4-like\"]\n";

fn run(p: &Path, out: &Path, extra: &[&str]) -> Output {
    evtol().arg("run").arg(p).arg("--out").arg(out).arg("--quiet").args(extra).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn code(o: &Output) -> i32 {
    o.status.code().unwrap_or(-1)
}

/// Names in a folder, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().flatten().map(|e| e.file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

/// Hidden entries a run may have left beside its outputs (staging, locks, temporary files).
fn leftovers(dir: &Path) -> Vec<String> {
    names(dir).into_iter().filter(|n| n.starts_with('.')).collect()
}

#[test]
fn out_never_replaces_a_folder_evtol_did_not_write() {
    let dir = tmp("foreign");
    let p = pipeline(&dir, "one", ONE);
    let thesis = dir.join("u");
    std::fs::create_dir(&thesis).unwrap();
    std::fs::write(thesis.join("thesis.tex"), "x").unwrap();
    let o = run(&p, &thesis, &[]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(stderr(&o).contains("thesis.tex") && stderr(&o).contains("--force"), "{}", stderr(&o));
    assert_eq!(names(&thesis), ["thesis.tex"], "untouched");
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
    // The user says so: the folder becomes the run's.
    let o = run(&p, &thesis, &["--force"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(thesis.join("fleet.parquet").exists() && !thesis.join("thesis.tex").exists());
    // A folder a run wrote is replaced without --force, and keeps being recognised.
    assert_eq!(code(&run(&p, &thesis, &[])), 0);
    // A file in the way is refused, never turned into a folder.
    let file = dir.join("notes.txt");
    std::fs::write(&file, "keep me").unwrap();
    let o = run(&p, &file, &[]);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("is a file"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "keep me");
    // `--out outputs`-like: a folder of runs and a README is refused.
    let outputs = dir.join("outputs");
    std::fs::create_dir_all(outputs.join("fleet")).unwrap();
    std::fs::write(outputs.join("README.md"), "columns").unwrap();
    assert_eq!(code(&run(&p, &outputs, &[])), 1);
    assert!(outputs.join("README.md").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn symlinks_are_followed_and_the_current_folder_is_refused() {
    let dir = tmp("links");
    let p = pipeline(&dir, "one", ONE);
    let target = dir.join("target");
    assert_eq!(code(&run(&p, &target, &[])), 0);
    let link = dir.join("link");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let o = run(&p, &link, &[]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "the link stays a link");
    assert!(target.join("fleet.parquet").exists());
    // A dangling link: refused before anything runs, nothing left behind.
    let dangling = dir.join("dangling");
    std::os::unix::fs::symlink(dir.join("nowhere"), &dangling).unwrap();
    let o = run(&p, &dangling, &[]);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("symlink"), "{}", stderr(&o));
    // `--out .` (here an output folder itself) would swap the folder the process stands in.
    let o = evtol().current_dir(&target).arg("run").arg(&p).args(["--out", ".", "--quiet"]).output().unwrap();
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("current folder"), "{}", stderr(&o));
    assert!(target.join("fleet.parquet").exists());
    // A path that is not UTF-8 is refused before the run, not after it (Parquet readers take text).
    let odd = dir.join(<std::ffi::OsStr as std::os::unix::ffi::OsStrExt>::from_bytes(b"run\xff"));
    let o = run(&p, &odd, &[]);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("UTF-8"), "{}", stderr(&o));
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
    assert!(!odd.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_level_error_leaves_the_previous_outputs() {
    let dir = tmp("runlevel");
    let p = pipeline(&dir, "one", ONE);
    let out = dir.join("out");
    assert_eq!(code(&run(&p, &out, &[])), 0);
    let before = std::fs::read(out.join("fleet.parquet")).unwrap();
    // The catalog path with a typo.
    let typo = dir.join("typo.toml");
    std::fs::write(&typo, format!("catalog = \"{}x\"\n{ONE}", catalog())).unwrap();
    let o = run(&typo, &out, &[]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(stderr(&o).contains("catalog: ") && stderr(&o).contains("no such folder"), "{}", stderr(&o));
    // Every aircraft named is missing.
    let none = pipeline(&dir, "none", "aircraft = [\"nope\", \"nada\"]\n");
    let o = run(&none, &out, &[]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(stderr(&o).contains("no aircraft of the run loads"), "{}", stderr(&o));
    assert_eq!(std::fs::read(out.join("fleet.parquet")).unwrap(), before, "previous outputs intact");
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn sizes_the_machine_cannot_hold_are_refused_before_the_run() {
    let dir = tmp("memory");
    let out = dir.join("out");
    // 100 blocks of 200,000 cases each: 20 million over all blocks, past the 10 million cap.
    let block = "[[sweep]]\n[sweep.parameters]\nmass_kg = { from = 2000, to = 2199.999, step = 0.001 }\n";
    let p = pipeline(&dir, "blocks", &format!("{ONE}{}", block.repeat(100)));
    let o = run(&p, &out, &[]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(stderr(&o).contains("cases over all blocks and aircraft; at most 10000000"), "{}", stderr(&o));
    // 2 million cases against a 0.2 GB limit: refused before any case is made
    // (2e6 x (160 + 2 x 72) bytes = 0.61 GB for the plan alone).
    let big = "[[sweep]]\n[sweep.parameters]\nmass_kg = { from = 2000, to = 3999, step = 1 }\n\
               \"mission.cruise_speed_mps\" = { from = 60, to = 80, count = 1000 }\n";
    let p = pipeline(&dir, "big", &format!("{ONE}{big}"));
    let o = run(&p, &out, &["--max-memory-gb", "0.2"]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(stderr(&o).contains("--max-memory-gb"), "{}", stderr(&o));
    // One case at a 0.1 ms step with traces: 6.1 million steps x 260 bytes of results alone
    // (16 floats and the flags, 8 floats per rotor group), refused at 1 GB.
    let fine = pipeline(&dir, "fine", &format!("{ONE}[mission]\ndt_s = 0.0001\n"));
    let o = run(&fine, &out, &["--max-memory-gb", "1"]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(stderr(&o).contains("steps each") && stderr(&o).contains("--no-traces"), "{}", stderr(&o));
    assert!(!out.exists(), "nothing was written");
    // A step of 1e-300 names its count instead of overflowing.
    let tiny = pipeline(
        &dir,
        "tiny",
        &format!("{ONE}[[sweep]]\n[sweep.parameters]\nmass_kg = {{ from = 2000, to = 2100, step = 1e-300 }}\n"),
    );
    let o = run(&tiny, &out, &[]);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("1.000e302 values; at most 1000000"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A scratch catalog: the shipped s4-like file (edited) and airfoils.
fn scratch_catalog(dir: &Path, edit: impl Fn(String) -> String) -> PathBuf {
    let cat = dir.join("catalog");
    std::fs::create_dir_all(cat.join("airfoils")).unwrap();
    for f in std::fs::read_dir("catalog/airfoils").unwrap().flatten() {
        std::fs::copy(f.path(), cat.join("airfoils").join(f.file_name())).unwrap();
    }
    let file = cat.join("s4-like.toml");
    std::fs::write(&file, edit(std::fs::read_to_string("catalog/s4-like.toml").unwrap())).unwrap();
    file
}

fn check(file: &Path) -> (i32, String) {
    let o = evtol().arg("check").arg(file).output().unwrap();
    (code(&o), stderr(&o))
}

#[test]
fn airfoil_tables_must_be_small_regular_files_under_the_catalog() {
    let dir = tmp("airfoil");
    let with = |airfoil: &str| {
        let a = airfoil.to_string();
        scratch_catalog(&dir, move |t| t.replace("\"airfoils/du96_w180.csv\"", &format!("{a:?}")))
    };
    for (airfoil, reason) in [
        ("/dev/zero", "outside the catalog folder"),
        ("../../../../../../etc/passwd", "outside the catalog folder"),
        ("/etc/hostname", "outside the catalog folder"),
        ("airfoils", "not a regular file"),
    ] {
        let (c, err) = check(&with(airfoil));
        assert_eq!(c, 1, "{airfoil}: {err}");
        assert!(err.contains("wing.airfoil") && err.contains(reason), "{airfoil}: {err}");
    }
    // A FIFO under the catalog is refused at once instead of hanging the read.
    let fifo = dir.join("catalog/airfoils/pipe.csv");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let (c, err) = check(&with("airfoils/pipe.csv"));
    assert_eq!(c, 1);
    assert!(err.contains("not a regular file"), "{err}");
    // A symlink out of the catalog is followed and refused; a folder the user allows is not.
    let elsewhere = tmp("airfoil-lib");
    std::fs::copy("catalog/airfoils/du96_w180.csv", elsewhere.join("du.csv")).unwrap();
    std::os::unix::fs::symlink(elsewhere.join("du.csv"), dir.join("catalog/airfoils/linked.csv")).unwrap();
    let file = with("airfoils/linked.csv");
    assert!(check(&file).1.contains("outside the catalog folder"));
    let o = evtol().env("EVTOL_AIRFOIL_DIRS", &elsewhere).arg("check").arg(&file).output().unwrap();
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    // Over the size cap: refused by its size, unread.
    let big = dir.join("catalog/airfoils/big.csv");
    std::fs::write(&big, "alpha_deg,cl,cd\n".repeat(70_000)).unwrap();
    let (c, err) = check(&with("airfoils/big.csv"));
    assert_eq!(c, 1);
    assert!(err.contains("at most 1048576 are read"), "{err}");
    // A byte-order mark (as spreadsheet exports write) is not a bad header.
    let bom = dir.join("catalog/airfoils/bom.csv");
    let mut text = String::from("\u{feff}");
    text.push_str(&std::fs::read_to_string("catalog/airfoils/du96_w180.csv").unwrap());
    std::fs::write(&bom, text).unwrap();
    let (c, err) = check(&with("airfoils/bom.csv"));
    assert_eq!(c, 0, "{err}");
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&elsewhere);
}

#[test]
fn meaningless_values_are_refused_at_load() {
    let dir = tmp("bounds");
    // (edit, field, reason): each from a probe that once ran "ok" with inf, NaN or a 2 % error.
    let cases: [(&str, &str, &str, &str); 6] = [
        ("count = 4", "count = 1000000000", "rotors[0].count", "rotors at one station"),
        ("battery_energy_kwh = 160", "battery_energy_kwh = 1e300", "battery_energy_kwh", "100 MWh"),
        ("tip_speed_mps = 182.88", "tip_speed_mps = 400", "rotors[0].tip_speed_mps", "tip Mach 1.18"),
        ("mass_kg = 2177", "mass_kg = 1e-9", "mass_kg", "1 kg to 100 t"),
        ("name = \"Tiltrotor", "name = \"Tilt\\u0000rotor", "name", "control characters"),
        ("propulsive_efficiency = 0.85", "propulsive_efficiency = 1e-12", "propulsive_efficiency", "10 %"),
    ];
    for (from, to, field, reason) in cases {
        let file = scratch_catalog(&dir, |t| {
            assert!(t.contains(from), "{from} not in s4-like.toml");
            t.replacen(from, to, 1)
        });
        let (c, err) = check(&file);
        assert_eq!(c, 1, "{to}: {err}");
        assert!(err.contains(&format!(": {field}: ")) && err.contains(reason), "{to}: {err}");
        assert_eq!(err.lines().count(), 1, "one line, control characters escaped: {err:?}");
    }
    // An id that is not a safe folder name: as a file name, and named by a pipeline.
    let cat = scratch_catalog(&dir, |t| t).parent().unwrap().to_path_buf();
    std::fs::copy(cat.join("s4-like.toml"), cat.join("a=b.toml")).unwrap();
    let (c, err) = check(&cat.join("a=b.toml"));
    assert_eq!(c, 1);
    assert!(err.contains("safe output folder name"), "{err}");
    for id in ["../s4-like", "a=b", "x%20y"] {
        let p = pipeline(&dir, "ids", &format!("aircraft = [{id:?}]\n"));
        let o = run(&p, &dir.join("out"), &[]);
        assert_eq!(code(&o), 1, "{id}");
        assert!(stderr(&o).contains("aircraft: ") && stderr(&o).contains("safe output folder name"), "{}", stderr(&o));
    }
    // A step longer than a segment, and a thread count of 0.
    let p = pipeline(&dir, "dt", &format!("{ONE}[mission]\ndt_s = 1e6\n"));
    let o = run(&p, &dir.join("out"), &[]);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("mission.dt_s: 1000000 s is longer than the shortest segment"), "{}", stderr(&o));
    let p = pipeline(&dir, "ok", ONE);
    let o = run(&p, &dir.join("out"), &["--threads", "0"]);
    assert_eq!(code(&o), 2, "a usage error");
    assert!(stderr(&o).contains("at least 1"), "{}", stderr(&o));
    // A thread count no machine can mean (2^32 + 1 once made 5,500 threads and hung), and a
    // negative one, named as the flag's value rather than as an unknown argument.
    for (threads, says) in [("4294967297", "at most 1024"), ("-1", "at least 1")] {
        let o = run(&p, &dir.join("out"), &["--threads", threads]);
        assert_eq!(code(&o), 2, "{threads}: a usage error");
        assert!(stderr(&o).contains("--threads") && stderr(&o).contains(says), "{threads}: {}", stderr(&o));
    }
    assert!(!dir.join("out").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Reads a Parquet file's key-value metadata.
fn kv(path: &Path) -> std::collections::HashMap<String, String> {
    use parquet::file::reader::{FileReader, SerializedFileReader};
    let r = SerializedFileReader::new(std::fs::File::open(path).unwrap()).unwrap();
    r.metadata()
        .file_metadata()
        .key_value_metadata()
        .into_iter()
        .flatten()
        .map(|k| (k.key.clone(), k.value.clone().unwrap_or_default()))
        .collect()
}

fn first_part(out: &Path, kind: &str) -> PathBuf {
    let folder = out.join(kind).join("aircraft=s4-like");
    folder.join(&names(&folder)[0])
}

#[test]
fn aggregate_verifies_every_part_and_names_the_file() {
    let dir = tmp("aggregate");
    let p = pipeline(&dir, "one", ONE);
    let good = dir.join("good");
    assert_eq!(code(&run(&p, &good, &[])), 0);
    // Every part file carries the provenance and units, as the consolidated files do.
    for kind in ["summary", "segments", "traces", "rotors"] {
        let meta = kv(&first_part(&good, kind));
        for key in [
            "evtol.units",
            "evtol.pipeline_sha256",
            "evtol.catalog_sha256",
            "evtol.version",
            "evtol.settings",
            "evtol.power_basis",
        ] {
            assert!(meta.contains_key(key), "{kind}: {key} missing: {:?}", meta.keys());
        }
    }
    assert!(kv(&first_part(&good, "traces"))["evtol.units"].contains("power_kw=kW"));
    // The default basis, said in every file: battery power = shaft power / the electrical chain.
    let basis = &kv(&good.join("fleet.parquet"))["evtol.power_basis"];
    assert!(basis.starts_with("electrical: ") && basis.contains("electrical_efficiency"), "{basis}");
    let copy = |name: &str| {
        let d = dir.join(name);
        assert!(Command::new("cp").arg("-r").arg(&good).arg(&d).status().unwrap().success());
        d
    };
    let aggregate = |d: &Path| evtol().arg("aggregate").arg(d).arg("--quiet").output().unwrap();
    assert_eq!(code(&aggregate(&copy("intact"))), 0, "an intact copy aggregates");
    // A truncated traces part.
    let d = copy("truncated");
    let part = first_part(&d, "traces");
    let bytes = std::fs::read(&part).unwrap();
    std::fs::write(&part, &bytes[..bytes.len() / 2]).unwrap();
    let o = aggregate(&d);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains(&part.display().to_string()) && stderr(&o).contains("truncated"), "{}", stderr(&o));
    // A truncated summary part: named too.
    let d = copy("truncsummary");
    let part = first_part(&d, "summary");
    std::fs::write(&part, b"PAR1").unwrap();
    let o = aggregate(&d);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains(&part.display().to_string()), "{}", stderr(&o));
    // A part replaced by the same-named part of another run (another pipeline, same size class).
    let other = pipeline(&dir, "other", &format!("{ONE}[mission]\ncruise_speed_mps = 65\n"));
    let other_out = dir.join("otherout");
    assert_eq!(code(&run(&other, &other_out, &[])), 0);
    let d = copy("replaced");
    let part = first_part(&d, "rotors");
    std::fs::copy(first_part(&other_out, "rotors"), &part).unwrap();
    let o = aggregate(&d);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains(&part.display().to_string()), "{}", stderr(&o));
    // A duplicated manifest would double the rows.
    let d = copy("duplicate");
    std::fs::copy(d.join("_manifest/shard-1of1.toml"), d.join("_manifest/shard-1of1 (copy).toml")).unwrap();
    let o = aggregate(&d);
    assert_eq!(code(&o), 1);
    assert!(
        stderr(&o).contains("shard-1of1 (copy).toml") && stderr(&o).contains("copy or a conflicting"),
        "{}",
        stderr(&o)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_shard_run_clears_an_earlier_whole_run_s_consolidated_files() {
    let dir = tmp("shardstale");
    let p = pipeline(&dir, "two", "aircraft = [\"s4-like\", \"vx4-like\"]\n[outputs]\nplots = true\n");
    let out = dir.join("out");
    assert!(matches!(code(&run(&p, &out, &[])), 0 | 3));
    assert!(out.join("fleet.parquet").exists() && out.join("plots").exists());
    let o = run(&p, &out, &["--shard", "1/2"]);
    assert!(matches!(code(&o), 0 | 3), "{}", stderr(&o));
    assert!(!out.join("fleet.parquet").exists() && !out.join("plots").exists(), "{:?}", names(&out));
    let o = run(&p, &out, &["--shard", "2/2"]);
    assert!(matches!(code(&o), 0 | 3), "{}", stderr(&o));
    let o = evtol().arg("aggregate").arg(&out).arg("--quiet").output().unwrap();
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A run long enough to be caught in the middle (22 cases at a 5 ms step, about 2 s).
fn long_pipeline(dir: &Path) -> PathBuf {
    pipeline(
        dir,
        "long",
        "aircraft = [\"s4-like\", \"vx4-like\"]\n[outputs]\nchunk_cases = 2\n[mission]\ndt_s = 0.005\n\
         [[sweep]]\n[sweep.parameters]\n\"mission.cruise_speed_mps\" = [60, 61, 62, 63, 64, 65, 66, 67, 68, 69, 70]\n",
    )
}

/// Waits until a staging folder of `out` exists beside it.
fn wait_for_staging(dir: &Path) {
    for _ in 0..400 {
        if names(dir).iter().any(|n| n.starts_with(".out.staging-") && !n.ends_with(".lock")) {
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    panic!("no staging folder appeared: {:?}", names(dir));
}

/// Starts a run of `pipeline` into `out` (with `extra` flags), its stderr piped to the test.
fn spawn(pipeline: &Path, out: &Path, extra: &[&str]) -> std::process::Child {
    evtol()
        .arg("run")
        .arg(pipeline)
        .arg("--out")
        .arg(out)
        .args(extra)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

/// Sends `sig` to a run once its staging folder has appeared in `dir` (and it is under way).
fn signal_when_staged(child: &std::process::Child, dir: &Path, sig: i32) {
    wait_for_staging(dir);
    std::thread::sleep(std::time::Duration::from_millis(200));
    // SAFETY: a plain kill(2) on our own child's pid.
    assert_eq!(unsafe { libc::kill(child.id() as i32, sig) }, 0);
}

#[test]
fn sigint_and_sigterm_remove_the_staging_and_say_so() {
    let dir = tmp("signals");
    let p = pipeline(&dir, "one", ONE);
    let out = dir.join("out");
    assert_eq!(code(&run(&p, &out, &[])), 0);
    let before = std::fs::read(out.join("fleet.parquet")).unwrap();
    let long = long_pipeline(&dir);
    for (sig, expect) in [(libc::SIGINT, 130), (libc::SIGTERM, 143)] {
        let child = spawn(&long, &out, &["--quiet"]);
        signal_when_staged(&child, &dir, sig);
        let o = child.wait_with_output().unwrap();
        assert_eq!(code(&o), expect, "{}", stderr(&o));
        assert!(stderr(&o).contains("interrupted"), "{}", stderr(&o));
        assert!(leftovers(&dir).is_empty(), "staging removed: {:?}", leftovers(&dir));
        assert_eq!(std::fs::read(out.join("fleet.parquet")).unwrap(), before, "previous outputs intact");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_closed_pipe_ends_the_run_as_sigpipe_and_sigterm_still_exits_143() {
    use std::os::unix::process::ExitStatusExt;
    let dir = tmp("pipe");
    let p = pipeline(&dir, "one", ONE);
    let out = dir.join("out");
    assert_eq!(code(&run(&p, &out, &[])), 0);
    let before = std::fs::read(out.join("fleet.parquet")).unwrap();
    let long = long_pipeline(&dir);
    // `evtol run ... 2>&1 | head -2`: the reader goes after two lines. The run's next log line
    // meets a broken pipe and ends it by SIGPIPE, as any Unix tool (not a panic, exit 101).
    let mut child = spawn(&long, &out, &[]);
    drop(child.stderr.take());
    let status = child.wait().unwrap();
    assert_eq!(status.signal(), Some(libc::SIGPIPE), "{status:?}");
    assert_eq!(std::fs::read(out.join("fleet.parquet")).unwrap(), before, "previous outputs intact");
    // Its staging goes with the next run.
    assert_eq!(code(&run(&p, &out, &[])), 0);
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
    // SIGTERM with its stderr already broken: the handler's message goes nowhere, the staging
    // is removed and the exit says SIGTERM.
    let mut child = spawn(&long, &out, &["--quiet"]);
    drop(child.stderr.take());
    signal_when_staged(&child, &dir, libc::SIGTERM);
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(143), "{status:?}");
    assert!(leftovers(&dir).is_empty(), "staging removed: {:?}", leftovers(&dir));
    assert_eq!(std::fs::read(out.join("fleet.parquet")).unwrap(), before, "previous outputs intact");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn runs_in_separate_pid_namespaces_share_a_folder() {
    // Two containers on shared storage: each run is pid 1 in its own namespace, and neither
    // sees the other's process. Both must finish, and the folder must hold one whole run.
    let dir = tmp("pidns");
    let long = long_pipeline(&dir);
    let short = pipeline(&dir, "short", ONE);
    let out = dir.join("out");
    let ns = |p: &Path| {
        let mut c = Command::new("unshare");
        c.args(["--pid", "--fork", "--mount-proc", env!("CARGO_BIN_EXE_evtol"), "run"])
            .arg(p)
            .arg("--out")
            .arg(&out)
            .arg("--quiet")
            .stderr(std::process::Stdio::piped());
        c
    };
    let probe = Command::new("unshare").args(["--pid", "--fork", "--mount-proc", "true"]).status();
    assert!(probe.is_ok_and(|s| s.success()), "unshare --pid needs root (CI runs as root)");
    let a = ns(&long).spawn().unwrap();
    wait_for_staging(&dir);
    // The second run starts while the first's staging is live, clears dead staging, and must
    // not take the first's for dead.
    let b = ns(&short).output().unwrap();
    assert_eq!(code(&b), 0, "{}", stderr(&b));
    let a = a.wait_with_output().unwrap();
    assert!(matches!(code(&a), 0 | 3), "{}", stderr(&a));
    let o = evtol().arg("aggregate").arg(&out).arg("--quiet").output().unwrap();
    assert_eq!(code(&o), 0, "one whole run in the folder: {}", stderr(&o));
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_recording_never_overwrites_a_file_that_is_not_one() {
    let dir = tmp("rrd");
    let p = pipeline(&dir, "one", ONE);
    let notes = dir.join("notes.txt");
    std::fs::write(&notes, "keep").unwrap();
    let o = run(&p, &dir.join("out"), &["--rerun", notes.to_str().unwrap()]);
    assert_ne!(code(&o), 0);
    assert!(stderr(&o).contains(".rrd"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&notes).unwrap(), "keep");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn shards_started_together_into_one_new_folder_all_run() {
    // As a Slurm array or a Kubernetes Indexed Job starts them: eight shards at once into a
    // folder that does not exist yet. Each sees the others' first files (marker temporaries,
    // part folders) and must take them for an evtol output, never for a foreign folder.
    let dir = tmp("shardrace");
    let p = pipeline(
        &dir,
        "race",
        "aircraft = [\"s4-like\"]\n[outputs]\ntraces = false\nrotors = false\nchunk_cases = 1\n\
         [[sweep]]\n[sweep.parameters]\nmass_kg = [2000, 2050, 2100, 2150, 2200, 2250, 2300, 2350]\n",
    );
    for round in 0..15 {
        let out = dir.join(format!("out{round}"));
        let children: Vec<_> = (1..=8)
            .map(|k| {
                evtol()
                    .arg("run")
                    .arg(&p)
                    .arg("--out")
                    .arg(&out)
                    .args(["--quiet", "--threads", "1", "--shard", &format!("{k}/8")])
                    .stderr(std::process::Stdio::piped())
                    .spawn()
                    .unwrap()
            })
            .collect();
        for c in children {
            let o = c.wait_with_output().unwrap();
            assert_eq!(code(&o), 0, "round {round}: {}", stderr(&o));
        }
        let o = evtol().arg("aggregate").arg(&out).arg("--quiet").output().unwrap();
        assert_eq!(code(&o), 0, "round {round}: {}", stderr(&o));
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_estimate_sees_the_finest_step_past_its_sample() {
    // 1,001 distinct mission sets (the estimate flies the first 1,000), the last one at a 0.1 ms
    // step: that case alone needs some 1.6 GB with traces, so a 1 GB limit refuses the run.
    let dir = tmp("finest");
    let speeds: Vec<String> = (0..1001).map(|i| format!("{}", 60.0 + i as f64 * 0.01)).collect();
    let steps: Vec<&str> = (0..1001).map(|i| if i == 1000 { "0.0001" } else { "0.1" }).collect();
    let body = format!(
        "{ONE}[[sweep]]\nmode = \"zip\"\n[sweep.parameters]\n\"mission.cruise_speed_mps\" = [{}]\n\"mission.dt_s\" = [{}]\n",
        speeds.join(", "),
        steps.join(", ")
    );
    let p = pipeline(&dir, "finest", &body);
    let o = run(&p, &dir.join("out"), &["--max-memory-gb", "1"]);
    assert_eq!(code(&o), 1, "{}", stderr(&o));
    assert!(stderr(&o).contains("--max-memory-gb"), "{}", stderr(&o));
    let _ = std::fs::remove_dir_all(&dir);
}
