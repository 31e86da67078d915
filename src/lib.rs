//! evtol-mission: whole-mission power, energy and range of eVTOL aircraft, after
//! "Trajectory Modelling of Transition Regime Using Blade Element Method for Different eVTOL
//! Aircraft Configurations". Data flows one way: catalog -> cases -> physics per step ->
//! columns -> Parquet parts -> polars aggregation. Physics knows nothing of files.
//!
//! The modules, each importing only those listed before it (`tests/architecture.rs` checks):
//! - `vocab`, `physics`: the words every layer shares (mission, landing, flight phase), and one
//!   time step's physics in SI units;
//! - `catalog`: aircraft files read and checked;
//! - `mission`: Table 1's missions flown step by step, Eq. 36's budget, the pack;
//! - `pipeline`: a pipeline file resolved into cases, and their parallel schedule;
//! - `output`: writing (columns, parts, manifests, placement), then presenting (aggregation,
//!   tables, report, comparison, figures), then the rerun recording;
//! - `study`: what a pipeline computes, one file per study, and the one list of them;
//! - `batch`: the driver that runs any study's cases into its outputs.

pub mod batch;
pub mod catalog;
pub mod mission;
pub mod output;
pub mod physics;
pub mod pipeline;
pub mod study;
pub mod vocab;
