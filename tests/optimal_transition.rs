//! The optimal transition (`study = "optimal_transition"`): the search finds a known minimum,
//! and what it returns keeps every limit, even one that Table 5's trajectory breaks.

use evtol_mission::catalog;
use evtol_mission::mission::evaluate::Settings;
use evtol_mission::mission::fly::{fly_segment, Keep, Stepping};
use evtol_mission::mission::plan::MissionParams;
use evtol_mission::physics::atmosphere::Atmosphere;
use evtol_mission::study::optimal::{minimize, search, Limits, Transition};
use evtol_mission::study::optimal::{Objective, OptimalSpec};
use evtol_mission::vocab::{Landing, Mission, SegmentKind};
use std::path::Path;

#[test]
fn the_search_finds_the_minimum_of_a_bowl_cut_by_a_wall() {
    // (x - 3)^2 + 10 (y + 1)^2 + (z - 0.5)^2, with x <= 2 enforced as the study enforces its
    // limits (a penalty above every allowed value): the constrained minimum is (2, -1, 0.5).
    let f = |p: &[f64]| {
        let v = (p[0] - 3.0).powi(2) + 10.0 * (p[1] + 1.0).powi(2) + (p[2] - 0.5).powi(2);
        if p[0] > 2.0 {
            1e3 + v
        } else {
            v
        }
    };
    let (x, cost, evaluations) = minimize(f, &[0.0, 0.0, 0.0], &[0.5, 0.5, 0.5], 2000);
    assert!((x[0] - 2.0).abs() < 1e-3 && (x[1] + 1.0).abs() < 1e-3 && (x[2] - 0.5).abs() < 1e-3, "{x:?}");
    assert!((cost - 1.0).abs() < 1e-5 && evaluations > 10, "{cost} after {evaluations}");
}

fn climb_extremes(a: &evtol_mission::catalog::Aircraft, params: &MissionParams) -> (f64, f64) {
    let plan = params.plan(Mission::Main, Landing::Vertical);
    let seg = plan.iter().find(|s| s.kind == SegmentKind::TransitionClimb).unwrap();
    let r = fly_segment(a, seg, Atmosphere::PAPER, Stepping::Fixed(params.dt_s), Keep::Everything);
    let max = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    (max(&r.trace.ax), max(&r.trace.vz))
}

#[test]
fn the_optimum_keeps_every_limit_and_saves_energy_where_table_5_is_allowed() {
    let a = catalog::load(Path::new("catalog/generic-tilt.toml")).unwrap();
    let params = MissionParams::default();
    let settings = Settings::default();
    let spec = OptimalSpec::default();
    let found = search(&a, &params, Transition::Climb, Objective::Energy, settings, &spec);
    assert!(found.paper_feasible && found.feasible);
    assert!(found.energy < 0.95 * found.paper_energy, "{} against {}", found.energy, found.paper_energy);
    let mut best = params;
    best.climb = found.best;
    let (ax, vz) = climb_extremes(&a, &best);
    assert!(ax <= 0.15 * evtol_mission::physics::G * (1.0 + 1e-9) && vz <= 7.62 * (1.0 + 1e-9), "{ax} m/s^2, {vz} m/s");
    // Table 5's climb peaks at 0.084 g of horizontal acceleration (70 m/s x max g'(t) / g(T) for
    // a = 100 s, b = 3). Allow only 0.07 g: Table 5 breaks it, the search must find a trajectory
    // that keeps it, and the answer is flown again and checked. (Eq. 27 under the settling rule
    // cannot go below about 0.064 g: near b = 2, a <= 204 / sqrt(ln 100) = 95 s, and the peak of
    // g' is 0.858 / a, so 70 x 0.00903 = 0.63 m/s^2.)
    let (paper_ax, _) = climb_extremes(&a, &params);
    assert!((paper_ax / evtol_mission::physics::G - 0.084).abs() < 0.002, "{paper_ax}");
    let tight = OptimalSpec { max_longitudinal_g: 0.07, ..spec };
    let found = search(&a, &params, Transition::Climb, Objective::Energy, settings, &tight);
    assert!(!found.paper_feasible);
    assert!(found.feasible, "a climb within 0.07 g exists");
    best.climb = found.best;
    let (ax, _) = climb_extremes(&a, &best);
    assert!(ax <= 0.07 * evtol_mission::physics::G * (1.0 + 1e-9), "{ax} m/s^2");
    let plan = best.plan(Mission::Main, Landing::Vertical);
    let seg = plan.iter().find(|s| s.kind == SegmentKind::TransitionClimb).unwrap();
    let r = fly_segment(&a, seg, Atmosphere::PAPER, Stepping::Fixed(params.dt_s), Keep::Everything);
    assert_eq!(Limits::of(&tight).broken(&r), 0);
}
