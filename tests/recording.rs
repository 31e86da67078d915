//! `--rerun FILE.rrd`: the recording decodes with rerun's own decoder, ends in the RRD footer,
//! holds an entity per aircraft / case / mission quantity, and as many rows as the traces have
//! steps.
#![cfg(feature = "rerun")]

use rerun::external::re_log_encoding::Decoder;
use rerun::external::re_log_types::LogMsg;
use std::collections::BTreeMap;
use std::io::BufReader;
use std::process::Command;

/// Rows on the timeline per entity (static rows, the series' names and the trajectory, as 0).
fn decode(path: &std::path::Path) -> BTreeMap<String, usize> {
    let reader = BufReader::new(std::fs::File::open(path).unwrap());
    let mut rows = BTreeMap::new();
    for msg in Decoder::<LogMsg>::decode_lazy(reader) {
        if let LogMsg::ArrowMsg(_, arrow) = msg.expect("a valid rrd message") {
            let chunk = rerun::log::Chunk::from_arrow_msg(&arrow).expect("a valid chunk");
            let path = chunk.entity_path().to_string();
            let path = path.trim_start_matches('/').to_string();
            if !path.starts_with("__") {
                *rows.entry(path).or_default() += if chunk.is_static() { 0 } else { chunk.num_rows() };
            }
        }
    }
    rows
}

/// Per flown mission: power, thrust, shaft, attitude, lift ratio, segment names, trajectory.
const PER_MISSION: usize = 7;

#[test]
fn a_fleet_recording_reads_back_entity_by_entity() {
    let dir = std::env::temp_dir().join(format!("evtol-rrd-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let rrd = dir.join("fleet.rrd");
    let out = Command::new(env!("CARGO_BIN_EXE_evtol"))
        .args(["run", "pipelines/fleet.toml", "--out"])
        .arg(dir.join("out"))
        .arg("--rerun")
        .arg(&rrd)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let rows = decode(&rrd);
    // 10 missions (4 aircraft, main + reserve, generic-tilt with both landings).
    assert_eq!(rows.len(), 10 * PER_MISSION, "{:?}", rows.keys().take(5).collect::<Vec<_>>());
    // The footer (its manifest) closes the file: the stream footer's `RRF2` `FOOT` and its
    // count of entries are the last 12 bytes (re_log_encoding's StreamFooter), which the Python
    // SDK reads before it opens a file without a warning (.ci/rerun_check.py).
    let bytes = std::fs::read(&rrd).unwrap();
    assert_eq!(&bytes[bytes.len() - 12..bytes.len() - 4], b"RRF2FOOT", "an RRD stream footer");
    // The printed summary agrees with the file.
    let printed = String::from_utf8_lossy(&out.stdout);
    let total: usize = rows.values().sum();
    assert!(printed.contains(&format!("({} entities, {total} rows)", rows.len())), "{printed}");
    // A row per time step: Table 1's main mission at 0.1 s is the hover climb's 6 s (61 steps),
    // the transition climb's 204 s (2041), the steady cruise's two end points, the vertical
    // descent's 204 s (2041) and the hover descent's 10 s (101): 4,246 rows.
    let power =
        rows.iter().find(|(k, _)| k.starts_with("generic-tilt/") && k.ends_with("main_vertical/power_kw")).unwrap();
    assert_eq!(*power.1, 61 + 2041 + 2 + 2041 + 101);
    // The segments' names: a row where each of the five begins.
    let segments =
        rows.iter().find(|(k, _)| k.starts_with("s4-like/") && k.ends_with("main_vertical/segment")).unwrap();
    assert_eq!(*segments.1, 5);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_selected_recording_holds_only_the_selected_cases() {
    let dir = std::env::temp_dir().join(format!("evtol-rrd-select-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let run = |select: &str, name: &str| {
        let rrd = dir.join(format!("{name}.rrd"));
        let out = Command::new(env!("CARGO_BIN_EXE_evtol"))
            .args(["run", "pipelines/fleet.toml", "--quiet", "--out"])
            .arg(dir.join(name))
            .arg("--rerun")
            .arg(&rrd)
            .args(["--rerun-select", select])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        decode(&rrd)
    };
    // By glob: the S4-like alone, main and reserve.
    let s4 = run("s4-*", "glob");
    assert!(s4.keys().all(|k| k.starts_with("s4-like/")) && s4.len() == 2 * PER_MISSION, "{}", s4.len());
    // By rank: the longest main range is the Alia-like's (185 km), flown again after the run.
    let best = run("best:1:range_km", "best");
    assert!(best.keys().all(|k| k.starts_with("alia-250-like/")) && best.len() == 2 * PER_MISSION, "{}", best.len());
    // A sweep past 32 cases is refused without a selection, naming the option, before it runs.
    let out = Command::new(env!("CARGO_BIN_EXE_evtol"))
        .args(["run", "pipelines/fleet-sweep.toml", "--out"])
        .arg(dir.join("sweep"))
        .arg("--rerun")
        .arg(dir.join("sweep.rrd"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("choose with --rerun-select"));
    assert!(!dir.join("sweep").exists() && !dir.join("sweep.rrd").exists(), "nothing written");
    let _ = std::fs::remove_dir_all(&dir);
}
