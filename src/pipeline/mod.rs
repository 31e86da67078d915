//! Runs: a pipeline file (`file`) resolved into the list of evaluations to make (`Plan`),
//! evaluated in parallel (rayon), collected in a fixed order. Knows no equation; writes nothing.

pub mod file;

use crate::catalog::{self, Aircraft, CatalogError};
use crate::mission::evaluate::{evaluate, MissionResult, Settings};
use crate::mission::plan::{Landing, MissionParams};
use file::{LandingChoice, PipelineSpec};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// A pipeline ready to run.
#[derive(Debug, Clone)]
pub struct Plan {
    /// File stem: names the run and its output folder.
    pub name: String,
    pub path: PathBuf,
    pub params: MissionParams,
    pub settings: Settings,
    /// Aircraft in the order the file lists them, each with the file it comes from.
    pub aircraft: Vec<(String, PathBuf)>,
    pub landing: LandingChoice,
    pub landing_overrides: Vec<(String, LandingChoice)>,
}

/// The outcome for one aircraft: its missions, or why it could not fly.
#[derive(Debug, Clone)]
pub enum Outcome {
    Flown {
        aircraft: Box<Aircraft>,
        results: Vec<MissionResult>,
    },
    Invalid {
        id: String,
        error: CatalogError,
    },
}

/// A fatal problem with the pipeline file itself.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {field}: {reason}")]
pub struct PipelineError {
    pub file: String,
    pub field: String,
    pub reason: String,
}

impl Plan {
    /// Reads and checks a pipeline file.
    pub fn load(path: &Path) -> Result<Plan, PipelineError> {
        let spec = PipelineSpec::load(path)?;
        let err = |field: &str, reason: String| PipelineError {
            file: path.display().to_string(),
            field: field.into(),
            reason,
        };
        spec.mission
            .validate()
            .map_err(|(f, r)| err(&format!("mission.{f}"), r))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let catalog_dir = dir.join(&spec.catalog);
        if spec.aircraft.is_empty() {
            return Err(err("aircraft", "names no aircraft".into()));
        }
        let aircraft = spec
            .aircraft
            .iter()
            .map(|id| (id.clone(), catalog_dir.join(format!("{id}.toml"))))
            .collect();
        let name = path
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("run")
            .to_string();
        Ok(Plan {
            name,
            path: path.to_path_buf(),
            params: spec.mission,
            settings: Settings {
                atmosphere: spec.atmosphere,
                basis: spec.power_basis,
            },
            aircraft,
            landing: spec.landing,
            landing_overrides: spec.landing_overrides.into_iter().collect(),
        })
    }

    /// The landings flown by one aircraft.
    pub fn landings_for(&self, aircraft: &Aircraft) -> Vec<Landing> {
        let choice = self
            .landing_overrides
            .iter()
            .find(|(id, _)| *id == aircraft.id)
            .map_or(self.landing, |(_, c)| *c);
        match choice {
            LandingChoice::Paper => vec![aircraft.landing],
            LandingChoice::Vertical => vec![Landing::Vertical],
            LandingChoice::NonVertical => vec![Landing::NonVertical],
            LandingChoice::Both => vec![Landing::Vertical, Landing::NonVertical],
        }
    }

    /// Loads every aircraft and flies every (aircraft, landing) in parallel; order is the plan's.
    pub fn run(&self) -> Vec<Outcome> {
        let loaded: Vec<Result<Aircraft, (String, CatalogError)>> = self
            .aircraft
            .iter()
            .map(|(id, path)| catalog::load(path).map_err(|e| (id.clone(), e)))
            .collect();
        let jobs: Vec<(usize, Landing)> = loaded
            .iter()
            .enumerate()
            .filter_map(|(i, a)| a.as_ref().ok().map(|a| (i, a)))
            .flat_map(|(i, a)| self.landings_for(a).into_iter().map(move |l| (i, l)))
            .collect();
        let flown: Vec<(usize, [MissionResult; 2])> = jobs
            .par_iter()
            .map(|&(i, landing)| {
                let a = loaded[i].as_ref().expect("only loaded aircraft are flown");
                let (main, reserve) = evaluate(a, &self.params, landing, self.settings);
                (i, [main, reserve])
            })
            .collect();
        loaded
            .into_iter()
            .enumerate()
            .map(|(i, a)| match a {
                Ok(aircraft) => Outcome::Flown {
                    aircraft: Box::new(aircraft),
                    results: flown
                        .iter()
                        .filter(|(j, _)| *j == i)
                        .flat_map(|(_, r)| r.iter().cloned())
                        .collect(),
                },
                Err((id, error)) => Outcome::Invalid { id, error },
            })
            .collect()
    }
}
