//! Outputs at the edge: part files as cases finish, shard manifests, the polars aggregation and
//! the fleet table. Reads results, never recomputes physics.

pub mod aggregate;
pub mod coded;
pub mod columns;
pub mod compare;
pub mod figures;
pub mod manifest;
pub mod parts;
pub mod place;
pub mod plots;
#[cfg(feature = "rerun")]
pub mod record;
pub mod report;
pub mod select;
pub mod table;
