//! The battery pack along a mission: each step's drawn power taken from the pack in flight
//! order (main mission, then its reserve), and the range the pack allows: Eq. 36 generalised to
//! the longest main cruise at which every step keeps every pack limit and the state of charge
//! at the end of the reserve stays at or above the usable floor, ohmic losses included.

use super::fly::SegmentResult;
use super::plan::ReserveCruise;
use crate::physics::battery::{limit_names, Pack, PackPoint, State, LIMIT_SOC};
use crate::vocab::SegmentKind;

/// Longest step of the pack's integration through a steady cruise, s.
const CRUISE_STEP_S: f64 = 10.0;
/// Most steps through one steady cruise: beyond 1e6 s (11.6 days) of cruise the steps lengthen
/// instead, so that no pack, however large, makes a pass take longer than this many steps.
pub const MAX_CRUISE_STEPS: f64 = 100_000.0;

/// The pack over one mission.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PackSummary {
    /// State of charge at the end (landing).
    pub landing_soc: f64,
    pub peak_c_rate: f64,
    /// Lowest terminal voltage, V.
    pub min_voltage: f64,
    /// Energy lost in the pack's resistance, J.
    pub ohmic: f64,
    /// Highest cell temperature, K (0 without a thermal model).
    pub peak_temperature: f64,
}

/// The first limit a mission meets.
#[derive(Debug, Clone, PartialEq)]
pub struct Limit {
    /// Limit names joined by `+`.
    pub names: String,
    /// 0 main, 1 reserve.
    pub mission: usize,
    pub segment: SegmentKind,
    /// Time from the start of that mission, s.
    pub t: f64,
}

/// The pack's verdict on a main mission and its reserve.
#[derive(Debug, Clone, PartialEq)]
pub struct PackRun {
    /// Whether the mission can be flown at all (even with no cruise).
    pub feasible: bool,
    /// Main cruise duration the pack allows, s (the reserve's follows from its rule).
    pub cruise_s: f64,
    /// The limit met first: at no cruise when infeasible, else just beyond `cruise_s`.
    pub binding: Option<Limit>,
    pub summaries: [PackSummary; 2],
    /// The pack at every trace row of every segment, per mission (cruise: its start and end).
    pub points: [Vec<Vec<PackPoint>>; 2],
}

#[derive(Clone)]
struct Pass {
    violation: Option<Limit>,
    /// d(the state of charge at the pass's last landing) / d(main cruise duration), per s.
    slope: f64,
    summaries: [PackSummary; 2],
    points: [Vec<Vec<PackPoint>>; 2],
}

/// A pass stopped at the main cruise: what comes before it does not depend on the cruise.
#[derive(Clone)]
struct Resume {
    state: State,
    /// Seconds spent above the continuous rate when stopped.
    above: f64,
    t0: f64,
    /// Index of the main cruise segment.
    next: usize,
    out: Pass,
}

/// The state of charge a mission must land at or above: the pack's floor, or an energy rule's
/// share at the main landing where higher.
fn floor(pack: &Pack, reserve: ReserveCruise, mission: usize) -> f64 {
    match reserve {
        // The rule keeps a share of the energy: the state of charge that holds it.
        ReserveCruise::EnergyLeft(share) if mission == 0 => pack.min_soc.max(pack.cell.soc_holding(share)),
        _ => pack.min_soc,
    }
}

/// One pass in flight order at main cruise duration `cruise_s` (`eta` turns rotor into drawn
/// power), from the start or from a `Resume`; with `stop`, it stops at the main cruise. Along
/// the way it carries the derivative of the charge in the main cruise's duration: a second more
/// of cruise costs its end current, and every later step carries that on.
#[allow(clippy::too_many_arguments)]
fn pass(
    pack: &Pack,
    missions: [&[SegmentResult]; 2],
    eta: f64,
    cruise_s: f64,
    reserve: ReserveCruise,
    record: bool,
    from: Option<&Resume>,
    stop: bool,
) -> Result<Pass, Box<Resume>> {
    let fresh = || Pass {
        violation: None,
        slope: 0.0,
        summaries: [PackSummary::default(); 2],
        points: [Vec::new(), Vec::new()],
    };
    // `sens` is d soc / d cruise_s: nothing before the main cruise depends on it.
    let (mut st, mut out, start, t_start, mut above) = match from {
        Some(f) => (f.state, f.out.clone(), f.next, f.t0, f.above),
        None => (pack.start(), fresh(), 0, 0.0, 0.0),
    };
    // An energy rule flies no reserve mission: the main landing keeps the floor.
    let flown = if matches!(reserve, ReserveCruise::EnergyLeft(_)) { 1 } else { 2 };
    for (mi, segments) in missions.iter().enumerate().take(flown) {
        let resumed = mi == 0 && from.is_some();
        if !resumed {
            out.summaries[mi].min_voltage = f64::INFINITY;
        }
        let mut t0 = if resumed { t_start } else { 0.0 };
        for (si, s) in segments.iter().enumerate().skip(if mi == 0 { start } else { 0 }) {
            if stop && mi == 0 && s.kind == SegmentKind::Cruise {
                return Err(Box::new(Resume { state: st, above, t0, next: si, out }));
            }
            let sum = &mut out.summaries[mi];
            let violation = &mut out.violation;
            let mut pts = Vec::new();
            let kind = s.kind;
            let mut note = |p: &PackPoint, t: f64, keep: bool| {
                sum.peak_c_rate = sum.peak_c_rate.max(p.c_rate);
                sum.min_voltage = sum.min_voltage.min(p.voltage);
                sum.peak_temperature = sum.peak_temperature.max(p.temperature);
                if p.limits != 0 && violation.is_none() {
                    *violation = Some(Limit { names: limit_names(p.limits).join("+"), mission: mi, segment: kind, t });
                }
                if record && keep {
                    pts.push(*p);
                }
            };
            // Time spent above the continuous rate (within a peak rating), reset below it.
            let mut over = |p: &mut PackPoint, dt: f64| {
                if pack.over_continuous(p) {
                    above += dt;
                    if above > pack.peak_seconds() {
                        p.limits |= crate::physics::battery::LIMIT_C_RATE;
                    }
                } else {
                    above = 0.0;
                }
            };
            let tr = &s.trace;
            let ohmic = st.ohmic;
            if s.kind == SegmentKind::Cruise {
                // The main cruise, and under the paper rule the reserve's, grow with `cruise_s`.
                let (duration, grows) = match (mi, reserve) {
                    (0, _) => (cruise_s, 1.0),
                    (_, ReserveCruise::Fraction(f)) => (reserve.duration(cruise_s), f),
                    _ => (reserve.duration(cruise_s), 0.0),
                };
                let p = tr.power[0] / eta;
                let n = (duration / CRUISE_STEP_S).ceil().clamp(1.0, MAX_CRUISE_STEPS) as usize;
                let h = duration / n as f64;
                // Two rows, as the traces hold a steady cruise: its start and its end.
                let mut a = pack.solve_at(&st, p);
                for i in 0..n {
                    over(&mut a.point, h);
                    note(&a.point, t0 + i as f64 * h, i == 0);
                    a = pack.advance(&a, &mut st, h, p);
                }
                note(&a.point, t0 + duration, true);
                st.sens -= grows * a.point.current / pack.capacity();
                t0 += duration;
            } else if !tr.is_empty() {
                let mut a = pack.solve_at(&st, tr.power[0] / eta);
                for k in 0..tr.len() - 1 {
                    let dt = tr.t[k + 1] - tr.t[k];
                    over(&mut a.point, dt);
                    note(&a.point, t0 + tr.t[k], true);
                    a = pack.advance(&a, &mut st, dt, tr.power[k + 1] / eta);
                }
                note(&a.point, t0 + tr.t[tr.len() - 1], true);
                t0 += s.duration;
            } else {
                t0 += s.duration;
            }
            out.summaries[mi].ohmic += st.ohmic - ohmic;
            if record {
                out.points[mi].push(pts);
            }
        }
        out.summaries[mi].landing_soc = st.soc;
        // The floor holds at landing too (the last point already notes it when passed).
        if st.soc < floor(pack, reserve, mi) && out.violation.is_none() {
            let last = segments.last().map_or(SegmentKind::HoverDescent, |s| s.kind);
            out.violation = Some(Limit { names: limit_names(LIMIT_SOC).join("+"), mission: mi, segment: last, t: t0 });
        }
    }
    out.slope = st.sens;
    Ok(out)
}

/// The pack over both missions at a main cruise of `cruise_s` (a route's): feasible when every
/// limit holds and the last landing keeps the floor; the limit met first otherwise.
pub fn fly_at(
    pack: &Pack,
    missions: [&[SegmentResult]; 2],
    eta: f64,
    reserve: ReserveCruise,
    cruise_s: f64,
    record: bool,
) -> PackRun {
    let p = match pass(pack, missions, eta, cruise_s.max(0.0), reserve, record, None, false) {
        Ok(p) => p,
        Err(_) => unreachable!("a pass that does not stop runs to the end"),
    };
    PackRun {
        feasible: p.violation.is_none(),
        cruise_s,
        binding: p.violation.clone(),
        summaries: p.summaries,
        points: p.points,
    }
}

/// The longest main cruise the pack allows, to a millisecond. The floor usually binds: the
/// state of charge at the reserve's landing falls smoothly and nearly linearly with the cruise,
/// so Newton's method from the ideal store's cruise (`guess`), the slope carried by each pass,
/// lands on it in three or four passes. Where another limit binds first (a
/// landing at low charge needing more current than allowed, say), bisection on feasibility,
/// which every limit keeps monotone in the cruise (a longer cruise only lowers the charge at
/// every later step). `record` keeps the pack's state at every trace row.
pub fn fly(
    pack: &Pack,
    missions: [&[SegmentResult]; 2],
    eta: f64,
    reserve: ReserveCruise,
    guess: f64,
    record: bool,
) -> PackRun {
    // What precedes the main cruise is flown once, then resumed at every trial cruise.
    let prefix = pass(pack, missions, eta, 0.0, reserve, record, None, true).err();
    let at = |d: f64| match pass(pack, missions, eta, d.max(0.0), reserve, record, prefix.as_deref(), false) {
        Ok(p) => p,
        Err(_) => unreachable!("a pass that does not stop runs to the end"),
    };
    let last = if matches!(reserve, ReserveCruise::EnergyLeft(_)) { 0 } else { 1 };
    let margin = |p: &Pass| p.summaries[last].landing_soc - floor(pack, reserve, last);
    let infeasible = |p: Pass| PackRun {
        feasible: false,
        cruise_s: 0.0,
        binding: p.violation.clone(),
        summaries: p.summaries,
        points: p.points,
    };
    const TOL: f64 = 1e-3;
    // The feasible side's longest cruise and the other side's shortest, as found.
    let mut lo: Option<(f64, Pass)> = None;
    let mut hi: Option<(f64, Pass)> = None;
    let mut x = guess.max(60.0);
    for _ in 0..60 {
        let p = at(x);
        let (m, slope) = (margin(&p), p.slope);
        if m >= 0.0 {
            if lo.as_ref().is_none_or(|l| x > l.0) {
                lo = Some((x, p));
            }
        } else if hi.as_ref().is_none_or(|h| x < h.0) {
            hi = Some((x, p));
        }
        let bracket = match (&lo, &hi) {
            (Some(l), Some(h)) => Some((l.0, h.0)),
            _ => None,
        };
        if bracket.is_some_and(|(l, h)| h - l <= TOL) {
            break;
        }
        // Newton's step on the margin, kept inside the bracket once there is one.
        let step = -m / slope;
        let mut next = x + step;
        if step.is_finite() && step.abs() < 0.5 * TOL {
            // Within half the tolerance of the floor: one trial on the other side closes it.
            next = if m >= 0.0 { x + 0.75 * TOL } else { x - 0.75 * TOL };
        }
        match bracket {
            Some((l, h)) if !(next > l && next < h) => next = 0.5 * (l + h),
            None if !next.is_finite() => next = if m >= 0.0 { 2.0 * x.max(60.0) } else { 0.5 * x },
            _ => {}
        }
        if next <= 0.0 {
            // No cruise at all: the mission flies at zero or not at all.
            if lo.is_some() || hi.as_ref().is_some_and(|h| h.0 == 0.0) {
                break;
            }
            next = 0.0;
        }
        // A cruise beyond 1e7 s (116 days) is no mission: the search stops there.
        x = next.min(1e7);
        if x == 1e7 && lo.as_ref().is_some_and(|l| l.0 == 1e7) {
            break;
        }
    }
    // Should the search stop short, bisection on the margin finishes it.
    let mut lo = match lo {
        Some(l) => l,
        None => match hi.as_ref().is_some_and(|h| h.0 == 0.0) {
            // Even no cruise lands below the floor.
            true => return infeasible(hi.expect("checked").1),
            false => (0.0, at(0.0)),
        },
    };
    if margin(&lo.1) < 0.0 {
        return infeasible(lo.1);
    }
    while let Some(h) = hi.as_ref().filter(|h| h.0 - lo.0 > TOL) {
        let mid = 0.5 * (lo.0 + h.0);
        let p = at(mid);
        if margin(&p) >= 0.0 {
            lo = (mid, p);
        } else {
            hi = Some((mid, p));
        }
    }
    let (mut ok, mut rec) = lo;
    let mut beyond = hi.map(|h| h.1);
    // Another limit may bind before the floor: bisect on feasibility below.
    if rec.violation.is_some() {
        let zero = at(0.0);
        if zero.violation.is_some() {
            return infeasible(zero);
        }
        // The limit met at `ok` is the one that binds, unless a shorter cruise meets it first.
        let mut bad = ok;
        beyond = Some(rec);
        (ok, rec) = (0.0, zero);
        while bad - ok > TOL {
            let mid = 0.5 * (ok + bad);
            let p = at(mid);
            if p.violation.is_some() {
                bad = mid;
                beyond = Some(p);
            } else {
                (ok, rec) = (mid, p);
            }
        }
    }
    PackRun {
        feasible: true,
        cruise_s: ok,
        binding: beyond.and_then(|b| b.violation),
        summaries: rec.summaries,
        points: rec.points,
    }
}
