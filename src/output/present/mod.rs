//! Presenting: what a finished run wrote, read back and shown. The polars aggregation, the
//! fleet table for the terminal, the HTML report, the comparison of two runs, the charts, and
//! the selection of cases a recording holds. Imports `write` (to read manifests and write the
//! tables it consolidates), never the other way.

pub mod aggregate;
pub mod compare;
pub mod design;
pub mod figures;
pub mod plots;
pub mod report;
pub mod select;
pub mod table;

use crate::catalog::Aircraft;
use crate::mission::evaluate::MissionResult;

/// One case's flown missions, as the figures and a recording read them.
#[derive(Debug, Clone, Copy)]
pub struct Flown<'a> {
    pub aircraft_id: &'a str,
    pub case_id: &'a str,
    pub aircraft: &'a Aircraft,
    pub missions: &'a [MissionResult],
    /// Whether the case failed (`--rerun-select failed`).
    pub failed: bool,
}
