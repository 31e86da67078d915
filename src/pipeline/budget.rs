//! Memory a run will need, estimated before it starts from its cases, steps and outputs, so
//! that a run too big for the machine is refused with a message instead of being killed by the
//! kernel halfway. The figures per case, per step and per row are what the data structures hold
//! (measured against peak RSS: docs/reliability.md); the estimate errs high.

use super::{variants, Plan};
use crate::mission::attitude;
use crate::mission::pitch::Law;
use crate::mission::plan::MissionParams;
use crate::mission::quadrature::max_points;
use crate::mission::takeoff::{self, Phase};
use crate::vocab::{Landing, Mission, SegmentKind};
use std::collections::BTreeSet;
use std::mem::size_of;

/// Resident size of the program before any case: binary, allocator arenas, thread stacks, the
/// aggregation (a summaries-only `fleet-sweep` peaks at 72 MB).
pub const BASE_BYTES: u64 = 80 << 20;
/// One case of a plan: its index, id, aircraft and a reference to its sweep combination (its
/// values are made when it is flown), and the set of ids that finds duplicates while the plan
/// is built (the million's plan of 10^6 cases peaks at 124 MB with the base: ~112 B a case).
pub const CASE_BYTES: u64 = 128;
/// One kept time step of a trace: 17 floats and the flags.
const STEP_BYTES: u64 = 17 * 8 + 4;
/// One kept time step of one rotor group: 11 floats (`fly::GroupTrace`).
const GROUP_STEP_BYTES: u64 = 11 * 8;
/// The pack's state at one step, kept with traces (and its copy while it is handed over).
const PACK_STEP_BYTES: u64 = 2 * 40;
/// One written trace row while its chunk is encoded: the row's keys and 32-bit columns, and the
/// column encoders' pages, plain and compressed, all columns at once on the pool.
const TRACE_ROW_BYTES: u64 = 2 * (48 + 23 * 4 + 8 + 64);
/// One written rotor row (per step and group).
const ROTOR_ROW_BYTES: u64 = 2 * (48 + 15 * 4 + 8 + 64);
/// One mission row of a chunk in the consolidation, which streams a chunk number at a time: its
/// summary row, five segment rows, its fleet row, and polars' copies while it sorts and joins.
const AGGREGATE_ROW_BYTES: u64 = 3600;
/// The consolidation's fixed part: a row group of each of the three tables pending and one
/// being encoded, and polars' buffers (`evtol aggregate` of the million's 10^6 rows peaks at
/// 152 MB, ~60 MB of it the program's base).
const CONSOLIDATION_BYTES: u64 = 96 << 20;
/// One fleet row in what a person is shown (`table::Shown`): its range, kept for the median.
const SHOWN_ROW_BYTES: u64 = 16;
/// A flown mission's results without traces (segments, totals, reason).
const MISSION_BYTES: u64 = 4 << 10;
/// One recorded case: the RRD footer's manifest rows of its chunks, which the SDK's encoder
/// keeps until the file closes (11 chunks a mission; 40 KB a case of `fleet-sweep` measured
/// between 100 and 400 cases recorded, `benches/recording.sh`).
pub const RECORDED_CASE_BYTES: u64 = 64 << 10;

/// What a run will hold at its peak.
#[derive(Debug, Clone, Copy, Default)]
pub struct Need {
    pub base: u64,
    /// The plan's cases.
    pub plan: u64,
    /// Results of the chunk being computed and of the one being written.
    pub results: u64,
    /// The writer's columns for one chunk.
    pub writer: u64,
    /// Results kept for the figures (every case of a plotted run).
    pub plots: u64,
    /// The consolidation of a whole run (polars holding the summary, segment and fleet tables
    /// and their sorts and joins); `evtol aggregate` of a sharded run needs the same.
    pub aggregation: u64,
    /// A recording's index of what it holds (`with_recording`).
    pub recording: u64,
    /// What the cases in flight work with, one per thread: a solved attitude's search
    /// (`attitude::instant_bytes`), a take-off's flights.
    pub working: u64,
    /// One case's.
    pub working_per_case: u64,
    pub cases: u64,
    /// Time steps of the largest case, all missions and landings.
    pub steps_per_case: u64,
}

impl Need {
    pub fn total(&self) -> u64 {
        self.base
            + self.plan
            + self.results
            + self.writer
            + self.plots
            + self.aggregation
            + self.recording
            + self.working
    }

    /// The estimate with a recording of at most `cases` cases.
    pub fn with_recording(self, cases: usize) -> Need {
        Need { recording: (cases as u64).saturating_mul(RECORDED_CASE_BYTES), ..self }
    }

    pub fn describe(&self) -> String {
        let cases = if self.cases == 1 { "1 case".to_string() } else { format!("{} cases", self.cases) };
        // (a study that flies no mission's steps counts none)
        let steps = match self.steps_per_case {
            0 => String::new(),
            n => format!(", up to {n} steps each"),
        };
        format!(
            "{cases}{steps}: cases {}, results in flight {}, writer {}, figures {}, consolidation {}{}{}",
            gb(self.plan),
            gb(self.results),
            gb(self.writer),
            gb(self.plots),
            gb(self.aggregation),
            if self.recording > 0 { format!(", recording {}", gb(self.recording)) } else { String::new() },
            if self.working > 0 { format!(", cases' working memory {}", gb(self.working)) } else { String::new() }
        )
    }
}

/// Bytes as GB with 2 decimals.
pub fn gb(bytes: u64) -> String {
    format!("{:.2} GB", bytes as f64 / 1e9)
}

/// Bytes a plan of `cases` cases holds.
pub fn plan_bytes(cases: u64) -> u64 {
    cases.saturating_mul(CASE_BYTES)
}

/// Time steps one aircraft flies in a case: every segment but cruise at `dt_s`, cruise as one
/// steady step, main and reserve, for each landing. Flown to a tolerance, a segment takes at
/// most as many instants (`quadrature::max_points`), whatever the tolerance and resolution.
pub fn steps(params: &MissionParams, landings: &[Landing]) -> u64 {
    let tol = params.stepping_tolerance();
    let mut n = 0.0;
    for &landing in landings {
        for mission in [Mission::Main, Mission::Reserve] {
            for s in params.plan(mission, landing) {
                n += match s.kind {
                    SegmentKind::Cruise => 1.0,
                    _ if params.tolerance > 0.0 => max_points(s.duration, &tol) as f64,
                    _ => (s.duration / params.dt_s).ceil() + 1.0,
                };
            }
        }
    }
    n as u64
}

/// Instants of a segment of `duration` s at fixed steps of `dt_s`, counting the lead a solved
/// attitude may add into or out of the cruise (erring high where it adds none).
fn led_instants(params: &MissionParams, duration: f64) -> f64 {
    ((duration + params.attitude.lead_s) / params.dt_s).ceil() + 1.0
}

/// Instants of the solved attitude's chains in a case: every segment but cruise at fixed steps
/// of `dt_s` (`led_instants`), main and reserve, for each landing (all counted at once: the
/// estimate errs high).
pub fn chain_instants(params: &MissionParams, landings: &[Landing]) -> u64 {
    let mut n = 0.0;
    for &landing in landings {
        for mission in [Mission::Main, Mission::Reserve] {
            for s in params.plan(mission, landing).iter().filter(|s| s.kind != SegmentKind::Cruise) {
                n += led_instants(params, s.duration);
            }
        }
    }
    n as u64
}

/// What a study's cases fly, for the estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flies {
    /// Table 1's missions, main and reserve.
    Missions,
    /// The main mission's take-off and landing at every `dt_s`, and the take-off again with
    /// each group's rotor failed (`mission::takeoff`).
    TakeOffs,
    /// Neither: steady points, a test stand, a chart's edges (bounded by their grids).
    Nothing,
}

/// One placed instant of a phase in the volume (`volume::Point`s of the outline).
const POINT_BYTES: u64 = 8 * 24;
/// One failure instant of a take-off (`takeoff::Failure`) with its names' text.
const FAILURE_BYTES: u64 = size_of::<takeoff::Failure>() as u64 + 3 * 32;
/// One written `takeoff.parquet` row while its chunk is encoded.
const TAKEOFF_ROW_BYTES: u64 = 2 * (48 + 14 * 8 + 64);

/// Instants of a main mission's phase flown at fixed steps of `dt_s` (with the lead a solved
/// attitude adds into and out of the cruise).
pub fn phase_instants(params: &MissionParams, phase: Phase) -> u64 {
    let plans = params.plan(Mission::Main, Landing::Vertical);
    let n: f64 = plans.iter().filter(|s| phase.has(s.kind)).map(|s| led_instants(params, s.duration)).sum();
    n as u64
}

/// The estimate for a run of `plan` (or a shard of it) whose study flies `flies`. The chunk in
/// flight is shared by the threads; each thread's case in flight works with its own memory.
pub fn estimate(plan: &Plan, shard: Option<(usize, usize)>, flies: Flies, keeps: bool) -> Need {
    let (k, n) = shard.unwrap_or((1, 1));
    let cases = plan.shard(k, n);
    let mut need = Need {
        base: BASE_BYTES,
        plan: plan_bytes(plan.cases.len() as u64),
        cases: cases.len() as u64,
        ..Need::default()
    };
    // A study that flies neither (the tilt study: a row per shaft angle and speed).
    if flies == Flies::Nothing {
        return need;
    }
    // The mission parameters cases fly with: the pipeline's, and each distinct swept set of
    // `mission.*` values (sampled: at most a thousand distinct sets, and the finest step's).
    let mut seen: BTreeSet<String> = BTreeSet::new();
    let mut sets: Vec<Vec<(variants::Name, variants::Param)>> = Vec::new();
    for c in &cases {
        let m: Vec<(variants::Name, variants::Param)> =
            plan.assignments(c).into_iter().filter(|(p, _)| variants::is_mission(p)).collect();
        if seen.insert(format!("{m:?}")) {
            sets.push(m);
        }
        if sets.len() >= 1000 {
            break;
        }
    }
    // Past the sample, the case with the smallest step (the most steps) is flown in it too.
    let dt = |c: &&crate::pipeline::Case| {
        plan.assignments(c)
            .iter()
            .find(|(p, _)| &**p == "mission.dt_s")
            .and_then(|(_, v)| v.as_num())
            .unwrap_or(plan.params.dt_s)
    };
    if let Some((_, finest)) = cases.iter().map(|c| (dt(c), c)).min_by(|a, b| a.0.total_cmp(&b.0)) {
        sets.push(plan.assignments(finest).into_iter().filter(|(p, _)| variants::is_mission(p)).collect());
    }
    // Per aircraft of the run: its landings and rotor groups, from its file.
    // A pack keeps every step while its case is flown, traces or not.
    let mut aircraft: Vec<(Vec<Landing>, u64, bool)> = Vec::new();
    for a in plan.aircraft.iter() {
        let Ok(t) = &a.table else { continue };
        let paper = t.get("landing").cloned().and_then(|v| v.try_into::<Landing>().ok()).unwrap_or(Landing::Vertical);
        let groups = t.get("rotors").and_then(|r| r.as_array()).map_or(1, |r| r.len() as u64);
        aircraft.push((plan.landings_of(&a.id, paper), groups, t.contains_key("battery")));
    }
    let mut per_case = 4 * MISSION_BYTES;
    let mut writer_rows = 0u64;
    for set in &sets {
        let mut p = plan.params;
        for (path, value) in set {
            if let Ok(q) = variants::set_mission(&p, path, value) {
                p = q;
            }
        }
        for (landings, groups, pack) in &aircraft {
            // The solved attitude's search, while a case is flown, over every instant of its
            // chains at `dt_s` (whatever the tolerance), keeping each trim where the mission is
            // then flown at those fixed steps (a take-off's plans keep none).
            let search = |keep: bool| match p.attitude.law {
                Law::Solved => chain_instants(&p, landings).saturating_mul(attitude::instant_bytes(keep)),
                Law::Level => 0,
            };
            if flies == Flies::TakeOffs {
                let (to, ld) = (phase_instants(&p, Phase::TakeOff), phase_instants(&p, Phase::Landing));
                need.steps_per_case = need.steps_per_case.max(to + ld);
                let trace = STEP_BYTES + groups * GROUP_STEP_BYTES;
                let instant = (size_of::<takeoff::Instant>() as u64 + groups * 8) + POINT_BYTES;
                let failures = to * groups * FAILURE_BYTES;
                // A phase flown and placed in the volume; the take-off's intact flight, one
                // group's degraded flight with its limits, and the failures found.
                let working = to.max(ld) * (trace + instant) + to * (2 * trace + instant + 16) + failures;
                need.working_per_case = need.working_per_case.max(working + search(false));
                per_case = per_case.max(failures + 4 * MISSION_BYTES);
                writer_rows = writer_rows.max(to * groups * TAKEOFF_ROW_BYTES);
                continue;
            }
            let n = steps(&p, landings);
            need.steps_per_case = need.steps_per_case.max(n);
            let step = STEP_BYTES + groups * GROUP_STEP_BYTES;
            // A pack keeps every step while its case is flown (dropped after, without traces).
            let flown = if *pack && !plan.settings.keep_traces { n * step } else { 0 };
            if plan.settings.keep_traces {
                // With a pack, its state at every step too.
                let pack_bytes = if *pack { PACK_STEP_BYTES } else { 0 };
                per_case = per_case.max(n * (step + pack_bytes) + 4 * MISSION_BYTES);
            }
            let keep = !plan.settings.steps_by_tolerance(&p);
            need.working_per_case = need.working_per_case.max(search(keep) + flown);
            let mut row = 0;
            if plan.outputs.traces {
                row += TRACE_ROW_BYTES;
            }
            if plan.outputs.rotors {
                row += groups * ROTOR_ROW_BYTES;
            }
            writer_rows = writer_rows.max(n * row);
        }
    }
    // A case's working memory per case in flight: one per thread.
    let in_flight = (rayon::current_num_threads() as u64).min(need.cases.max(1));
    need.working = need.working_per_case.saturating_mul(in_flight);
    let chunk = (plan.chunk_size() as u64).min(need.cases.max(1));
    // One chunk computed while the one before is encoded (the writer then holds only its
    // compressed bytes).
    need.results = per_case.saturating_mul((2 * chunk).min(need.cases.max(1)));
    // The columns of the chunk being encoded.
    need.writer = writer_rows.saturating_mul(chunk);
    // A study that keeps its outcomes for its figures (`Study::keeps`) holds every case's.
    if keeps {
        need.plots = per_case.saturating_mul(need.cases);
    }
    // A whole run consolidates what it wrote (a shard leaves that to `evtol aggregate`).
    if shard.is_none() && flies == Flies::Missions {
        let landings = aircraft.iter().map(|(l, _, _)| l.len() as u64).max().unwrap_or(1);
        let per_case = plan.missions.len() as u64 * landings;
        let rows = need.cases.saturating_mul(per_case);
        need.aggregation = CONSOLIDATION_BYTES
            + chunk.saturating_mul(per_case).saturating_mul(AGGREGATE_ROW_BYTES)
            + rows.saturating_mul(SHOWN_ROW_BYTES);
    }
    need
}

/// Memory of this machine, or of the container's cgroup where that is less, bytes.
pub fn machine_memory() -> Option<u64> {
    let meminfo = std::fs::read_to_string("/proc/meminfo").ok().and_then(|t| {
        t.lines()
            .find(|l| l.starts_with("MemTotal:"))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|kb| kb.parse::<u64>().ok())
            .map(|kb| kb * 1024)
    });
    // The process's own cgroup (a Slurm job's, a container's), and the root's.
    let own = std::fs::read_to_string("/proc/self/cgroup")
        .ok()
        .and_then(|t| t.lines().find_map(|l| l.strip_prefix("0::").map(str::to_string)))
        .map(|p| format!("/sys/fs/cgroup{}/memory.max", p.trim()));
    let cgroup = own
        .into_iter()
        .chain(["/sys/fs/cgroup/memory.max".to_string(), "/sys/fs/cgroup/memory/memory.limit_in_bytes".to_string()])
        .filter_map(|p| std::fs::read_to_string(p).ok())
        .filter_map(|t| t.trim().parse::<u64>().ok())
        .min();
    match (meminfo, cgroup) {
        (Some(m), Some(c)) => Some(m.min(c)),
        (m, c) => m.or(c),
    }
}

/// Address space the C library reserves per thread: a malloc arena (64 MiB on 64-bit glibc)
/// and a stack (8 MiB at most).
const THREAD_RESERVE_BYTES: u64 = 72 << 20;

/// The room this process's own limits leave it (`ulimit -v`: RLIMIT_AS against its mapped size;
/// `ulimit -d`: RLIMIT_DATA against its data size), less what `threads` threads reserve, with a
/// fifth kept for fragmentation: (bytes, which limit). None where neither is set. An
/// allocation past such a limit aborts the process, so the run must stay under it.
pub fn rlimit_room(threads: usize) -> Option<(u64, &'static str)> {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let kb = |key: &str| {
        status
            .lines()
            .find_map(|l| l.strip_prefix(key))
            .and_then(|v| v.split_whitespace().next())
            .and_then(|v| v.parse::<u64>().ok())
            .map_or(0, |k| k * 1024)
    };
    let limit = |resource| {
        let mut r = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
        // SAFETY: getrlimit writes the struct it is given and nothing else.
        let ok = unsafe { libc::getrlimit(resource, &mut r) } == 0;
        (ok && r.rlim_cur != libc::RLIM_INFINITY).then_some(r.rlim_cur)
    };
    let reserve = (threads as u64 + 8) * THREAD_RESERVE_BYTES;
    let room = |limit: u64, used: u64| limit.saturating_sub(used).saturating_sub(reserve) / 5 * 4;
    [
        limit(libc::RLIMIT_AS).map(|l| {
            (
                room(l, kb("VmSize:")),
                "the address-space limit (ulimit -v), less what is mapped and 72 MiB of arena and stack per thread",
            )
        }),
        limit(libc::RLIMIT_DATA).map(|l| {
            (
                room(l, kb("VmData:")),
                "the data-size limit (ulimit -d), less what is in use and 72 MiB of arena and stack per thread",
            )
        }),
    ]
    .into_iter()
    .flatten()
    .min_by_key(|r| r.0)
}

/// The default limit: half of the machine's (or container's) memory; 4 GB where unknown.
pub fn default_limit() -> u64 {
    machine_memory().map_or(4_000_000_000, |m| m / 2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_follow_the_mission_timeline() {
        // Table 1 at 0.1 s: the main mission's 6 + 204 + ... s of non-cruise flight in 0.1 s steps.
        let p = MissionParams::default();
        let one = steps(&p, &[Landing::Vertical]);
        let mut fine = p;
        fine.dt_s = p.dt_s / 10.0;
        let ten = steps(&fine, &[Landing::Vertical]);
        // Ten times the steps, give or take the end point of each of the 8 non-cruise segments.
        assert!((ten as f64 / one as f64 - 10.0).abs() < 0.05, "{one} -> {ten}");
        assert!(steps(&p, &[Landing::Vertical, Landing::NonVertical]) > one);
    }

    #[test]
    fn the_plan_grows_with_cases_alone() {
        assert_eq!(plan_bytes(10), 10 * CASE_BYTES);
        assert_eq!(plan_bytes(u64::MAX), u64::MAX, "saturates");
    }
}
