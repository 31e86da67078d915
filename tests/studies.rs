//! The trends the paper states for its transition study (Sec. 3.2), from the shipped
//! `pipelines/transition-study.toml` (the generic aircraft, both landings).

use evtol_mission::mission::evaluate::MissionResult;
use evtol_mission::physics::trim::Role;
use evtol_mission::physics::G;
use evtol_mission::study::mission::Outcome;
use evtol_mission::vocab::{Landing, Mission, SegmentKind};
use std::path::Path;
use std::sync::OnceLock;

struct Study {
    mass: f64,
    tilt: usize,
    lift: usize,
    vertical: MissionResult,
    non_vertical: MissionResult,
}

fn study() -> &'static Study {
    static S: OnceLock<Study> = OnceLock::new();
    S.get_or_init(|| {
        let (plan, _) = evtol_mission::study::load(Path::new("pipelines/transition-study.toml")).unwrap();
        let r = evtol_mission::study::mission::evaluate_case(&plan, &plan.cases[0]);
        let Outcome::Flown { aircraft, results } = r.outcome else { panic!("generic-tilt loads") };
        let pick = |l: Landing| results.iter().find(|m| m.mission == Mission::Main && m.landing == l).unwrap().clone();
        Study {
            mass: aircraft.mass,
            tilt: aircraft.groups.iter().position(|g| g.role == Role::Tilt).unwrap(),
            lift: aircraft.groups.iter().position(|g| g.role == Role::Lift).unwrap(),
            vertical: pick(Landing::Vertical),
            non_vertical: pick(Landing::NonVertical),
        }
    })
}

#[test]
fn wing_lift_is_negative_early_in_the_climb_while_the_climb_angle_is_large() {
    // Sec. 3.2.1: level attitude, so alpha = incidence - gamma: a steep climb puts the wing at a
    // large negative angle of attack and it pushes down.
    let s = study();
    let t = &s.vertical.segment(SegmentKind::TransitionClimb).unwrap().trace;
    // Above gamma = 5 deg, alpha = 0.5 - gamma is below the section's zero-lift angle (-2.76 deg
    // for the DU 96-W-180, SOURCES.md) by a margin: the lift is negative.
    let steep: Vec<usize> =
        (0..t.len()).filter(|&i| t.gamma[i] > 5f64.to_radians() && t.vx[i].hypot(t.vz[i]) > 1.0).collect();
    assert!(steep.len() > 500, "{} steep steps", steep.len());
    assert!(steep.iter().all(|&i| t.lift[i] < 0.0), "lift at gamma > 5 deg must be negative");
    // The most negative lift comes while the climb is still steep.
    let worst = (0..t.len()).min_by(|&a, &b| t.lift[a].total_cmp(&t.lift[b])).unwrap();
    assert!(
        t.gamma[worst] > 3f64.to_radians() && t.lift[worst] < -0.2 * s.mass * G,
        "{} N at {} deg",
        t.lift[worst],
        t.gamma[worst].to_degrees()
    );
    // ... and positive once the climb flattens out, carrying most of the weight at the end.
    let end = t.len() - 1;
    assert!(t.lift[end] > 0.9 * s.mass * G, "{} N at the end of the climb", t.lift[end]);
}

#[test]
fn lift_rotors_nearly_idle_at_the_start_of_the_vertical_landing_descent() {
    // Sec. 3.2.2: the wing still carries the aircraft at 70 m/s; with 0.5 deg incidence the rear
    // lift rotors carry under 2 % of the weight (their profile power stays: constant tip speed).
    let s = study();
    let t = &s.vertical.segment(SegmentKind::TransitionDescent).unwrap().trace;
    let lift_thrust = t.groups[s.lift].thrust[0];
    assert!(lift_thrust < 0.02 * s.mass * G, "{lift_thrust} N");
}

#[test]
fn tilt_rotors_tilt_back_past_90_deg_to_slow_the_vertical_landing() {
    // Sec. 3.2.2, Fig. 43: the tiltrotor tilts backwards to decelerate.
    let s = study();
    let t = &s.vertical.segment(SegmentKind::TransitionDescent).unwrap().trace;
    let most = t.groups[s.tilt].shaft.iter().cloned().fold(f64::MIN, f64::max);
    assert!(most > 95f64.to_radians(), "{} deg", most.to_degrees());
}

#[test]
fn the_descent_power_has_a_bucket() {
    // Sec. 3.2.2, Fig. 42: power falls as the wing and deceleration relieve the rotors, then rises
    // as the lift moves back onto them.
    let s = study();
    for m in [&s.vertical, &s.non_vertical] {
        let p = &m.segment(SegmentKind::TransitionDescent).unwrap().trace.power;
        let (start, end) = (p[0], p[p.len() - 1]);
        let low = p.iter().cloned().fold(f64::MAX, f64::min);
        assert!(low < 0.75 * start && low < 0.75 * end, "{:?}: {start} .. {low} .. {end}", m.landing);
    }
}

#[test]
fn the_vertical_landing_costs_less_energy() {
    // Sec. 3.2.3 and Table 6: the vertical landing leaves more energy for cruise.
    let s = study();
    let descent = |m: &MissionResult| m.segment(SegmentKind::TransitionDescent).unwrap().energy;
    assert!(descent(&s.vertical) < descent(&s.non_vertical));
    assert!(s.vertical.noncruise_energy < s.non_vertical.noncruise_energy);
    assert!(s.vertical.range > s.non_vertical.range);
}
