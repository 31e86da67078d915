//! The study registry: every study named once, the keys of a pipeline file that belong to a
//! study (`study` and its settings table) checked at load, with the file, the field and the
//! reason, before any case is made.

use evtol_mission::study::{self, optimal::Optimal, tilt::Tilt};
use std::path::{Path, PathBuf};

/// A pipeline file over the shipped catalog, with `body` after the common lines, alone in a
/// folder of its own (`forget` removes it).
fn pipeline(name: &str, body: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("evtol-registry-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let catalog = std::fs::canonicalize("catalog").unwrap();
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(&p, format!("catalog = {:?}\naircraft = [\"generic-tilt\"]\n{body}", catalog.display().to_string()))
        .unwrap();
    p
}

/// The error loading `body` gives: (field, reason).
fn refused(name: &str, body: &str) -> (String, String) {
    let p = pipeline(name, body);
    let e = study::load(&p).expect_err(body);
    assert!(e.file.contains(&format!("{name}.toml")), "{e}");
    forget(&p);
    (e.field, e.reason)
}

/// Removes a file `pipeline` wrote, and its folder.
fn forget(p: &Path) {
    let _ = std::fs::remove_file(p);
    if let Some(dir) = p.parent() {
        let _ = std::fs::remove_dir(dir);
    }
}

#[test]
fn each_study_is_named_once_and_owns_its_folders() {
    assert_eq!(
        study::names(),
        ["missions", "tilt", "oei", "optimal_transition", "wat", "takeoff", "rotor", "sizing", "payload_range"]
    );
    let layout = study::layout();
    for kind in [
        "summary",
        "segments",
        "traces",
        "rotors",
        "tilt",
        "oei",
        "optimal",
        "wat",
        "volume",
        "takeoff",
        "rotor",
        "sizing",
        "payload_range",
    ] {
        assert!(layout.kinds.contains(&kind), "{kind}: {:?}", layout.kinds);
    }
    for table in [
        "fleet.parquet",
        "tilt.parquet",
        "oei_fleet.parquet",
        "optimal.parquet",
        "wat.parquet",
        "volume.parquet",
        "takeoff.parquet",
        "rotor.parquet",
        "sizing.parquet",
        "payload_range.parquet",
        "report.html",
    ] {
        assert!(layout.tables.contains(&table), "{table}: {:?}", layout.tables);
    }
    // Every shipped pipeline chooses the study its name says.
    for (file, name) in [
        ("fleet", "missions"),
        ("tilt-study", "tilt"),
        ("oei", "oei"),
        ("optimal-transition", "optimal_transition"),
        ("wat", "wat"),
        ("takeoff", "takeoff"),
        ("validation/apce-10x7", "rotor"),
        ("validation/knight-hefner-1937", "rotor"),
        ("sizing", "sizing"),
        ("payload-range", "payload_range"),
        ("design-space", "sizing"),
        ("table9-weights", "sizing"),
    ] {
        let (_, choice) = study::load(Path::new(&format!("pipelines/{file}.toml"))).unwrap();
        assert_eq!(choice.name, name, "{file}");
    }
}

#[test]
fn a_study_reads_its_own_table_with_its_defaults() {
    let (_, choice) = study::load(Path::new("pipelines/tilt-study.toml")).unwrap();
    let tilt = choice.load::<Tilt>().unwrap();
    assert_eq!(tilt.spec.shaft_deg, [90.0, 60.0, 30.0, 0.0]);
    assert!(!choice.writes_steps(), "the tilt study holds shaft angles at steady speeds");
    // No [optimal] table: the defaults, each with its source in `OptimalSpec`.
    let defaults = pipeline("optimal-defaults", "study = \"optimal_transition\"\n");
    let (_, choice) = study::load(&defaults).unwrap();
    forget(&defaults);
    let o = choice.load::<Optimal>().unwrap();
    assert_eq!((o.spec.max_longitudinal_g, o.spec.max_vertical_g, o.spec.max_evaluations), (0.15, 0.1, 1500));
    // It flies missions, but writes its own table, not their steps: its plan keeps no traces.
    assert!(!choice.writes_steps());
    let (plan, choice) = study::load(Path::new("pipelines/fleet.toml")).unwrap();
    assert!(choice.writes_steps() && plan.settings.keep_traces, "the missions study writes them");
    let (plan, _) = study::load(Path::new("pipelines/sizing.toml")).unwrap();
    assert!(!plan.settings.keep_traces, "sizing flies its trials for their totals");
}

#[test]
fn the_study_keys_are_checked_at_load() {
    let (field, reason) = refused("unknown-study", "study = \"tilts\"\n");
    assert_eq!(field, "study");
    assert!(reason.contains("\"tilts\"") && reason.contains("optimal_transition"), "{reason}");
    // A study's settings under another study would be silently ignored: refused, naming both.
    let (field, reason) = refused("foreign-table", "[optimal]\nmax_vertical_g = 0.2\n");
    assert_eq!(field, "optimal");
    assert!(reason.contains("optimal_transition") && reason.contains("missions"), "{reason}");
    let (field, reason) = refused("typo", "study = \"tilt\"\n[tilt]\nshaft_degs = [0]\n");
    assert_eq!((field.as_str(), reason.as_str()), ("tilt.shaft_degs", "unknown key"));
    let (field, reason) = refused("empty-shafts", "study = \"tilt\"\n[tilt]\nshaft_deg = []\n");
    assert_eq!(field, "tilt.shaft_deg");
    assert!(reason.contains("finite angles"), "{reason}");
    let (field, reason) = refused("bad-limit", "study = \"optimal_transition\"\n[optimal]\nmax_pitch_deg = 120\n");
    assert_eq!(field, "optimal.max_pitch_deg");
    assert!(reason.contains("(0, 90]"), "{reason}");
    let (field, reason) = refused("no-rpm", "study = \"rotor\"\n[rotor]\nadvance_ratio = [0.2]\n");
    assert_eq!(
        (field.as_str(), reason.as_str()),
        ("rotor.rpm", "missing field (the rotor speeds to test at, rev/min)")
    );
    let (field, reason) = refused(
        "both-axial",
        "study = \"rotor\"\n[rotor]\nrpm = [5000]\nadvance_ratio = [0.2]\naxial_speed_mps = [3]\n",
    );
    assert_eq!(field, "rotor.axial_speed_mps");
    assert!(reason.contains("not both"), "{reason}");
    let (field, _) = refused("not-a-name", "study = 3\n");
    assert_eq!(field, "study");
}
