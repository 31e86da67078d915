//! Studies: what a pipeline computes over its cases. Each study is a module with its cases'
//! evaluation and its tables, behind `Study`; `batch::run` drives every study the same way
//! (cases in chunks, in parallel, parts written while the next chunk runs, shards, a manifest,
//! the staged swap), and `consolidate` turns a finished folder into the study's tables. Data
//! flows one way: pipeline -> study -> outputs.

pub mod mission;
pub mod oei;
pub mod optimal;
pub mod tilt;

use crate::output::columns::Columns;
use crate::pipeline::file::Study as Kind;
use crate::pipeline::{Case, CaseResult, Plan};
use std::path::Path;

/// One kind of study.
pub trait Study: Sync {
    /// What one case gives.
    type Outcome: Send + Sync + Clone;

    /// The name written in the manifest (`study` of the pipeline file).
    fn kind(&self) -> Kind;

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

    /// A chunk's mission results, for a recording (studies that fly whole missions).
    fn recordable<'a>(&self, _chunk: &'a [Self::Outcome]) -> Option<&'a [CaseResult]> {
        None
    }
}

/// One case's outcome in a study that builds its case itself: the case's keys, and its result
/// or why the case could not be built.
#[derive(Debug, Clone)]
pub struct CaseOutcome<T> {
    pub aircraft_id: String,
    pub case_id: String,
    pub case_index: usize,
    pub result: Result<T, String>,
}

impl<T> CaseOutcome<T> {
    pub fn of(plan: &Plan, case: &Case, result: Result<T, String>) -> Self {
        CaseOutcome {
            aircraft_id: plan.aircraft[case.aircraft].id.clone(),
            case_id: case.id.clone(),
            case_index: case.index,
            result,
        }
    }

    /// (aircraft id, case id), as `Study::ids` gives them.
    pub fn ids(&self) -> (&str, &str) {
        (&self.aircraft_id, &self.case_id)
    }
}

/// Consolidates a finished run's folder (every shard's parts) into the tables of the study that
/// wrote it, and returns a table for the terminal.
pub fn consolidate(dir: &Path, kind: Kind) -> Result<String, String> {
    match kind {
        Kind::Missions => mission::consolidate(dir),
        Kind::Tilt => tilt::consolidate(dir),
        Kind::Oei => oei::consolidate(dir),
        Kind::OptimalTransition => optimal::consolidate(dir),
    }
}
