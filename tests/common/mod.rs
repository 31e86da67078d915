//! What several test files read from a run's outputs and check of a flown mission (each file
//! uses what it needs of it).
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A scratch folder of this test process (`evtol-<tag>-<pid>` in the temporary folder), removed
/// when dropped.
pub struct Scratch(pub PathBuf);

impl Scratch {
    pub fn new(tag: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("evtol-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }

    /// Writes `<name>.toml` (`catalog` the shipped one unless the body names its own) and runs it
    /// into `<name>-out`.
    pub fn run(&self, name: &str, body: &str) -> (Output, PathBuf) {
        let catalog = Path::new(env!("CARGO_MANIFEST_DIR")).join("catalog");
        let text = if body.contains("catalog =") {
            body.to_string()
        } else {
            format!("catalog = {:?}\n{body}", catalog.display().to_string())
        };
        let path = self.0.join(format!("{name}.toml"));
        std::fs::write(&path, text).unwrap();
        let out = self.0.join(format!("{name}-out"));
        let o =
            Command::new(env!("CARGO_BIN_EXE_evtol")).arg("run").arg(&path).arg("--out").arg(&out).output().unwrap();
        (o, out)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A number column of a run's table, in row order (null as NaN).
pub fn floats(path: &Path, name: &str) -> Vec<f64> {
    texts(path, name).iter().map(|s| s.parse().unwrap_or(f64::NAN)).collect()
}

/// A text or number column of a run's table as text, in row order.
pub fn texts(path: &Path, name: &str) -> Vec<String> {
    use arrow::array::{Array, StringArray};
    let file = std::fs::File::open(path).unwrap();
    let reader = parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(file).unwrap().build().unwrap();
    let mut out = Vec::new();
    for batch in reader {
        let batch = batch.unwrap();
        let c = batch.column_by_name(name).unwrap_or_else(|| panic!("{}: no column {name}", path.display()));
        let c = arrow::compute::cast(c, &arrow::datatypes::DataType::Utf8).unwrap();
        let c = c.as_any().downcast_ref::<StringArray>().unwrap();
        out.extend((0..c.len()).map(|i| c.value(i).to_string()));
    }
    out
}

/// Every step of mission `m` (`what` names it in a failure): a rotor's blade loading is over
/// the boundary at that step's advance ratio exactly where the step is flagged blade_stall (the
/// traces' `ct_sigma`, `max_ct_sigma` and `flags`). (steps, steps over the boundary).
pub fn stall_flags_match(m: &evtol_mission::mission::evaluate::MissionResult, what: &str) -> (usize, usize) {
    use evtol_mission::mission::fly::flag::BLADE_STALL;
    let (mut steps, mut over) = (0, 0);
    for s in &m.segments {
        for (i, &f) in s.trace.flags.iter().enumerate() {
            let past = s.trace.groups.iter().any(|g| g.ct_sigma[i] > g.max_ct_sigma[i] * (1.0 + 1e-9));
            assert_eq!(past, f & BLADE_STALL != 0, "{what} {:?} {:?} step {i}", m.mission, s.kind);
            steps += 1;
            over += usize::from(past);
        }
    }
    (steps, over)
}
