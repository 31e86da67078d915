//! rerun recordings of the traces (`--rerun FILE.rrd`): mission time as the timeline, an entity
//! per quantity of each flown mission, `<aircraft>/<case>/<mission>_<landing>/<quantity>`, with a
//! series per rotor group (`power_kw`: total and per group, `thrust_n`, `shaft_deg`;
//! `attitude_deg`: pitch and angle of attack; `lift_ratio`), the segments' names where each
//! begins (`segment`), and the trajectory as a line strip in the x-z plane. Streamed chunk by
//! chunk, with the RRD footer; the file appears complete or not at all.
//! `Recording` is the run's one view of it: without `--rerun`, or in a build without the `rerun`
//! feature, it records nothing (and refuses `--rerun` in the latter).

use crate::output::present::select::{Selection, RECORD_ALL_MAX};
use crate::output::present::Flown;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// A run's recording, as an observer of its chunks: the cases `--rerun-select` picks (all,
/// up to `RECORD_ALL_MAX`, without one) streamed as they finish, then the cases it ranks from
/// the finished fleet table.
#[derive(Default)]
pub struct Recording {
    path: Option<PathBuf>,
    select: Option<Selection>,
    /// Cases recorded so far.
    recorded: BTreeSet<String>,
    #[cfg(feature = "rerun")]
    recorder: Option<rrd::Recorder>,
}

impl Recording {
    /// The recording `--rerun` asks for (none without it), checked before anything is computed:
    /// `cases` of the study `study` in this process, sharded or not, and whether its cases fly
    /// missions to record.
    pub fn open(
        path: Option<&Path>,
        select: Option<&Selection>,
        cases: usize,
        sharded: bool,
        study: &str,
        records: bool,
    ) -> Result<Self, String> {
        let Some(path) = path else { return Ok(Recording::default()) };
        match select {
            None if cases > RECORD_ALL_MAX => {
                return Err(format!(
                    "--rerun records every case only up to {RECORD_ALL_MAX}; this run has {cases}: choose with \
                     --rerun-select (ids or globs, failed, best:N:COLUMN, worst:N:COLUMN)"
                ))
            }
            Some(s) if s.ranks() && sharded => {
                return Err("--rerun-select best:/worst: ranks the whole fleet: not with --shard".into())
            }
            _ => {}
        }
        #[cfg(not(feature = "rerun"))]
        {
            let _ = (study, records);
            Err("this build has no rerun support (cargo feature `rerun`)".into())
        }
        #[cfg(feature = "rerun")]
        {
            if !records {
                return Err(format!("the {study} study flies no missions to record (--rerun)"));
            }
            Ok(Recording {
                path: Some(path.to_path_buf()),
                select: select.cloned(),
                recorded: BTreeSet::new(),
                recorder: Some(rrd::Recorder::create(path)?),
            })
        }
    }

    /// Whether a recording is being written.
    pub fn is_on(&self) -> bool {
        self.path.is_some()
    }

    /// Records the picked cases of a chunk.
    pub fn observe(&mut self, flown: &[Flown]) -> Result<(), String> {
        if !self.is_on() {
            return Ok(());
        }
        let select = &self.select;
        let picked: Vec<&Flown> = flown
            .iter()
            .filter(|f| select.as_ref().is_none_or(|s| s.streams(f.aircraft_id, f.case_id, f.failed)))
            .collect();
        self.recorded.extend(picked.iter().map(|f| f.case_id.to_string()));
        self.add(picked)
    }

    /// Records cases flown again after the run (those `ranked` named), whatever the selection.
    pub fn add_ranked(&mut self, flown: &[Flown]) -> Result<(), String> {
        self.recorded.extend(flown.iter().map(|f| f.case_id.to_string()));
        self.add(flown.iter().collect())
    }

    #[cfg(feature = "rerun")]
    fn add(&mut self, flown: Vec<&Flown>) -> Result<(), String> {
        match self.recorder.as_mut() {
            Some(r) => r.add(flown),
            None => Ok(()),
        }
    }

    #[cfg(not(feature = "rerun"))]
    fn add(&mut self, _flown: Vec<&Flown>) -> Result<(), String> {
        Ok(())
    }

    /// The cases the selection ranks from a finished run's fleet table (main missions that did
    /// not fail) that are not recorded yet: the driver flies them again for `add_ranked`.
    pub fn ranked(&self, dir: &Path) -> Result<Vec<String>, String> {
        let Some(sel) = self.select.as_ref().filter(|s| s.ranks() && self.is_on()) else { return Ok(Vec::new()) };
        let fleet = crate::output::present::report::read_fleet(dir)?;
        let text = |n: &str| crate::output::present::aggregate::texts(&fleet, n, "fleet.parquet");
        let (case, mission, status) = (text("case")?, text("mission")?, text("status")?);
        let mut ids = Vec::new();
        for column in sel.columns() {
            let c = fleet
                .column(&column)
                .and_then(|c| c.cast(&polars::prelude::DataType::Float64))
                .map_err(|_| format!("--rerun-select: fleet.parquet has no numeric column {column:?}"))?;
            let values = c.f64().map_err(|e| format!("{column}: {e}"))?;
            let rows: Vec<(String, f64)> = (0..fleet.height())
                .filter(|&i| mission[i] == "main" && status[i] != "failed")
                .filter_map(|i| Some((case[i].clone(), values.get(i)?)))
                .collect();
            ids.extend(sel.ranked(&rows, &column));
        }
        ids.retain(|id| !self.recorded.contains(id));
        Ok(ids)
    }

    /// Writes out what the recording holds so far (a full disk shows here, before the run's
    /// outputs are replaced).
    pub fn flush(&mut self) -> Result<(), String> {
        #[cfg(feature = "rerun")]
        if let Some(r) = self.recorder.as_mut() {
            r.flush()?;
        }
        Ok(())
    }

    /// Closes the recording and moves it into place: (its path, entities, rows), None without one.
    pub fn finish(self) -> Result<Option<(PathBuf, usize, usize)>, String> {
        #[cfg(feature = "rerun")]
        if let (Some(r), Some(p)) = (self.recorder, self.path) {
            let stats = r.finish()?;
            return Ok(Some((p, stats.entities, stats.rows)));
        }
        Ok(None)
    }
}

#[cfg(feature = "rerun")]
mod rrd {
    use crate::output::present::Flown;
    use crate::physics::G;
    use crate::vocab::SegmentKind;
    use rerun::{
        EntityPath, EntityPathPart, LineStrips2D, RecordingStream, RecordingStreamBuilder, Scalars, SeriesLines,
        TextLog, TimeColumn,
    };
    use std::path::{Path, PathBuf};

    /// Name of the timeline: seconds from the start of each mission.
    pub const TIMELINE: &str = "mission_time";

    /// A recording being written.
    pub struct Recorder {
        /// Taken by `finish`; a recorder dropped without it removes its temporary file.
        stream: Option<RecordingStream>,
        tmp: PathBuf,
        path: PathBuf,
        /// Entities and rows on the timeline logged, for the caller's report.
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
            // ...nor a recording of someone else's.
            if path.exists() && !written_by_evtol(path) {
                return Err(format!(
                    "{}: exists and is not a recording evtol wrote; refusing to replace it (choose another name)",
                    path.display()
                ));
            }
            let name = path.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_else(|| "run.rrd".into());
            let tmp = path.with_file_name(format!(".{name}.tmp-{}", crate::output::write::atomic::token()));
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
            }
            // A recording killed by kill -9 left its temporary file: gone once its owner is.
            crate::output::write::atomic::clear_dead_temporaries(
                path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new(".")),
            );
            // With the RRD footer (its manifest), which the Python SDK's `RrdReader.store()` needs and
            // without which it warns on every open. The encoder keeps a row of it per chunk until
            // the file closes: a mission is logged in a few chunks (`add`) so that stays small.
            let stream = RecordingStreamBuilder::new(APP).buffered().map_err(err)?;
            let sink = rerun::sink::FileSink::with_options(&tmp, rerun::sink::FileSinkOptions { write_footer: true })
                .map_err(|e| format!("{}: {e}", tmp.display()))?;
            stream.set_sink(Box::new(sink));
            crate::output::write::atomic::register(&tmp);
            Ok(Recorder { stream: Some(stream), tmp, path: path.to_path_buf(), stats: Stats::default() })
        }

        /// Logs `k` series over `times` (`values` time-major: row i holds `values[i k..(i + 1) k]`),
        /// named once (a static row) where they are several.
        fn series(
            &mut self,
            entity: EntityPath,
            times: &[f64],
            k: usize,
            values: Vec<f64>,
            names: &[&str],
        ) -> Result<(), String> {
            if names.len() > 1 {
                self.stream()
                    .log_static(entity.clone(), &SeriesLines::new().with_names(names.iter().copied()))
                    .map_err(err)?;
            }
            let n = times.len();
            self.stream()
                .send_columns(
                    entity,
                    [TimeColumn::new_duration_secs(TIMELINE, times.iter().copied())],
                    Scalars::update_fields().with_scalars(values).columns(std::iter::repeat_n(k, n)).map_err(err)?,
                )
                .map_err(err)?;
            self.stats.entities += 1;
            self.stats.rows += n;
            Ok(())
        }

        /// Records the traces of a chunk of cases: per mission, an entity per quantity with a
        /// series per rotor group over the whole mission (its time runs on across segments), the
        /// segments' names where each begins, and the trajectory. Few chunks per mission keep the
        /// RRD footer's index (a row per chunk) small.
        pub fn add(&mut self, flown: Vec<&Flown>) -> Result<(), String> {
            // What the previous chunk logged has left the process before this one is recorded.
            self.stream().flush_blocking().map_err(err)?;
            // The SDK's threads free what others allocated, and glibc's per-thread arenas keep those
            // pages: give them back, or resident memory grows with the cases recorded (0.54 MB per
            // case, while the live heap stays at 79 MB: heaptrack at 50 and 200 cases).
            // SAFETY: malloc_trim only releases free memory; it has no preconditions.
            unsafe { libc::malloc_trim(0) };
            for f in flown {
                let aircraft = f.aircraft;
                let weight = aircraft.mass * G;
                let g = aircraft.groups.len();
                let groups: Vec<&str> = aircraft.groups.iter().map(|r| r.name.as_str()).collect();
                for m in f.missions {
                    let flight = format!("{}_{}", m.mission.name(), m.landing.name());
                    let base = [f.aircraft_id, f.case_id, flight.as_str()];
                    let at = |rest: &str| entity(base.iter().chain(&[rest]));
                    let (mut t0, mut x0) = (0.0, 0.0);
                    let mut times: Vec<f64> = Vec::new();
                    let (mut power, mut thrust, mut shaft, mut attitude, mut lift) =
                        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
                    let (mut starts, mut names): (Vec<f64>, Vec<&str>) = (Vec::new(), Vec::new());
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
                        starts.push(t0);
                        names.push(s.kind.name());
                        for &(i, t, x) in &idx {
                            times.push(t);
                            power.push(tr.power[i] / 1e3);
                            for gt in &tr.groups {
                                power.push(gt.total[i] / 1e3);
                                thrust.push(gt.thrust[i]);
                                shaft.push(gt.shaft[i].to_degrees());
                            }
                            attitude.extend([tr.pitch[i].to_degrees(), tr.alpha[i].to_degrees()]);
                            lift.push(tr.lift[i] / weight);
                            path.push([x as f32, tr.h[i] as f32]);
                        }
                        t0 += s.duration;
                        x0 += s.distance;
                    }
                    let total: Vec<&str> = std::iter::once("total").chain(groups.iter().copied()).collect();
                    self.series(at("power_kw"), &times, g + 1, power, &total)?;
                    self.series(at("thrust_n"), &times, g, thrust, &groups)?;
                    self.series(at("shaft_deg"), &times, g, shaft, &groups)?;
                    self.series(at("attitude_deg"), &times, 2, attitude, &["pitch", "alpha"])?;
                    self.series(at("lift_ratio"), &times, 1, lift, &[])?;
                    let segments = at("segment");
                    let n = starts.len();
                    self.stream()
                        .send_columns(
                            segments,
                            [TimeColumn::new_duration_secs(TIMELINE, starts)],
                            TextLog::update_fields().with_many_text(names).columns_of_unit_batches().map_err(err)?,
                        )
                        .map_err(err)?;
                    self.stats.entities += 1;
                    self.stats.rows += n;
                    // Static: an entity, no row on the timeline.
                    self.stream().log_static(at("trajectory"), &LineStrips2D::new([path])).map_err(err)?;
                    self.stats.entities += 1;
                }
            }
            // Written by the SDK's threads while the next chunk is computed; `add` waits for it.
            self.stream().flush_async().map_err(err)?;
            Ok(())
        }

        /// Writes out what has been logged.
        pub fn flush(&mut self) -> Result<(), String> {
            self.stream().flush_blocking().map_err(err)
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

    /// Whether an RRD file is a recording of this program: its first messages name the
    /// application `APP`.
    fn written_by_evtol(path: &Path) -> bool {
        use rerun::external::re_log_encoding::Decoder;
        use rerun::external::re_log_types::LogMsg;
        let Ok(file) = std::fs::File::open(path) else { return false };
        Decoder::<LogMsg>::decode_lazy(std::io::BufReader::new(file))
            .take(4)
            .any(|m| matches!(m, Ok(LogMsg::SetStoreInfo(ref s)) if s.info.application_id().as_str() == APP))
    }

    /// The application id of every recording.
    const APP: &str = "evtol-mission";

    impl Drop for Recorder {
        fn drop(&mut self) {
            drop(self.stream.take());
            let _ = std::fs::remove_file(&self.tmp);
            crate::output::write::atomic::unregister(&self.tmp);
        }
    }
}
