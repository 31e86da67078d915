//! Studies: what a pipeline computes over its cases. A study is one file here, behind `Study`:
//! its name in the pipeline file, its own settings table, the part kinds and tables it writes,
//! its checks, evaluation, tables and consolidation. `each` is the one list of them; the driver
//! (`batch`), the pipeline and the outputs name none. Data flows one way: pipeline -> study ->
//! outputs.

pub mod mission;
pub mod oei;
pub mod optimal;
pub mod payload_range;
pub mod rotor;
pub mod sizing;
pub mod takeoff;
pub mod tilt;
pub mod wat;

use crate::catalog::Aircraft;
use crate::mission::evaluate::design_incidence;
use crate::mission::plan::MissionParams;
use crate::output::present::Flown;
use crate::output::write::columns::Columns;
use crate::output::write::place::Layout;
use crate::pipeline::budget::Flies;
use crate::pipeline::{Case, Param, PipelineError, Plan};
use std::path::Path;

/// Grid points of the cases in flight that studies have finished (`Study::points`), read by
/// the progress line while a long case runs.
pub static POINTS_DONE: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// One kind of study.
pub trait Study: Sync + Sized {
    /// `study = "..."` in the pipeline file, and the manifest's `study`.
    const NAME: &'static str;
    /// The pipeline file's table of this study's own settings (`[tilt]`), if it has one.
    const SETTINGS: Option<&'static str> = None;
    /// Whether a sweep or an override may set this study's settings (`<SETTINGS>.<field>`), its
    /// cases then each loading their own (`Plan::study_settings`).
    const SWEEPS_SETTINGS: bool = false;
    /// The part kinds it writes (`<kind>/aircraft=<id>/part-*.parquet`).
    const KINDS: &'static [&'static str];
    /// What its consolidation writes at the top of the output folder.
    const TABLES: &'static [&'static str];

    /// What one case gives.
    type Outcome: Send + Sync + Clone;

    /// The study with its settings, from its table of the pipeline file (None where the file
    /// has none): (field within the table, reason) where a value is refused.
    fn load(settings: Option<toml::Value>) -> Result<Self, (String, String)>;

    /// What its cases fly, step by step (the memory estimate counts it): Table 1's missions,
    /// the take-offs and landings, or neither.
    const FLIES: Flies = Flies::Missions;

    /// The grid points one case is flown over, where a case is long enough to want progress of
    /// its own (the WAT chart: its vertiports x days x landings); each is counted in
    /// `POINTS_DONE` as it is done. 0: the case is the unit.
    fn points(&self, _plan: &Plan, _case: &Case) -> u64 {
        0
    }

    /// Refuses a run before anything is computed (`cases` of it in this process).
    fn check(&self, _plan: &Plan, _cases: usize) -> Result<(), String> {
        Ok(())
    }

    /// Evaluates one case of the plan; never panics on a bad case (it says why in the outcome).
    fn evaluate(&self, plan: &Plan, case: &Case) -> Self::Outcome;

    /// The aircraft an outcome belongs to (the hive folder of its parts) and its case id.
    fn ids<'a>(&self, outcome: &'a Self::Outcome) -> (&'a str, &'a str);

    /// Why a case failed, if it did.
    fn failure(&self, outcome: &Self::Outcome) -> Option<String>;

    /// The tables of some outcomes of one aircraft, by part kind.
    fn tables(&self, plan: &Plan, outcomes: &[&Self::Outcome]) -> Vec<(&'static str, Columns)>;

    /// Whether a whole run keeps every outcome for `finish` (figures, a table of the first case).
    fn keeps(&self, _plan: &Plan) -> bool {
        false
    }

    /// After a whole run has been consolidated: figures into `dir`, and a table for the
    /// terminal in place of the consolidation's, from the kept outcomes.
    fn finish(&self, _plan: &Plan, _dir: &Path, _kept: &[Self::Outcome]) -> Result<Option<String>, String> {
        Ok(None)
    }

    /// A chunk's flown missions, for a recording (None: the study flies none to record).
    fn flown<'a>(&self, _chunk: &'a [Self::Outcome]) -> Option<Vec<Flown<'a>>> {
        None
    }

    /// Consolidates a finished run's folder (every shard's parts) into the study's tables, and
    /// returns a table for the terminal.
    fn consolidate(dir: &Path) -> Result<String, String>;

    /// The numeric columns of the fleet table that a recording may rank cases by
    /// (`--rerun-select best:N:COLUMN`): its summary's, and with segments each one's energy
    /// share (the consolidation's join). Known before anything is flown: a table's schema never
    /// depends on its rows.
    fn ranks_by(&self, plan: &Plan) -> Vec<String> {
        let tables = self.tables(plan, &[]);
        let mut names: Vec<String> =
            tables.iter().filter(|(k, _)| *k == "summary").flat_map(|(_, c)| c.numeric_names()).collect();
        if tables.iter().any(|(k, _)| *k == "segments") {
            names.extend(crate::vocab::SegmentKind::ALL.iter().map(|k| format!("{}_energy_share", k.name())));
        }
        names
    }
}

/// Something done with each study type (`each`).
pub trait Visitor {
    fn visit<S: Study>(&mut self);
}

/// Every study: adding one is its file and a line here.
pub fn each(v: &mut impl Visitor) {
    v.visit::<mission::Missions>();
    v.visit::<tilt::Tilt>();
    v.visit::<oei::Oei>();
    v.visit::<optimal::Optimal>();
    v.visit::<wat::Wat>();
    v.visit::<takeoff::Takeoff>();
    v.visit::<rotor::Rotor>();
    v.visit::<sizing::Sizing>();
    v.visit::<payload_range::PayloadRange>();
}

/// Calls `v` for the study named `name` alone: false if no study has that name.
pub fn with_study(name: &str, v: &mut impl Visitor) -> bool {
    struct Only<'a, V> {
        name: &'a str,
        v: &'a mut V,
        found: bool,
    }
    impl<V: Visitor> Visitor for Only<'_, V> {
        fn visit<S: Study>(&mut self) {
            if S::NAME == self.name {
                self.found = true;
                self.v.visit::<S>();
            }
        }
    }
    let mut only = Only { name, v, found: false };
    each(&mut only);
    only.found
}

/// The studies' names, in `each`'s order.
pub fn names() -> Vec<&'static str> {
    struct Names(Vec<&'static str>);
    impl Visitor for Names {
        fn visit<S: Study>(&mut self) {
            self.0.push(S::NAME);
        }
    }
    let mut n = Names(Vec::new());
    each(&mut n);
    n.0
}

/// What any study may write at the top of an output folder.
pub fn layout() -> Layout {
    struct Of(Layout);
    impl Visitor for Of {
        fn visit<S: Study>(&mut self) {
            for (list, names) in [(&mut self.0.kinds, S::KINDS), (&mut self.0.tables, S::TABLES)] {
                for n in names {
                    if !list.contains(n) {
                        list.push(n);
                    }
                }
            }
        }
    }
    let mut l = Of(Layout::default());
    each(&mut l);
    l.0
}

/// The study a pipeline file names, with its settings table as written (checked by `load`).
#[derive(Debug, Clone, PartialEq)]
pub struct Choice {
    pub name: &'static str,
    settings: Option<toml::Value>,
}

impl Choice {
    /// The study `S` with the settings of this choice.
    pub fn load<S: Study>(&self) -> Result<S, String> {
        S::load(self.settings.clone()).map_err(|(f, r)| format!("{f}: {r}"))
    }

    /// The chosen study's settings as a case may set them (`<key>.<field>` paths), where its
    /// settings table says a sweep may (`Study::SWEEPS_SETTINGS`).
    pub fn settable(&self) -> Option<crate::pipeline::StudySettings> {
        fn check<S: Study>(v: Option<toml::Value>) -> Result<(), (String, String)> {
            S::load(v).map(|_| ())
        }
        struct Of<'a>(&'a Choice, Option<crate::pipeline::StudySettings>);
        impl Visitor for Of<'_> {
            fn visit<S: Study>(&mut self) {
                if let (Some(key), true) = (S::SETTINGS, S::SWEEPS_SETTINGS) {
                    let table = match &self.0.settings {
                        Some(toml::Value::Table(t)) => t.clone(),
                        _ => toml::Table::new(),
                    };
                    self.1 = Some(crate::pipeline::StudySettings { key, table, check: check::<S> });
                }
            }
        }
        let mut of = Of(self, None);
        with_study(self.name, &mut of);
        of.1
    }

    /// Whether the chosen study writes its missions' time steps (its kinds hold `traces`).
    pub fn writes_steps(&self) -> bool {
        struct Of(bool);
        impl Visitor for Of {
            fn visit<S: Study>(&mut self) {
                self.0 = S::KINDS.contains(&"traces");
            }
        }
        let mut w = Of(false);
        with_study(self.name, &mut w);
        w.0
    }

    /// Whether the chosen study keeps every outcome of a whole run of `plan` for its figures
    /// (`Study::keeps`; the memory estimate counts them).
    pub fn keeps(&self, plan: &Plan) -> bool {
        struct Of<'a>(&'a Choice, &'a Plan, bool);
        impl Visitor for Of<'_> {
            fn visit<S: Study>(&mut self) {
                self.2 = self.0.load::<S>().is_ok_and(|s| s.keeps(self.1));
            }
        }
        let mut k = Of(self, plan, false);
        with_study(self.name, &mut k);
        k.2
    }

    /// What the chosen study's cases fly (the memory estimate counts it).
    pub fn flies(&self) -> Flies {
        struct Of(Flies);
        impl Visitor for Of {
            fn visit<S: Study>(&mut self) {
                self.0 = S::FLIES;
            }
        }
        let mut f = Of(Flies::Missions);
        with_study(self.name, &mut f);
        f.0
    }

    /// Takes the study's keys out of a pipeline file's table: `study` and every study's settings
    /// table. The chosen study's settings are checked; another study's table is refused.
    fn take(table: &mut toml::Table) -> Result<Choice, (String, String)> {
        let name = match table.remove("study") {
            None => mission::Missions::NAME.to_string(),
            Some(toml::Value::String(s)) => s,
            Some(v) => return Err(("study".into(), format!("must be a study's name, got {v}"))),
        };
        struct Take<'a> {
            table: &'a mut toml::Table,
            name: &'a str,
            found: Option<Result<Choice, (String, String)>>,
            foreign: Option<(&'static str, &'static str)>,
        }
        impl Visitor for Take<'_> {
            fn visit<S: Study>(&mut self) {
                let settings = S::SETTINGS.and_then(|key| self.table.remove(key));
                if S::NAME == self.name {
                    let checked = S::load(settings.clone()).map(|_| Choice { name: S::NAME, settings });
                    let key = S::SETTINGS.unwrap_or("study");
                    let field =
                        |f: String| if f.is_empty() || f == "-" { key.to_string() } else { format!("{key}.{f}") };
                    self.found = Some(checked.map_err(|(f, r)| (field(f), r)));
                } else if let (Some(key), Some(_)) = (S::SETTINGS, settings) {
                    self.foreign.get_or_insert((key, S::NAME));
                }
            }
        }
        let mut t = Take { table, name: &name, found: None, foreign: None };
        each(&mut t);
        let Some(found) = t.found else {
            return Err(("study".into(), format!("{name:?}: not a study; one of {}", names().join(", "))));
        };
        let choice = found?;
        if let Some((key, owner)) = t.foreign {
            return Err((key.into(), format!("the settings of study = {owner:?}; this pipeline's study is {name:?}")));
        }
        Ok(choice)
    }
}

/// Reads and checks a pipeline file, the aircraft files it names and the study it chooses,
/// within the default memory limit (`pipeline::budget::default_limit`).
pub fn load(path: &Path) -> Result<(Plan, Choice), PipelineError> {
    load_within(path, crate::pipeline::budget::default_limit())
}

/// `load`, refusing a file whose cases alone would take more than `memory` bytes.
pub fn load_within(path: &Path, memory: u64) -> Result<(Plan, Choice), PipelineError> {
    let (text, mut table) = crate::pipeline::file::read(path)?;
    let error = |field: String, reason: String| PipelineError {
        file: crate::catalog::printable(&path.display().to_string()),
        field,
        reason,
    };
    let choice = Choice::take(&mut table).map_err(|(field, reason)| error(field, reason))?;
    // A study that writes no mission's steps (its own tables hold its results) has none to
    // write: asking for them is refused, not ignored, and its missions are flown for their
    // totals (steps sized by the tolerance where the file gives one).
    let steps = choice.writes_steps();
    if !steps {
        let outputs = table.get("outputs").and_then(|o| o.as_table());
        for key in ["traces", "rotors"] {
            if outputs.and_then(|o| o.get(key)) == Some(&toml::Value::Boolean(true)) {
                return Err(error(
                    format!("outputs.{key}"),
                    format!(
                        "study = \"{}\" writes no mission's time steps (its own tables hold its results): remove \
                         it",
                        choice.name
                    ),
                ));
            }
        }
    }
    let mut plan = Plan::from_table(path, &text, table, memory, choice.settable())?;
    if !steps {
        plan.settings.keep_traces = false;
        plan.outputs.traces = false;
        plan.outputs.rotors = false;
    }
    Ok((plan, choice))
}

/// Consolidates a finished run's folder with the study that wrote it (its manifests' `study`).
pub fn consolidate(dir: &Path, name: &str) -> Result<String, String> {
    struct Run<'a>(&'a Path, Option<Result<String, String>>);
    impl Visitor for Run<'_> {
        fn visit<S: Study>(&mut self) {
            self.1 = Some(S::consolidate(self.0));
        }
    }
    let mut r = Run(dir, None);
    with_study(name, &mut r);
    r.1.unwrap_or_else(|| Err(format!("{}: the manifests name an unknown study {name:?}", dir.display())))
}

/// A study's settings table read into `T` (its defaults where the file has none): (field
/// within the table, reason) for a value serde refuses.
pub fn settings<T: serde::de::DeserializeOwned + Default>(value: Option<toml::Value>) -> Result<T, (String, String)> {
    value.map_or_else(|| Ok(T::default()), crate::catalog::from_toml)
}

/// A case's aircraft and mission parameters (`Plan::resolve`), with the wing's level-cruise
/// incidence solved where its file asks for one (the design rule: the incidence at which the
/// main cruise trims at zero pitch, thrust horizontal and the wing carrying the whole weight).
pub fn resolved(plan: &Plan, case: &Case) -> Result<(Aircraft, MissionParams), String> {
    let (mut aircraft, params) = plan.resolve(case)?;
    if let Some(g) = aircraft.groups.iter().find(|g| g.blade.as_ref().is_some_and(|b| b.collective.0 >= b.collective.1))
    {
        return Err(format!(
            "{}: rotors.{}.blade.collective_deg: a fixed-pitch blade makes one thrust at its one tip speed; a \
             mission's blade-element rotor needs a collective range (variable speed is the momentum model's only)",
            plan.aircraft[case.aircraft].path.display(),
            g.name
        ));
    }
    // The hover tip Mach bound of the catalog (sea level) at the case's coldest air: the top of
    // its highest mission, above its vertiport, on its day.
    // The highest ground flown over is the departure's or the landing's (the reserve's).
    let c = &params.conditions;
    let air = c.air(plan.settings.atmosphere).at(c.elevation_m.max(c.landing()), c.isa_offset_k);
    let top = params.main.cruise_altitude_m.max(params.reserve.cruise_altitude_m);
    let sound = air.speed_of_sound(top);
    if let Some(g) = aircraft.groups.iter().find(|g| g.rotor.tip_speed > crate::catalog::MAX_TIP_MACH * sound) {
        return Err(format!(
            "{}: rotors.{}.tip_speed_mps: {} m/s is tip Mach {:.3} at {top} m above a vertiport at {} m, ISA{:+} K \
             (sound at {sound:.1} m/s); at most {}",
            plan.aircraft[case.aircraft].path.display(),
            g.name,
            g.rotor.tip_speed,
            g.rotor.tip_speed / sound,
            air.elevation,
            params.conditions.isa_offset_k,
            crate::catalog::MAX_TIP_MACH
        ));
    }
    if !design_incidence(&mut aircraft, &params, params.conditions.air(plan.settings.atmosphere)) {
        return Err(format!(
            "{}: wing.incidence_deg = \"level_cruise\": no angle below stall lifts {} kg at {} m/s",
            plan.aircraft[case.aircraft].path.display(),
            aircraft.mass,
            params.cruise_speed_mps
        ));
    }
    Ok((aircraft, params))
}

/// One case's outcome in a study that builds its case itself: the case's keys, and its result
/// or why the case could not be built.
#[derive(Debug, Clone)]
pub struct CaseOutcome<T> {
    pub aircraft_id: String,
    pub case_id: String,
    pub case_index: usize,
    /// The case's swept values, in `Plan::param_paths` order (its `p_*` columns).
    pub param_values: Vec<Option<Param>>,
    pub result: Result<T, String>,
}

impl<T> CaseOutcome<T> {
    pub fn of(plan: &Plan, case: &Case, result: Result<T, String>) -> Self {
        CaseOutcome {
            aircraft_id: plan.aircraft[case.aircraft].id.clone(),
            case_id: case.id.clone(),
            case_index: case.index,
            param_values: plan.param_values(case),
            result,
        }
    }

    /// (aircraft id, case id), as `Study::ids` gives them.
    pub fn ids(&self) -> (&str, &str) {
        (&self.aircraft_id, &self.case_id)
    }
}

/// The `p_*` columns of a table, one per swept parameter, from each row's case values: a
/// parameter any case sets as text is a text column, the rest numbers.
pub fn param_columns(plan: &Plan, c: &mut Columns, rows: &[&[Option<Param>]]) {
    for (j, path) in plan.param_paths.iter().enumerate() {
        let name = crate::pipeline::variants::column_name(path);
        if plan.param_text[j] {
            c.text(&name, rows.iter().map(|r| r[j].as_ref().map(|v| v.to_string())));
        } else {
            c.float(&name, "", rows.iter().map(|r| r[j].as_ref().and_then(Param::as_num)));
        }
    }
}
