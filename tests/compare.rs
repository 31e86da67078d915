//! `evtol compare`: two runs that differ by one catalog edit, compared; settings that differ
//! refused unless allowed.

use arrow::array::Array;
use std::path::{Path, PathBuf};
use std::process::Command;

fn evtol(args: &[&str]) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_evtol")).args(args).output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// A scratch catalog of two aircraft and a pipeline over it.
fn scratch() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("evtol-compare-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let cat = dir.join("catalog");
    std::fs::create_dir_all(cat.join("airfoils")).unwrap();
    for f in std::fs::read_dir("catalog/airfoils").unwrap().flatten() {
        std::fs::copy(f.path(), cat.join("airfoils").join(f.file_name())).unwrap();
    }
    for id in ["s4-like", "generic-tilt"] {
        std::fs::copy(format!("catalog/{id}.toml"), cat.join(format!("{id}.toml"))).unwrap();
    }
    dir
}

fn pipeline(dir: &Path, name: &str, basis: &str) -> PathBuf {
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(
        &p,
        format!("catalog = \"catalog\"\naircraft = [\"s4-like\", \"generic-tilt\"]\npower_basis = \"{basis}\"\n[outputs]\ntraces = false\nrotors = false\n"),
    )
    .unwrap();
    p
}

fn parquet_rows(path: &Path) -> Vec<(String, String, String, Option<f64>)> {
    let file = std::fs::File::open(path).unwrap();
    let reader = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file).unwrap().build().unwrap();
    let mut out = Vec::new();
    for b in reader.map(|b| b.unwrap()) {
        let s = |n: &str| {
            let c = arrow::compute::cast(b.column_by_name(n).unwrap(), &arrow::datatypes::DataType::Utf8).unwrap();
            let a = arrow::array::cast::AsArray::as_string::<i32>(c.as_ref()).clone();
            (0..a.len()).map(|i| if a.is_null(i) { String::new() } else { a.value(i).to_string() }).collect::<Vec<_>>()
        };
        let (air, change, col) = (s("aircraft"), s("change"), s("column"));
        let rel = b
            .column_by_name("rel_change")
            .unwrap()
            .as_any()
            .downcast_ref::<arrow::array::Float64Array>()
            .unwrap()
            .clone();
        for i in 0..air.len() {
            let r = (!rel.is_null(i)).then(|| rel.value(i));
            out.push((air[i].clone(), change[i].clone(), col[i].clone(), r));
        }
    }
    out
}

#[test]
fn one_catalog_edit_shows_as_that_aircraft_changed_and_alerts_over_the_threshold() {
    let dir = scratch();
    let p = pipeline(&dir, "nightly", "electrical");
    let (base, new) = (dir.join("base"), dir.join("new"));
    assert_eq!(evtol(&["run", p.to_str().unwrap(), "--out", base.to_str().unwrap(), "--quiet"]).0, 0);
    // The edit: the S4-like 2 % heavier (2177 -> 2220.5 kg).
    let f = dir.join("catalog/s4-like.toml");
    let text = std::fs::read_to_string(&f).unwrap().replace("mass_kg = 2177", "mass_kg = 2220.5");
    std::fs::write(&f, text).unwrap();
    assert_eq!(evtol(&["run", p.to_str().unwrap(), "--out", new.to_str().unwrap(), "--quiet"]).0, 0);
    let (code, out, err) = evtol(&["compare", base.to_str().unwrap(), new.to_str().unwrap(), "--fail-above", "0.01"]);
    assert_eq!(code, 4, "{out}{err}");
    assert!(out.contains("input: aircraft s4-like: file changed"), "{out}");
    assert!(!out.contains("aircraft generic-tilt: file changed"), "{out}");
    assert!(out.contains("rows: 2 changed, 0 new, 0 missing, 0 regressed"), "the S4's main and reserve rows: {out}");
    let rows = parquet_rows(&new.join("compare.parquet"));
    assert!(rows.iter().filter(|r| r.0 == "generic-tilt").all(|r| r.1 == "same" && r.3.is_none_or(|v| v == 0.0)));
    // Heavier by 2 %: the induced part of hover power (most of it) grows as W^1.5, 3.0 %; the
    // profile part does not, so about 2.6 % in all. The range falls.
    let rel = |col: &str| rows.iter().find(|r| r.0 == "s4-like" && r.2 == col).and_then(|r| r.3).unwrap();
    assert!(
        rel("range_km") < 0.0 && rel("hover_power_kw") > 0.025 && rel("hover_power_kw") < 0.035,
        "{}",
        rel("hover_power_kw")
    );
    // The new run's report now carries the comparison beside its fleet table.
    let page = std::fs::read_to_string(new.join("report.html")).unwrap();
    assert!(
        page.contains("id=\"comparison\"") && page.contains("id=\"fleet\"") && page.contains("s4-like: file changed")
    );
    // Rendered again (as `evtol aggregate` does), the page keeps the comparison.
    assert_eq!(evtol(&["aggregate", new.to_str().unwrap(), "--quiet"]).0, 0);
    let page = std::fs::read_to_string(new.join("report.html")).unwrap();
    assert!(page.contains("id=\"comparison\""), "kept after aggregate");
    // Within a 10 % threshold nothing alerts.
    assert_eq!(evtol(&["compare", base.to_str().unwrap(), new.to_str().unwrap(), "--fail-above", "0.1"]).0, 0);
    // A negative threshold is the flag's value, refused with what it must be (not "unexpected
    // argument '-1'").
    let (code, _, err) = evtol(&["compare", base.to_str().unwrap(), new.to_str().unwrap(), "--fail-above", "-1"]);
    assert_ne!(code, 0);
    assert!(err.contains("--fail-above must be a fraction >= 0"), "{err}");
    // Another power basis: refused, then allowed.
    let q = pipeline(&dir, "other", "propulsive");
    let other = dir.join("other");
    assert_eq!(evtol(&["run", q.to_str().unwrap(), "--out", other.to_str().unwrap(), "--quiet"]).0, 0);
    let (code, _, err) = evtol(&["compare", base.to_str().unwrap(), other.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("settings differ") && err.contains("--allow-settings-change"), "{err}");
    let (code, out, _) =
        evtol(&["compare", base.to_str().unwrap(), other.to_str().unwrap(), "--allow-settings-change"]);
    assert_eq!(code, 0, "{out}");
    // An aircraft gone from the run is a regression whatever the threshold.
    let f = dir.join("fewer.toml");
    std::fs::write(&f, std::fs::read_to_string(&p).unwrap().replace(", \"generic-tilt\"", "")).unwrap();
    let fewer = dir.join("fewer");
    assert_eq!(evtol(&["run", f.to_str().unwrap(), "--out", fewer.to_str().unwrap(), "--quiet"]).0, 0);
    let (code, out, _) = evtol(&["compare", new.to_str().unwrap(), fewer.to_str().unwrap()]);
    assert_eq!(code, 4, "{out}");
    assert!(
        out.contains("0 new, 2 missing, 2 regressed")
            && out.contains("input: aircraft generic-tilt: no longer in the run"),
        "{out}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_traced_run_of_a_tolerance_pipeline_flies_and_is_named_as_fixed_steps() {
    // A run that keeps per-step rows flies every step at dt_s whatever the file's tolerance
    // (docs/model.md, "Steps sized by accuracy"), so its settings name no tolerance: it compares as
    // equal with the same pipeline without one, and a summaries-only run (steps sized by the
    // tolerance) is refused beside it unless allowed.
    let dir = std::env::temp_dir().join(format!("evtol-compare-steps-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let cat = std::fs::canonicalize("catalog").unwrap();
    let write = |name: &str, tolerance: &str| {
        let p = dir.join(format!("{name}.toml"));
        let text = format!(
            "catalog = {cat:?}\naircraft = [\"generic-tilt\"]\n[mission]\ndt_s = 0.1\n{tolerance}\n[outputs]\ntraces = true\nrotors = false\n"
        );
        std::fs::write(&p, text).unwrap();
        p
    };
    let (with, without) = (write("with", "tolerance = 1e-4"), write("without", ""));
    let out = |name: &str| dir.join(name);
    let run = |p: &Path, o: &str, extra: &[&str]| {
        let mut args = vec!["run", p.to_str().unwrap(), "--out"];
        let o = out(o);
        args.push(o.to_str().unwrap());
        args.push("--quiet");
        args.extend_from_slice(extra);
        let (code, so, se) = evtol(&args);
        assert_eq!(code, 0, "{so}{se}");
    };
    run(&with, "traced", &[]);
    run(&without, "fixed", &[]);
    run(&with, "summaries", &["--no-traces"]);
    let s = |o: &str| out(o).to_str().unwrap().to_string();
    let (code, text, err) = evtol(&["compare", &s("fixed"), &s("traced"), "--fail-above", "0"]);
    assert_eq!(code, 0, "{text}{err}");
    assert!(text.contains("rows: 0 changed, 0 new, 0 missing, 0 regressed"), "{text}");
    let (code, _, err) = evtol(&["compare", &s("traced"), &s("summaries")]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("settings differ") && err.contains("tolerance"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
