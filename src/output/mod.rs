//! Outputs at the edge: result columns to Parquet files (atomically), and the fleet table.
//! Reads results, never recomputes physics.

pub mod columns;
pub mod fleet;
