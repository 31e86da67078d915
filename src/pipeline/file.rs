//! What a pipeline file says, exactly as written (serde; unknown keys refused).

use super::PipelineError;
use crate::mission::evaluate::PowerBasis;
use crate::mission::plan::MissionParams;
use crate::physics::atmosphere::Atmosphere;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// Which landings an aircraft flies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum LandingChoice {
    /// The one its catalog file names (the paper's, Sec. 3.3).
    #[default]
    Paper,
    Vertical,
    NonVertical,
    Both,
}

fn default_catalog() -> String {
    "../catalog".into()
}

/// `pipelines/<name>.toml`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PipelineSpec {
    /// Folder of aircraft files, relative to the pipeline file.
    #[serde(default = "default_catalog")]
    pub catalog: String,
    /// Aircraft ids (file stems in the catalog).
    pub aircraft: Vec<String>,
    #[serde(default)]
    pub landing: LandingChoice,
    /// Per-aircraft landing choice, by id.
    #[serde(default)]
    pub landing_overrides: BTreeMap<String, LandingChoice>,
    #[serde(default)]
    pub atmosphere: Atmosphere,
    #[serde(default)]
    pub power_basis: PowerBasis,
    #[serde(default)]
    pub mission: MissionParams,
}

impl PipelineSpec {
    pub fn load(path: &Path) -> Result<Self, PipelineError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| PipelineError {
            file: file.clone(),
            field: "-".into(),
            reason: format!("cannot read: {e}"),
        })?;
        let de = toml::Deserializer::parse(&text).map_err(|e| PipelineError {
            file: file.clone(),
            field: "-".into(),
            reason: e.message().to_string(),
        })?;
        serde_path_to_error::deserialize(de).map_err(|e| {
            let field = e.path().to_string();
            let message = e.into_inner().message().to_string();
            let (field, reason) = crate::catalog::describe_serde(&field, &message);
            PipelineError {
                file,
                field,
                reason,
            }
        })
    }
}
