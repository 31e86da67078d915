//! `--rerun FILE.rrd`: the recording decodes with rerun's own decoder, holds an entity per
//! aircraft / case / mission / segment quantity, and as many rows as the traces have steps.
#![cfg(feature = "rerun")]

use rerun::external::re_log_encoding::Decoder;
use rerun::external::re_log_types::LogMsg;
use std::collections::BTreeMap;
use std::io::BufReader;
use std::process::Command;

fn decode(path: &std::path::Path) -> BTreeMap<String, usize> {
    let reader = BufReader::new(std::fs::File::open(path).unwrap());
    let mut rows = BTreeMap::new();
    for msg in Decoder::<LogMsg>::decode_lazy(reader) {
        if let LogMsg::ArrowMsg(_, arrow) = msg.expect("a valid rrd message") {
            let chunk = rerun::log::Chunk::from_arrow_msg(&arrow).expect("a valid chunk");
            let path = chunk.entity_path().to_string();
            let path = path.trim_start_matches('/').to_string();
            if !path.starts_with("__") {
                *rows.entry(path).or_default() += chunk.num_rows();
            }
        }
    }
    rows
}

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
    // 10 missions (4 aircraft, main + reserve, generic with both landings); per mission one
    // trajectory and per segment 4 scalars + 3 per rotor group: A and C have 3 and 2 groups...
    let groups = [("alia-250-like", 3usize, 2usize), ("s4-like", 2, 2), ("vx4-like", 2, 2), ("generic-tilt", 2, 4)];
    let expected: usize = groups.iter().map(|(_, g, missions)| missions * (1 + 5 * (4 + 3 * g))).sum();
    assert_eq!(rows.len(), expected, "{:?}", rows.keys().take(5).collect::<Vec<_>>());
    // The printed summary agrees with the file.
    let printed = String::from_utf8_lossy(&out.stdout);
    let total: usize = rows.values().sum();
    assert!(printed.contains(&format!("({} entities, {total} rows)", rows.len())), "{printed}");
    // A transition segment has one row per time step: 204 s at 0.1 s is 2041 steps.
    let climb = rows
        .iter()
        .find(|(k, _)| k.starts_with("generic-tilt/") && k.ends_with("main_vertical/transition_climb/power_kw/total"))
        .unwrap();
    assert_eq!(*climb.1, 2041);
    // Steady cruise: its two end points.
    let cruise =
        rows.iter().find(|(k, _)| k.starts_with("s4-like/") && k.ends_with("main_vertical/cruise/pitch_deg")).unwrap();
    assert_eq!(*cruise.1, 2);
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
    // By glob: the S4-like alone (2 groups, main and reserve: 2 x (1 + 5 x (4 + 3 x 2)) entities).
    let s4 = run("s4-*", "glob");
    assert!(s4.keys().all(|k| k.starts_with("s4-like/")) && s4.len() == 2 * (1 + 5 * 10), "{}", s4.len());
    // By rank: the longest main range is the Alia-like's (185 km), flown again after the run.
    let best = run("best:1:range_km", "best");
    assert!(best.keys().all(|k| k.starts_with("alia-250-like/")) && best.len() == 2 * (1 + 5 * 13), "{}", best.len());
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
