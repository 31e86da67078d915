//! Outputs at the edge, in two halves that never import each other back: `write` makes files
//! (columns, coded pages, part files, manifests, where a run lands), `present` reads what a run
//! wrote and shows it (the polars aggregation, tables, the report, comparisons, figures, the
//! selection of cases to record). `record` streams rerun recordings. Reads results, never
//! recomputes physics.

pub mod present;
pub mod record;
pub mod write;
