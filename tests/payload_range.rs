//! Payload-range (`study = "payload_range"`): each payload's range is the route that payload
//! flies with its reserve exactly kept, lighter payloads fly farther, a sized aircraft carries
//! its payload as far as the route it was sized to, and a diagram that cannot be drawn says why.

mod common;

use common::{floats, texts, Scratch};
use evtol_mission::catalog;
use evtol_mission::mission::evaluate::{evaluate, Settings};
use evtol_mission::mission::payload_range::diagram;
use evtol_mission::mission::pitch::AttitudeSpec;
use evtol_mission::mission::plan::MissionParams;
use evtol_mission::physics::atmosphere::Atmosphere;
use evtol_mission::vocab::Landing;
use std::path::Path;

#[test]
fn each_payloads_range_is_the_route_it_flies_with_its_reserve_exactly_kept() {
    // The S4-like on its ideal store, held level, with the paper's reserve: three payloads from
    // 400 kg to none. Flown as a route of its range, each point's mission leaves exactly the
    // reserve's energy (the range is where the store runs out, Eq. 36 with the reserve kept,
    // plus the ground the transitions cover).
    let aircraft = catalog::load(Path::new("catalog/s4-like.toml")).unwrap();
    let params = MissionParams { attitude: AttitudeSpec::LEVEL, ..MissionParams::default() };
    let settings = Settings { atmosphere: Atmosphere::ISA, ..Settings::default() };
    let empty = aircraft.mass - 400.0;
    let points = diagram(&aircraft, &params, Landing::Vertical, settings, empty, 400.0, 3);
    assert_eq!(points.iter().map(|p| p.payload).collect::<Vec<_>>(), [400.0, 200.0, 0.0]);
    assert!(points[0].at_mass_limit && !points[1].at_mass_limit);
    let mut last = 0.0;
    for p in &points {
        assert!(p.feasible, "{p:?}");
        assert_eq!(p.mass, empty + p.payload);
        let range = p.range.unwrap();
        // Lighter flies farther: less induced drag and less hover power for the same store.
        assert!(range > last, "{range} m at {} kg after {last} m", p.payload);
        last = range;
        let mut a = aircraft.clone();
        a.mass = p.mass;
        let route = MissionParams { distance_km: range / 1e3, ..params };
        let (main, reserve) = evaluate(&a, &route, Landing::Vertical, settings);
        let margin = main.route.unwrap().reserve_margin.unwrap();
        assert!(
            margin.abs() < 1e-6 * aircraft.battery_energy,
            "{} kg over {:.3} km: {margin} J left beyond the reserve ({} J drawn)",
            p.mass,
            range / 1e3,
            main.total_energy + reserve.total_energy
        );
    }
}

/// A diagram of three points, the S4-like on P42A cells held level with the rotorcraft reserve.
const DIAGRAM: &str = "study = \"payload_range\"\nattitude = \"level\"\natmosphere = \"isa\"\n[reserve]\n\
                       preset = \"14cfr91.151-rotorcraft\"\n[payload_range]\npoints = 3\n";

#[test]
fn the_diagram_runs_from_the_greatest_payload_to_none() {
    let s = Scratch::new("payload-range-run");
    let (o, out) = s.run("diagram", &format!("aircraft = [\"s4-like-p42a\"]\n{DIAGRAM}[outputs]\nplots = true\n"));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = out.join("payload_range.parquet");
    let (payload, mass, oew) =
        (floats(&t, "payload_kg"), floats(&t, "takeoff_mass_kg"), floats(&t, "operating_empty_mass_kg"));
    // The file's 454 kg payload at its 2,177 kg leaves 1,723 kg empty; its greatest take-off
    // mass, 2,404 kg, then carries 681 kg.
    let file = catalog::load(Path::new("catalog/s4-like-p42a.toml")).unwrap();
    let empty = file.mass - file.weights.as_ref().unwrap().payload;
    let greatest = file.certified.1.unwrap();
    assert_eq!(payload, [greatest - empty, (greatest - empty) / 2.0, 0.0]);
    assert_eq!(mass[0], greatest);
    for i in 0..3 {
        assert_eq!(mass[i], oew[i] + payload[i]);
    }
    assert_eq!(texts(&t, "at_mass_limit"), ["true", "false", "false"]);
    assert_eq!(texts(&t, "feasible"), ["true", "true", "true"]);
    let range = floats(&t, "range_km");
    assert!(range[0] < range[1] && range[1] < range[2], "{range:?}");
    // The pack ends each flight at one of its limits, named.
    assert!(texts(&t, "range_limit").iter().all(|l| !l.is_empty()));
    assert!(out.join("plots").join("payload_range.png").is_file());
}

#[test]
fn a_route_is_refused_and_an_aircraft_without_a_payload_fails_alone() {
    let s = Scratch::new("payload-range-bad");
    // A route's distance is what the diagram finds: refused before anything flies.
    let (o, out) = s.run("route", &format!("aircraft = [\"s4-like-p42a\"]\n{DIAGRAM}[mission]\ndistance_km = 25\n"));
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("mission.distance_km") && err.contains("remove"), "{err}");
    assert!(!out.exists(), "a refused run writes nothing");
    // The S4-like's file has no [weights]: its case fails naming the field, the other's is written.
    let (o, out) = s.run("payload", &format!("aircraft = [\"s4-like\", \"s4-like-p42a\"]\n{DIAGRAM}"));
    assert_eq!(o.status.code(), Some(3), "{}", String::from_utf8_lossy(&o.stderr));
    let t = out.join("payload_range.parquet");
    let (aircraft, reason) = (texts(&t, "aircraft"), texts(&t, "reason"));
    let bare = aircraft.iter().position(|a| a == "s4-like").unwrap();
    assert!(
        reason[bare].contains("weights.payload_kg") && reason[bare].contains("catalog/s4-like.toml"),
        "{}",
        reason[bare]
    );
    assert_eq!(aircraft.iter().filter(|a| *a == "s4-like-p42a").count(), 3);
}
