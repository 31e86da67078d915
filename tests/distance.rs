//! Missions of a given distance (`mission.distance_km`): the main cruise is what the
//! transitions leave of the ground distance, the reserve follows its rule, and the battery is
//! judged against the route: the energy (or charge) left at each landing, the margin once the
//! reserve is kept, and whether the route flies.

use evtol_mission::catalog;
use evtol_mission::mission::evaluate::{evaluate, MissionResult, Settings, Status};
use evtol_mission::mission::plan::MissionParams;
use evtol_mission::vocab::{Landing, SegmentKind};
use std::path::Path;

fn fly(id: &str, distance_km: f64) -> (MissionResult, MissionResult) {
    let a = catalog::load(Path::new(&format!("catalog/{id}.toml"))).unwrap();
    let params = MissionParams { distance_km, ..MissionParams::default() };
    evaluate(&a, &params, Landing::Vertical, Settings::default())
}

/// The ground distance a main mission flew, m: its transitions' and its cruise's.
fn ground(m: &MissionResult) -> f64 {
    m.segments.iter().map(|s| s.distance).sum()
}

#[test]
fn a_route_as_long_as_the_range_max_mission_uses_the_same_energy() {
    // Range-max (distance 0): the main cruise spends every joule of the store (Eq. 36). Flown
    // as a route of that mission's own ground distance, the cruise is the same, so is the energy.
    let (open, _) = fly("s4-like", 0.0);
    let a = catalog::load(Path::new("catalog/s4-like.toml")).unwrap();
    assert!((open.total_energy / a.battery_energy - 1.0).abs() < 1e-9, "range-max spends the store");
    let (route, _) = fly("s4-like", ground(&open) / 1e3);
    assert!(
        (route.total_energy / open.total_energy - 1.0).abs() < 1e-6,
        "{} against {}",
        route.total_energy,
        open.total_energy
    );
    assert!((ground(&route) / ground(&open) - 1.0).abs() < 1e-9);
    // It leaves nothing for the reserve: the route fails, short by the reserve's energy.
    let r = route.route.unwrap();
    assert!(!r.feasible && route.status == Status::Failed, "{}", route.reason);
    assert!(route.reason.starts_with("route: ") && route.reason.contains("short by"), "{}", route.reason);
    assert!(r.landing_energy.unwrap().abs() < 1e-6 * a.battery_energy);
}

#[test]
fn the_charge_left_falls_with_the_distance_and_the_block_time_grows() {
    for id in ["s4-like", "s4-like-p42a"] {
        let mut last: Option<(f64, f64)> = None;
        for d in [20.0, 40.0, 60.0, 80.0, 100.0] {
            let (main, reserve) = fly(id, d);
            let r = main.route.unwrap();
            assert!(r.feasible, "{id} {d} km: {}", main.reason);
            assert!((ground(&main) - d * 1e3).abs() < 1e-6, "{id}: the main mission covers the route");
            let left = match (r.landing_energy, main.pack) {
                (Some(e), None) => e,
                (None, Some(p)) => p.landing_soc,
                other => panic!("{id}: {other:?}"),
            };
            let time: f64 = main.segments.iter().map(|s| s.duration).sum();
            if let Some((l, t)) = last {
                assert!(left < l && time > t, "{id} at {d} km: {left} after {l}, {time} s after {t} s");
            }
            last = Some((left, time));
            // The paper's reserve: 10 % of the route's cruise, at the reserve's speed (70 m/s).
            let cruise =
                |m: &MissionResult| m.segments.iter().find(|s| s.kind == SegmentKind::Cruise).unwrap().distance;
            assert!((cruise(&reserve) / cruise(&main) - 0.1).abs() < 1e-9);
        }
    }
}

#[test]
fn a_route_shorter_than_its_transitions_fails_and_says_so() {
    let (main, reserve) = fly("s4-like", 1.0);
    assert_eq!(main.status, Status::Failed);
    assert!(
        main.reason.contains("the transitions alone cover") && main.reason.contains("1 km route"),
        "{}",
        main.reason
    );
    assert_eq!(reserve.status, Status::Failed);
}

#[test]
fn a_distance_the_model_cannot_mean_is_refused() {
    let mut p = MissionParams { distance_km: -5.0, ..MissionParams::default() };
    let (field, reason) = p.validate().unwrap_err();
    assert_eq!(field, "distance_km");
    assert!(reason.contains("[0, 20000] km"), "{reason}");
    p.distance_km = f64::NAN;
    assert!(p.validate().is_err());
}
