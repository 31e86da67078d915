//! Sizing (`study = "sizing"`): the closure balances the weights against the mission, a sized
//! aircraft's catalog file flies its mission again with the same energy, a sizing that cannot
//! close is a failed row that says why, and the rules a sweep sets are the rules flown.

mod common;

use common::{floats, Scratch};
use evtol_mission::catalog;
use evtol_mission::mission::evaluate::{evaluate, Settings};
use evtol_mission::mission::pitch::AttitudeSpec;
use evtol_mission::mission::plan::{MissionParams, ReserveKind};
use evtol_mission::mission::sizing::{size, BatteryRule, Rules, Scaling};
use evtol_mission::physics::atmosphere::Atmosphere;
use evtol_mission::physics::G;
use evtol_mission::vocab::Landing;
use std::path::Path;

/// The mission both runs fly: a 25 km route with the 20-minute rotorcraft reserve, held level.
const MISSION: &str = "attitude = \"level\"\natmosphere = \"isa\"\n[reserve]\npreset = \"14cfr91.151-rotorcraft\"\n\
                       [mission]\ndistance_km = 25\ntolerance = 1e-4\n";

#[test]
fn a_sized_file_flies_its_mission_again() {
    let s = Scratch::new("sizing-again");
    let (o, out) = s.run("size", &format!("study = \"sizing\"\naircraft = [\"s4-like-p42a\"]\n{MISSION}"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = out.join("sizing.parquet");
    assert_eq!(common::texts(&table, "converged"), ["true"]);
    let (mtow, energy) = (floats(&table, "mtow_kg")[0], floats(&table, "mission_energy_kwh")[0]);
    // The closure: the weights add to the mass flown, within the default 0.01 kg.
    assert!(floats(&table, "closure_error_kg")[0].abs() < 0.01);
    // The pack: its strings of 200 P42A cells (15.12 Wh each at 3.6 V nominal) hold the
    // energy's order, 1.42 times their 70 g each.
    let strings = floats(&table, "battery_parallel")[0];
    assert!((floats(&table, "battery_kg")[0] - strings * 200.0 * 0.070 * 1.42).abs() < 1e-6);
    // Its catalog file, flown through the missions study over the folder it was written to.
    let files: Vec<_> = std::fs::read_dir(out.join("catalog"))
        .unwrap()
        .flatten()
        .filter(|e| e.path().extension().is_some_and(|x| x == "toml"))
        .collect();
    assert_eq!(files.len(), 1);
    let id = files[0].path().file_stem().unwrap().to_string_lossy().into_owned();
    let catalog = out.join("catalog").display().to_string();
    // (summaries only: steps sized by the tolerance, as the sizing flew them)
    let body =
        format!("catalog = {catalog:?}\naircraft = [\"{id}\"]\n{MISSION}[outputs]\ntraces = false\nrotors = false\n");
    let (o, again) = s.run("again", &body);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary = again.join("summary.parquet");
    let file = catalog::load(&files[0].path()).unwrap();
    assert_eq!(file.mass, mtow);
    // Its tail at the template's volume coefficients over the held arm: the tailplane's area
    // grows as the wing's area times its chord, the fin's as the area times the span; with the
    // aspect ratio held both go as the wing's area to the 1.5.
    let template = catalog::load(Path::new("catalog/s4-like-p42a.toml")).unwrap();
    let (t, f) = (template.weights.unwrap().tail.unwrap(), file.weights.clone().unwrap().tail.unwrap());
    let k = (file.wing.area / template.wing.area).powf(1.5);
    assert!((f.0.area / t.0.area / k - 1.0).abs() < 1e-9 && (f.1.area / t.1.area / k - 1.0).abs() < 1e-9);
    assert!(floats(&table, "horizontal_tail_kg")[0] > 0.0 && floats(&table, "vertical_tail_kg")[0] > 0.0);
    let flown: f64 = floats(&summary, "total_energy_kwh").iter().sum();
    assert!((flown / energy - 1.0).abs() < 1e-12, "flown again {flown} kWh, sized {energy} kWh");
    assert!(common::texts(&summary, "status").iter().all(|s| s != "failed"));
    // Its payload-range diagram: at its payload (the greatest, at the sized mass) it flies the
    // route it was sized to, and a little farther, its pack's strings rounded up.
    let mission = MISSION.replace("distance_km = 25\n", "");
    let body = format!("study = \"payload_range\"\ncatalog = {catalog:?}\naircraft = [\"{id}\"]\n{mission}");
    let (o, diagram) = s.run("diagram", &format!("{body}[payload_range]\npoints = 2\n"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = diagram.join("payload_range.parquet");
    assert_eq!(floats(&t, "takeoff_mass_kg")[0], mtow);
    let range = floats(&t, "range_km")[0];
    assert!((25.0..27.5).contains(&range), "{range} km at the sized payload, sized to 25 km");
}

#[test]
fn a_sizing_that_cannot_close_says_why() {
    // The VX4-like on P42A cells over 50 km: each kg added asks more than a kg (its battery
    // alone some 0.46 kg), so no mass closes; the run exits 3 with the row failed, and the other
    // aircraft's sizing is written.
    let s = Scratch::new("sizing-close");
    let body = format!(
        "study = \"sizing\"\naircraft = [\"vx4-like-p42a\", \"s4-like-p42a\"]\n{}",
        MISSION.replace("distance_km = 25", "distance_km = 50")
    );
    let (o, out) = s.run("far", &body);
    assert_eq!(o.status.code(), Some(3), "{}", String::from_utf8_lossy(&o.stderr));
    let table = out.join("sizing.parquet");
    let (aircraft, status, reason) =
        (common::texts(&table, "aircraft"), common::texts(&table, "status"), common::texts(&table, "reason"));
    let vx4 = aircraft.iter().position(|a| a == "vx4-like-p42a").unwrap();
    assert_eq!(status[vx4], "failed");
    assert!(reason[vx4].starts_with("no mass closes: "), "{}", reason[vx4]);
    let s4 = aircraft.iter().position(|a| a == "s4-like-p42a").unwrap();
    assert_eq!(status[s4], "ok", "{}", reason[s4]);
}

#[test]
fn a_pack_whose_strings_ask_for_more_than_they_hold_says_so() {
    // The S4-like on 200 Wh/kg cells at 350 N/m^2 and 1,520 N/m^2, cruising at 50 m/s: each
    // string raised lands the pack as far below its floor as before (its own mass's hover
    // and reserve draw what it adds), so the loop stops there instead of adding strings until
    // its iterations run out.
    let s = Scratch::new("sizing-pack");
    let mission = MISSION.replace("tolerance = 1e-4\n", "tolerance = 1e-4\ncruise_speed_mps = 50\n");
    let body = format!(
        "study = \"sizing\"\naircraft = [\"s4-like-p42a\"]\n{mission}[sizing]\ndisk_loading_n_m2 = 350\n\
         wing_loading_n_m2 = 1520\ncell_specific_energy_wh_kg = 200\n"
    );
    let (o, out) = s.run("pack", &body);
    assert_eq!(o.status.code(), Some(3), "{}", String::from_utf8_lossy(&o.stderr));
    let table = out.join("sizing.parquet");
    let reason = &common::texts(&table, "reason")[0];
    assert!(reason.starts_with("no pack closes: with ") && reason.contains("below its floor"), "{reason}");
    // (each raise re-closes the mass, a few flights each: far fewer than 50 raises)
    assert!(floats(&table, "iterations")[0] < 100.0);
}

#[test]
fn a_swept_rule_is_the_rule_flown() {
    // The hover disk loading swept: each row holds its own (the rotors scaled to it exactly),
    // in its p_ column; a heavier loading makes smaller rotors, whose blades and hubs weigh less.
    let s = Scratch::new("sizing-swept");
    let body = format!(
        "study = \"sizing\"\naircraft = [\"s4-like-p42a\"]\n{MISSION}\n[[sweep]]\n[sweep.parameters]\n\
         \"sizing.disk_loading_n_m2\" = [400, 600]\n"
    );
    let (o, out) = s.run("swept", &body);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = out.join("sizing.parquet");
    let (swept, held) = (floats(&table, "p_sizing_disk_loading_n_m2"), floats(&table, "disk_loading_n_m2"));
    assert_eq!(swept.len(), 2);
    for (s, h) in swept.iter().zip(&held) {
        assert!((h / s - 1.0).abs() < 1e-12, "{h} held for {s} swept");
    }
    let rotors: Vec<f64> =
        floats(&table, "blades_kg").iter().zip(floats(&table, "hubs_kg")).map(|(b, h)| b + h).collect();
    let (light, heavy) = if swept[0] < swept[1] { (0, 1) } else { (1, 0) };
    assert!(rotors[heavy] < rotors[light], "{rotors:?}");
}

#[test]
fn cells_of_a_given_specific_energy_weigh_their_energy_over_it() {
    // Two cell technologies by two disk loadings: each pack's cells weigh their energy (the
    // P42A's, 4.2 Ah over its OCV curve) over the specific energy swept, times 1.42 for the pack;
    // better cells close a lighter aircraft. With plots, the run draws the Pareto front, the
    // carpet (two swept variables) and each sized aircraft's payload-range, and its page.
    let s = Scratch::new("sizing-cells");
    let body = format!(
        "study = \"sizing\"\naircraft = [\"s4-like-p42a\"]\n{MISSION}[outputs]\nplots = true\n[[sweep]]\n\
         mode = \"cartesian\"\n[sweep.parameters]\n\"sizing.cell_specific_energy_wh_kg\" = [250, 300]\n\
         \"sizing.disk_loading_n_m2\" = [400, 500]\n"
    );
    let (o, out) = s.run("cells", &body);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = out.join("sizing.parquet");
    let cell = catalog::load(Path::new("catalog/s4-like-p42a.toml")).unwrap().pack.unwrap().cell.energy();
    let (swept, held) =
        (floats(&table, "p_sizing_cell_specific_energy_wh_kg"), floats(&table, "cell_specific_energy_wh_kg"));
    let (strings, battery, mtow) =
        (floats(&table, "battery_parallel"), floats(&table, "battery_kg"), floats(&table, "mtow_kg"));
    let dl = floats(&table, "p_sizing_disk_loading_n_m2");
    assert_eq!(swept.len(), 4);
    for i in 0..4 {
        assert_eq!(swept[i], held[i]);
        let cells = strings[i] * 200.0 * cell / (swept[i] * 3600.0);
        assert!(
            (battery[i] - 1.42 * cells).abs() < 1e-9,
            "{} kg for {} cells' {cells} kg",
            battery[i],
            strings[i] * 200.0
        );
    }
    for i in 0..4 {
        for j in 0..4 {
            if dl[i] == dl[j] && swept[i] < swept[j] {
                assert!(mtow[j] < mtow[i], "{} kg at {} Wh/kg, {} kg at {}", mtow[j], swept[j], mtow[i], swept[i]);
            }
        }
    }
    for f in ["sizing_pareto.png", "sizing_carpet.png", "sizing_payload_range.png"] {
        assert!(out.join("plots").join(f).is_file(), "{f}");
    }
    let page = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(page.contains("<h2>Designs</h2>") && page.contains("s4-like-p42a"), "{}", &page[..page.len().min(2000)]);
}

#[test]
fn a_rule_given_twice_is_refused_at_load() {
    let s = Scratch::new("sizing-refused");
    let body = format!(
        "study = \"sizing\"\naircraft = [\"s4-like-p42a\"]\n{MISSION}\n[sizing]\nrotors = \"diameter\"\n\
         disk_loading_n_m2 = 500\n"
    );
    let (o, _) = s.run("twice", &body);
    assert_eq!(o.status.code(), Some(1), "a bad pipeline file");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("sizing.disk_loading_n_m2") && err.contains("hold their diameter"), "{err}");
}

#[test]
fn the_ideal_store_closes_at_its_loadings() {
    // The S4-like with an ideal store of 250 Wh/kg at pack level, in process: the closed mass's
    // weights add to it, the hover disks carry it at the template's disk loading, the wing at
    // its wing loading, and the store is the mission's energy (all of it usable).
    let path = Path::new("catalog/s4-like.toml");
    let mut table = catalog::load_table(path).unwrap();
    let weights: toml::Table = toml::from_str(
        "payload_kg = 454\nfuselage_length_m = 7.3\nfuselage_width_m = 1.5\nfuselage_height_m = 1.5\n\
         tail_arm_m = 3.3\nwing_thickness_ratio = 0.18\nlanding_gear = \"wheels\"\nflap_frequency_per_rev = 1.25\n\
         avionics_kg = 15\npack_specific_energy_wh_kg = 250\n",
    )
    .unwrap();
    table.insert("weights".into(), toml::Value::Table(weights));
    let template = catalog::from_table(path, table.clone()).unwrap();
    let mut params = MissionParams { attitude: AttitudeSpec::LEVEL, distance_km: 25.0, ..MissionParams::default() };
    params.reserve_rule.rule = ReserveKind::Time;
    let settings = Settings { atmosphere: Atmosphere::ISA, ..Settings::default() };
    let rules = Rules {
        disk_loading: Scaling::Loading(None),
        wing_loading: Scaling::Loading(None),
        aspect_ratio: None,
        battery: BatteryRule::Mission,
        usable: 1.0,
        motor_margin: 0.1,
        tolerance: 0.01,
        max_iterations: 50,
        max_mass: 20_000.0,
        cell_specific_energy: None,
    };
    let sized = size(path, &table, &params, Landing::Vertical, settings, &rules).unwrap();
    let m = sized.aircraft.mass;
    assert!((sized.weights.total() - m).abs() < 0.01);
    let disks = |a: &catalog::Aircraft| a.groups.iter().map(|g| g.count as f64 * g.rotor.disk_area()).sum::<f64>();
    let template_dl = template.mass * G / disks(&template);
    assert!((m * G / disks(&sized.aircraft) / template_dl - 1.0).abs() < 1e-12);
    assert!((m / sized.aircraft.wing.area / (template.mass / template.wing.area) - 1.0).abs() < 1e-12);
    // (the store rounded up to the Wh)
    assert!((0.0..3600.0).contains(&(sized.aircraft.battery_energy - sized.mission_energy)));
    assert!((sized.weights.battery - sized.mission_energy / (250.0 * 3600.0)).abs() < 1e-9);
    // Flown again from its table, the same energy.
    let again = catalog::from_table(path, sized.table.clone()).unwrap();
    let (main, reserve) = evaluate(&again, &params, Landing::Vertical, settings);
    assert_eq!(main.total_energy + reserve.total_energy, sized.mission_energy);
}
