//! rerun recordings of the traces (`--rerun FILE.rrd`): mission time as the timeline, entity
//! paths `<aircraft>/<case>/<mission>_<landing>/<segment>/...`, scalars for total and per-group
//! power, thrust and shaft angle, pitch, angle of attack and lift ratio, and the trajectory as a
//! line strip in the x-z plane. Streamed chunk by chunk; the file appears complete or not at all.

use crate::mission::plan::SegmentKind;
use crate::physics::G;
use crate::pipeline::{CaseResult, Outcome};
use rerun::{EntityPath, EntityPathPart, LineStrips2D, RecordingStream, RecordingStreamBuilder, Scalars, TimeColumn};
use std::path::{Path, PathBuf};

/// Name of the timeline: seconds from the start of each mission.
pub const TIMELINE: &str = "mission_time";

/// A recording being written.
pub struct Recorder {
    /// Taken by `finish`; a recorder dropped without it removes its temporary file.
    stream: Option<RecordingStream>,
    tmp: PathBuf,
    path: PathBuf,
    /// Entities and rows logged, for the caller's report.
    pub stats: Stats,
}

/// What a recording holds.
#[derive(Debug, Clone, Copy, Default)]
pub struct Stats {
    pub entities: usize,
    pub rows: usize,
}

/// An entity path from its parts. Not from a string: the SDK keeps every path it parses from a
/// string in a global cache for the life of the process (60 KB per recorded case, heaptrack).
fn entity<'s>(parts: impl IntoIterator<Item = &'s &'s str>) -> EntityPath {
    EntityPath::new(parts.into_iter().map(|p| EntityPathPart::new(*p)).collect())
}

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

impl Recorder {
    /// Starts a recording that will land at `path`.
    pub fn create(path: &Path) -> Result<Self, String> {
        // Only a recording is ever replaced: `--rerun notes.txt` must not overwrite the notes.
        if path.extension().is_none_or(|x| x != "rrd") || path.is_dir() {
            return Err(format!("{}: --rerun takes a file name ending in .rrd", path.display()));
        }
        let name = path.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_else(|| "run.rrd".into());
        let tmp = path.with_file_name(format!(".{name}.tmp-{}", crate::output::place::token()));
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        }
        // No RRD footer: to write one the encoder keeps every chunk's metadata for the life of the
        // sink, which is what made memory grow with the cases recorded. The file is still valid
        // RRD; `rerun rrd optimize` adds the footer (its manifest speeds random access).
        let stream = RecordingStreamBuilder::new("evtol-mission").buffered().map_err(err)?;
        let sink = rerun::sink::FileSink::with_options(&tmp, rerun::sink::FileSinkOptions { write_footer: false })
            .map_err(|e| format!("{}: {e}", tmp.display()))?;
        stream.set_sink(Box::new(sink));
        crate::output::place::register(&tmp);
        Ok(Recorder { stream: Some(stream), tmp, path: path.to_path_buf(), stats: Stats::default() })
    }

    fn scalars(&mut self, entity: EntityPath, times: &[f64], values: Vec<f64>) -> Result<(), String> {
        let n = values.len();
        self.stream()
            .send_columns(
                entity,
                [TimeColumn::new_duration_secs(TIMELINE, times.iter().copied())],
                Scalars::update_fields().with_scalars(values).columns_of_unit_batches().map_err(err)?,
            )
            .map_err(err)?;
        self.stats.entities += 1;
        self.stats.rows += n;
        Ok(())
    }

    /// Records the traces of a chunk of cases.
    pub fn add<'a>(&mut self, results: impl IntoIterator<Item = &'a CaseResult>) -> Result<(), String> {
        // What the previous chunk logged has left the process before this one is recorded.
        self.stream().flush_blocking().map_err(err)?;
        // The SDK's threads free what others allocated, and glibc's per-thread arenas keep those
        // pages: give them back, or resident memory grows with the cases recorded (0.54 MB per
        // case, while the live heap stays at 79 MB: heaptrack at 50 and 200 cases).
        // SAFETY: malloc_trim only releases free memory; it has no preconditions.
        unsafe { libc::malloc_trim(0) };
        for r in results {
            let Outcome::Flown { aircraft, results: missions } = &r.outcome else { continue };
            let weight = aircraft.mass * G;
            for m in missions {
                let flight = format!("{}_{}", m.mission.name(), m.landing.name());
                let base = [r.aircraft_id.as_str(), r.case.id.as_str(), flight.as_str()];
                let (mut t0, mut x0) = (0.0, 0.0);
                let mut path: Vec<[f32; 2]> = Vec::new();
                for s in &m.segments {
                    let tr = &s.trace;
                    if tr.is_empty() {
                        continue;
                    }
                    // Steady cruise: its one step at both ends of the segment.
                    let idx: Vec<(usize, f64, f64)> = if s.kind == SegmentKind::Cruise {
                        vec![(0, t0, x0), (0, t0 + s.duration, x0 + s.distance)]
                    } else {
                        (0..tr.len()).map(|i| (i, t0 + tr.t[i], x0 + tr.x[i])).collect()
                    };
                    let times: Vec<f64> = idx.iter().map(|p| p.1).collect();
                    let seg = |rest: &[&str]| entity(base.iter().chain([&s.kind.name()]).chain(rest));
                    let col = |f: &dyn Fn(usize) -> f64| idx.iter().map(|p| f(p.0)).collect::<Vec<f64>>();
                    self.scalars(seg(&["power_kw", "total"]), &times, col(&|i| tr.power[i] / 1e3))?;
                    for (g, gt) in aircraft.groups.iter().zip(&tr.groups) {
                        self.scalars(seg(&["power_kw", &g.name]), &times, col(&|i| gt.total[i] / 1e3))?;
                        self.scalars(seg(&["thrust_n", &g.name]), &times, col(&|i| gt.thrust[i]))?;
                        self.scalars(seg(&["shaft_deg", &g.name]), &times, col(&|i| gt.shaft[i].to_degrees()))?;
                    }
                    self.scalars(seg(&["pitch_deg"]), &times, col(&|i| tr.pitch[i].to_degrees()))?;
                    self.scalars(seg(&["alpha_deg"]), &times, col(&|i| tr.alpha[i].to_degrees()))?;
                    self.scalars(seg(&["lift_ratio"]), &times, col(&|i| tr.lift[i] / weight))?;
                    path.extend(idx.iter().map(|p| [p.2 as f32, tr.h[p.0] as f32]));
                    t0 += s.duration;
                    x0 += s.distance;
                }
                let trajectory = entity(base.iter().chain(&["trajectory"]));
                self.stream().log_static(trajectory, &LineStrips2D::new([path])).map_err(err)?;
                self.stats.entities += 1;
                self.stats.rows += 1;
            }
        }
        // Written by the SDK's threads while the next chunk is computed; `add` waits for it.
        self.stream().flush_async().map_err(err)?;
        Ok(())
    }

    /// Flushes and closes the recording and moves it into place.
    pub fn finish(mut self) -> Result<Stats, String> {
        if let Some(stream) = self.stream.take() {
            stream.flush_blocking().map_err(err)?;
        }
        std::fs::rename(&self.tmp, &self.path).map_err(|e| format!("{}: {e}", self.path.display()))?;
        Ok(self.stats)
    }

    fn stream(&self) -> &RecordingStream {
        self.stream.as_ref().expect("a recorder streams until finish")
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        drop(self.stream.take());
        let _ = std::fs::remove_file(&self.tmp);
        crate::output::place::unregister(&self.tmp);
    }
}
