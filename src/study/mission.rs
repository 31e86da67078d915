//! The mission study (`study = "missions"`): each case flies Table 1's main mission and its
//! reserve with every landing it asks for (`Plan::evaluate_case`); the tables are the summary,
//! segments, traces and rotors parts, consolidated into `summary.parquet`, `segments.parquet`
//! and `fleet.parquet`.

use super::Study;
use crate::mission::evaluate::Status;
use crate::output::columns::Columns;
use crate::pipeline::file::Study as Kind;
use crate::pipeline::{Case, CaseResult, Outcome, Plan};
use std::path::Path;

/// Most cases a run may plot (one line each).
pub const PLOT_CASES: usize = 32;

pub struct Missions;

impl Study for Missions {
    type Outcome = CaseResult;

    fn kind(&self) -> Kind {
        Kind::Missions
    }

    fn check(&self, plan: &Plan, cases: usize) -> Result<(), String> {
        if plan.outputs.plots && cases > PLOT_CASES {
            return Err(format!(
                "outputs.plots draws one line per case: at most {PLOT_CASES} cases, this run has {cases}"
            ));
        }
        Ok(())
    }

    fn evaluate(&self, plan: &Plan, case: &Case) -> CaseResult {
        plan.evaluate_case(case)
    }

    fn ids<'a>(&self, r: &'a CaseResult) -> (&'a str, &'a str) {
        (&r.aircraft_id, &r.case.id)
    }

    fn failure(&self, r: &CaseResult) -> Option<String> {
        failure(r)
    }

    fn tables(&self, plan: &Plan, outcomes: &[&CaseResult]) -> Vec<(&'static str, Columns)> {
        crate::output::parts::mission_tables(plan, outcomes)
    }

    fn keeps(&self, plan: &Plan) -> bool {
        plan.outputs.plots
    }

    fn finish(&self, plan: &Plan, dir: &Path, kept: &[CaseResult]) -> Result<Option<String>, String> {
        if plan.outputs.plots {
            crate::output::figures::mission_figures(&dir.join("plots"), kept)?;
            // The report again, now with the charts.
            let shown = crate::output::table::Shown::of(&crate::output::report::read_fleet(dir)?)?;
            crate::output::report::write(dir, &shown, None)?;
        }
        Ok(None)
    }

    fn recordable<'a>(&self, chunk: &'a [CaseResult]) -> Option<&'a [CaseResult]> {
        Some(chunk)
    }
}

/// Why a case failed: its error, or its failed missions' reasons (one said once where both
/// missions share it, as a pack's verdict covers the pair).
pub fn failure(r: &CaseResult) -> Option<String> {
    match &r.outcome {
        Outcome::Invalid { error } => Some(error.clone()),
        Outcome::Flown { results, .. } => {
            let mut reasons: Vec<&str> = Vec::new();
            for m in results.iter().filter(|m| m.status == Status::Failed) {
                if !reasons.contains(&m.reason.as_str()) {
                    reasons.push(&m.reason);
                }
            }
            (!reasons.is_empty()).then(|| reasons.join("; "))
        }
    }
}

/// The consolidated tables, `report.html`, and the fleet table for the terminal.
pub fn consolidate(dir: &Path) -> Result<String, String> {
    let fleet = crate::output::aggregate::aggregate(dir)?;
    crate::output::report::write(dir, &fleet.shown, None)?;
    Ok(crate::output::table::render(&fleet.shown))
}
