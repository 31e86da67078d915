//! The paper's figures from a run's results: the transition climb and descent (Figs. 26-30,
//! 32-33, 36-38, 40-43), the whole mission (Figs. 44, 48), the configuration comparison (Figs. 46,
//! 47) and the tilt study (Figs. 12, 13, 22-24). Reads results; computes nothing but components.

use super::plots::{figure, Panel, Series};
use crate::catalog::Aircraft;
use crate::mission::evaluate::MissionResult;
use crate::mission::fly::Trace;
use crate::mission::stand::RotorPoint;
use crate::mission::tilt::TiltPoint;
use crate::output::present::Flown;
use crate::physics::trim::Role;
use crate::vocab::{Mission, SegmentKind};
use std::path::Path;

/// One line of the mission figures: an aircraft's case flown with one landing.
struct Line<'a> {
    label: String,
    aircraft: &'a Aircraft,
    result: &'a MissionResult,
}

fn lines<'a>(flown: &[Flown<'a>]) -> Vec<Line<'a>> {
    let per_aircraft = |id: &str| flown.iter().filter(|f| f.aircraft_id == id).count();
    let mut out = Vec::new();
    for f in flown {
        for m in f.missions.iter().filter(|m| m.mission == Mission::Main) {
            let case = if per_aircraft(f.aircraft_id) > 1 { format!(" {}", f.case_id) } else { String::new() };
            let label = format!("{}{case} {}", f.aircraft_id, m.landing.name());
            out.push(Line { label, aircraft: f.aircraft, result: m });
        }
    }
    out
}

fn segment<'a>(l: &Line<'a>, kind: SegmentKind) -> Option<&'a Trace> {
    l.result.segment(kind).map(|s| &s.trace).filter(|t| !t.is_empty())
}

/// One series per line, of a quantity of a segment's trace against another.
fn per_line(ls: &[&Line], kind: SegmentKind, f: impl Fn(&Line, &Trace, usize) -> (f64, f64)) -> Vec<Series> {
    ls.iter()
        .filter_map(|l| {
            let t = segment(l, kind)?;
            Some(Series {
                above: Vec::new(),
                name: l.label.clone(),
                points: (0..t.len()).map(|i| f(l, t, i)).collect(),
            })
        })
        .collect()
}

/// Flight-path angle, deg; undefined (NaN, not drawn) below 0.5 m/s, where the aircraft is
/// all but at rest and atan2 returns 0 for no direction at all.
fn gamma_deg(t: &Trace, i: usize) -> f64 {
    if t.vx[i].hypot(t.vz[i]) < 0.5 {
        f64::NAN
    } else {
        t.gamma[i].to_degrees()
    }
}

/// Components of the wing's forces: (lift_x, lift_z, drag_x, drag_z), N.
fn aero(t: &Trace, i: usize) -> (f64, f64, f64, f64) {
    let (s, c) = t.gamma[i].sin_cos();
    (-t.lift[i] * s, t.lift[i] * c, -t.drag[i] * c, -t.drag[i] * s)
}

fn sum_thrust(t: &Trace, i: usize, z: bool) -> f64 {
    t.groups.iter().map(|g| if z { g.thrust_z[i] } else { g.thrust_x[i] }).sum()
}

fn transition_figures(
    dir: &Path,
    ls: &[&Line],
    kind: SegmentKind,
    numbers: [u32; 7],
    what: &str,
) -> Result<Vec<String>, String> {
    let mut written = Vec::new();
    let mut save = |name: String, title: String, panels: Vec<Panel>, cols: usize| -> Result<(), String> {
        let name = name.replace(' ', "_");
        figure(&dir.join(&name), &title, &panels, cols)?;
        written.push(name);
        Ok(())
    };
    let [kin, path, coef, vert, horiz, power, shaft] = numbers;
    let t = "time in segment, s";
    save(
        format!("fig{kin}_{what}_kinematics.png"),
        format!("Fig. {kin}: {what} kinematics"),
        vec![
            Panel::new("(a) vertical translation", t, "altitude, m", per_line(ls, kind, |_, tr, i| (tr.t[i], tr.h[i]))),
            Panel::new("(b) vertical velocity", t, "V_z, m/s", per_line(ls, kind, |_, tr, i| (tr.t[i], tr.vz[i]))),
            Panel::new(
                "(c) vertical acceleration",
                t,
                "a_z, m/s^2",
                per_line(ls, kind, |_, tr, i| (tr.t[i], tr.az[i])),
            ),
            Panel::new(
                "(d) horizontal translation",
                t,
                "distance, m",
                per_line(ls, kind, |_, tr, i| (tr.t[i], tr.x[i])),
            ),
            Panel::new("(e) horizontal velocity", t, "V_x, m/s", per_line(ls, kind, |_, tr, i| (tr.t[i], tr.vx[i]))),
            Panel::new(
                "(f) horizontal acceleration",
                t,
                "a_x, m/s^2",
                per_line(ls, kind, |_, tr, i| (tr.t[i], tr.ax[i])),
            ),
        ],
        3,
    )?;
    save(
        format!("fig{path}_{what}_path.png"),
        format!("Fig. {path}: {what} flight path"),
        vec![
            Panel::new(
                "(a) flight-path angle",
                t,
                "gamma, deg",
                per_line(ls, kind, |_, tr, i| (tr.t[i], gamma_deg(tr, i))),
            ),
            Panel::new(
                "(b) resultant velocity",
                t,
                "V_net, m/s",
                per_line(ls, kind, |_, tr, i| (tr.t[i], tr.vx[i].hypot(tr.vz[i]))),
            ),
            Panel::new(
                "(c) trajectory",
                "horizontal distance, m",
                "altitude, m",
                per_line(ls, kind, |_, tr, i| (tr.x[i], tr.h[i])),
            ),
        ],
        3,
    )?;
    save(
        format!("fig{coef}_{what}_coefficients.png"),
        format!("Fig. {coef}: {what} wing coefficients against flight-path angle"),
        vec![
            Panel::new(
                "(a) lift coefficient",
                "gamma, deg",
                "C_L",
                per_line(ls, kind, |_, tr, i| (gamma_deg(tr, i), tr.cl[i])),
            ),
            Panel::new(
                "(b) drag coefficient",
                "gamma, deg",
                "C_D",
                per_line(ls, kind, |_, tr, i| (gamma_deg(tr, i), tr.cd[i])),
            ),
        ],
        2,
    )?;
    let opposing = |z: bool| {
        let mut v = Vec::new();
        for l in ls {
            let Some(tr) = segment(l, kind) else { continue };
            v.push(Series {
                above: Vec::new(),
                name: format!("{} rotor thrust", l.label),
                points: (0..tr.len()).map(|i| (tr.t[i], sum_thrust(tr, i, z))).collect(),
            });
            v.push(Series {
                above: Vec::new(),
                name: format!("{} lift + drag", l.label),
                points: (0..tr.len())
                    .map(|i| {
                        let (lx, lz, dx, dz) = aero(tr, i);
                        (tr.t[i], if z { lz + dz } else { lx + dx })
                    })
                    .collect(),
            });
        }
        v
    };
    let components = |z: bool| {
        let mut v = Vec::new();
        for l in ls {
            let Some(tr) = segment(l, kind) else { continue };
            let pick = |i: usize, lift: bool| {
                let (lx, lz, dx, dz) = aero(tr, i);
                match (z, lift) {
                    (true, true) => lz,
                    (true, false) => dz,
                    (false, true) => lx,
                    (false, false) => dx,
                }
            };
            v.push(Series {
                above: Vec::new(),
                name: format!("{} lift", l.label),
                points: (0..tr.len()).map(|i| (tr.t[i], pick(i, true))).collect(),
            });
            v.push(Series {
                above: Vec::new(),
                name: format!("{} drag", l.label),
                points: (0..tr.len()).map(|i| (tr.t[i], pick(i, false))).collect(),
            });
        }
        v
    };
    for (number, axis, z) in [(vert, "vertical", true), (horiz, "horizontal", false)] {
        save(
            format!("fig{number}_{what}_{axis}_forces.png"),
            format!("Fig. {number}: {what} {axis} forces"),
            vec![
                Panel::new(&format!("(a) {axis} rotor thrust and wing force"), t, "force, N", opposing(z)),
                Panel::new(&format!("(b) {axis} lift and drag components"), t, "force, N", components(z)),
            ],
            2,
        )?;
    }
    let mut power_series = Vec::new();
    for l in ls {
        let Some(tr) = segment(l, kind) else { continue };
        power_series.push(Series {
            above: Vec::new(),
            name: format!("{} total", l.label),
            points: (0..tr.len()).map(|i| (tr.t[i], tr.power[i] / 1e3)).collect(),
        });
        for (g, gt) in l.aircraft.groups.iter().zip(&tr.groups) {
            power_series.push(Series {
                above: Vec::new(),
                name: format!("{} {}", l.label, g.name),
                points: (0..tr.len()).map(|i| (tr.t[i], gt.total[i] / 1e3)).collect(),
            });
        }
    }
    save(
        format!("fig{power}_{what}_power.png"),
        format!("Fig. {power}: {what} rotor power, total and per rotor group"),
        vec![Panel::new("rotor power", t, "power, kW", power_series)],
        1,
    )?;
    let mut shaft_series = Vec::new();
    for l in ls {
        let Some(tr) = segment(l, kind) else { continue };
        for (g, gt) in l.aircraft.groups.iter().zip(&tr.groups).filter(|(g, _)| g.role == Role::Tilt) {
            shaft_series.push(Series {
                above: Vec::new(),
                name: format!("{} {}", l.label, g.name),
                points: (0..tr.len()).map(|i| (tr.t[i], gt.shaft[i].to_degrees())).collect(),
            });
        }
    }
    save(
        format!("fig{shaft}_{what}_shaft_angle.png"),
        format!("Fig. {shaft}: {what} shaft angle of the tilting rotors"),
        vec![Panel::new("shaft angle (90 deg = vertical)", t, "shaft angle, deg", shaft_series)],
        1,
    )?;
    Ok(written)
}

/// Mission figures of a run's results into `dir`; returns the file names.
pub fn mission_figures(dir: &Path, flown: &[Flown]) -> Result<Vec<String>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let all = lines(flown);
    // The climb does not depend on the landing: one line per aircraft case.
    let mut seen = std::collections::HashSet::new();
    let climbs: Vec<&Line> =
        all.iter().filter(|l| seen.insert(l.label.rsplit_once(' ').map(|x| x.0.to_string()))).collect();
    let climbs: Vec<Line> = climbs
        .iter()
        .map(|l| Line { label: l.label.rsplit_once(' ').map_or(l.label.clone(), |x| x.0.to_string()), ..**l })
        .collect();
    let climb_refs: Vec<&Line> = climbs.iter().collect();
    let all_refs: Vec<&Line> = all.iter().collect();
    let mut written = transition_figures(
        dir,
        &climb_refs,
        SegmentKind::TransitionClimb,
        [26, 27, 28, 29, 30, 32, 33],
        "transition climb",
    )?;
    written.extend(transition_figures(
        dir,
        &all_refs,
        SegmentKind::TransitionDescent,
        [36, 37, 38, 40, 41, 42, 43],
        "transition descent",
    )?);

    let total = |ls: &[&Line], kind: SegmentKind| per_line(ls, kind, |_, tr, i| (tr.t[i], tr.power[i] / 1e3));
    figure(
        &dir.join("fig46_climb_power_comparison.png"),
        "Fig. 46: transition climb power by configuration",
        &[Panel::new(
            "total rotor power",
            "time in segment, s",
            "power, kW",
            total(&climb_refs, SegmentKind::TransitionClimb),
        )],
        1,
    )?;
    figure(
        &dir.join("fig47_descent_power_comparison.png"),
        "Fig. 47: transition descent power by configuration",
        &[Panel::new(
            "total rotor power",
            "time in segment, s",
            "power, kW",
            total(&all_refs, SegmentKind::TransitionDescent),
        )],
        1,
    )?;
    // Whole mission against mission time; the steady cruise is its two end points.
    let mission: Vec<Series> = all
        .iter()
        .map(|l| {
            let mut pts = Vec::new();
            let mut t0 = 0.0;
            for s in &l.result.segments {
                let tr = &s.trace;
                if s.kind == SegmentKind::Cruise {
                    pts.push((t0, tr.power[0] / 1e3));
                    pts.push((t0 + s.duration, tr.power[0] / 1e3));
                } else {
                    pts.extend((0..tr.len()).map(|i| (t0 + tr.t[i], tr.power[i] / 1e3)));
                }
                t0 += s.duration;
            }
            Series { above: Vec::new(), name: l.label.clone(), points: pts }
        })
        .collect();
    figure(
        &dir.join("fig44_48_mission_power.png"),
        "Figs. 44 and 48: rotor power over the main mission",
        &[Panel::new("total rotor power", "mission time, s", "power, kW", mission)],
        1,
    )?;
    written.extend([
        "fig46_climb_power_comparison.png".into(),
        "fig47_descent_power_comparison.png".into(),
        "fig44_48_mission_power.png".into(),
    ]);
    Ok(written)
}

/// Tilt-study figures (Figs. 12, 13, 22-24) into `dir`; returns the file names.
pub fn tilt_figures(dir: &Path, points: &[TiltPoint]) -> Result<Vec<String>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut shafts: Vec<f64> = Vec::new();
    for p in points {
        if !shafts.contains(&p.shaft) {
            shafts.push(p.shaft);
        }
    }
    let series = |f: &dyn Fn(&TiltPoint) -> f64| -> Vec<Series> {
        shafts
            .iter()
            .map(|&s| Series {
                above: Vec::new(),
                name: format!("shaft {:.0} deg", s.to_degrees()),
                points: points
                    .iter()
                    .filter(|p| p.shaft == s)
                    .map(|p| (p.speed, if p.feasible { f(p) } else { f64::NAN }))
                    .collect(),
            })
            .collect()
    };
    let v = "flight speed, m/s";
    let figs = [
        (
            "fig12_lift_ratio.png",
            "Fig. 12: ratio of lift carried by the wing",
            Panel::new("L_wing / W (Eq. 20)", v, "lift ratio", series(&|p| p.lift_ratio)),
        ),
        (
            "fig13_pitch.png",
            "Fig. 13: pitch angle in steady level flight",
            Panel::new("pitch (nose up positive)", v, "pitch, deg", series(&|p| p.pitch.to_degrees())),
        ),
        (
            "fig22_total_power.png",
            "Fig. 22: total rotor power",
            Panel::new("all rotors", v, "power, kW", series(&|p| p.total_power / 1e3)),
        ),
        (
            "fig23_front_power.png",
            "Fig. 23: front (tilting) rotor power",
            Panel::new("front rotors", v, "power, kW", series(&|p| p.front_power / 1e3)),
        ),
        (
            "fig24_rear_power.png",
            "Fig. 24: rear (fixed) rotor power",
            Panel::new("rear rotors", v, "power, kW", series(&|p| p.rear_power / 1e3)),
        ),
    ];
    let mut written = Vec::new();
    for (name, title, panel) in figs {
        figure(&dir.join(name), title, &[panel], 1)?;
        written.push(name.to_string());
    }
    Ok(written)
}

/// The rotor study's chart (`plots/rotor.png`): C_T, C_P and efficiency against the advance
/// ratio where the grid sweeps it, else C_T/sigma, C_P/sigma and the stalled share against the
/// collective; a line per group, rotor speed, edgewise speed and (against the collective) axial speed.
pub fn rotor_figure(dir: &Path, groups: &[(String, Vec<RotorPoint>)]) -> Result<Vec<String>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let all = || groups.iter().flat_map(|(_, p)| p.iter());
    let first = all().next().map_or(0.0, |p| p.advance_ratio);
    let by_advance = all().any(|p| p.advance_ratio != first);
    let x = |p: &RotorPoint| if by_advance { p.advance_ratio } else { p.collective.to_degrees() };
    // A line per group, rotor speed, edgewise speed and (against the collective) axial speed.
    let key = |g: &str, p: &RotorPoint| {
        (g.to_string(), p.rpm, p.edgewise_speed, if by_advance { 0.0 } else { p.axial_speed })
    };
    let mut lines: Vec<(String, f64, f64, f64)> = Vec::new();
    for (g, points) in groups {
        for p in points {
            if !lines.contains(&key(g, p)) {
                lines.push(key(g, p));
            }
        }
    }
    let (edgewise, axial) = (lines.iter().any(|l| l.2 != lines[0].2), lines.iter().any(|l| l.3 != lines[0].3));
    let series = |f: &dyn Fn(&RotorPoint) -> f64| -> Vec<Series> {
        lines
            .iter()
            .map(|l| {
                let mut name =
                    if groups.len() > 1 { format!("{} {:.0} rpm", l.0, l.1) } else { format!("{:.0} rpm", l.1) };
                if edgewise {
                    name += &format!(", edgewise {:.1} m/s", l.2);
                }
                if axial {
                    name += &format!(", axial {:.1} m/s", l.3);
                }
                let points = groups
                    .iter()
                    .filter(|(g, _)| *g == l.0)
                    .flat_map(|(g, p)| p.iter().map(move |p| (g, p)))
                    .filter(|(g, p)| key(g, p) == *l)
                    .map(|(_, p)| (x(p), f(p)))
                    .collect();
                Series { above: Vec::new(), name, points }
            })
            .collect()
    };
    let panels = if by_advance {
        let j = "advance ratio J = V / (n D)";
        vec![
            Panel::new("thrust coefficient T / (rho n^2 D^4)", j, "C_T", series(&|p| p.ct)),
            Panel::new("power coefficient P / (rho n^3 D^5)", j, "C_P", series(&|p| p.cp)),
            Panel::new("efficiency T V / P", j, "eta", series(&|p| p.efficiency)),
        ]
    } else {
        let c = "collective, deg";
        vec![
            Panel::new("blade loading C_T / sigma", c, "C_T / sigma", series(&|p| p.ct_sigma)),
            Panel::new("power C_P / sigma", c, "C_P / sigma", series(&|p| p.cp_sigma)),
            Panel::new("stalled share of the blade", c, "fraction", series(&|p| p.stalled_fraction)),
        ]
    };
    let name = "rotor.png";
    figure(&dir.join(name), "Rotor study: blade elements", &panels, 3)?;
    Ok(vec![name.to_string()])
}

/// A payload-range figure at `path`: payload against range, a line per diagram (its label, its
/// greatest payload, its points from that payload down to none; the first twelve), flat at the
/// greatest payload out to its range, then each lighter payload's range.
pub fn payload_range(
    path: &Path,
    title: &str,
    diagrams: &[(String, f64, &[crate::mission::payload_range::Point])],
) -> Result<(), String> {
    let series = diagrams
        .iter()
        .take(12)
        .map(|(label, max, points)| {
            let mut p: Vec<(f64, f64)> = Vec::new();
            if points.first().is_some_and(|p| p.range.is_some()) {
                p.push((0.0, *max));
            }
            p.extend(points.iter().filter_map(|q| Some((q.range? / 1e3, q.payload))));
            Series::new(label.clone(), p)
        })
        .collect();
    let mut panel = Panel::new("Payload against range, reserve kept", "range (km)", "payload (kg)", series);
    if panel.series.iter().all(|s| s.points.is_empty()) {
        panel = panel.noted("no payload flies its mission".into());
    }
    figure(path, title, &[panel], 1)
}
