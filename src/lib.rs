//! evtol-mission: whole-mission power, energy and range of eVTOL aircraft, after
//! "Trajectory Modelling of Transition Regime Using Blade Element Method for Different eVTOL
//! Aircraft Configurations". Data flows one way: catalog -> cases -> physics per step ->
//! columns -> Parquet parts -> polars aggregation. Physics knows nothing of files.

pub mod batch;
pub mod catalog;
pub mod mission;
pub mod output;
pub mod physics;
pub mod pipeline;
pub mod study;
