//! Writing: Parquet columns and their hand-coded key pages, part files as chunks finish, shard
//! manifests, and the output folder's placement (staging, the atomic swap, interrupts). Knows no
//! study: the names a folder may hold come from the caller (`place::Layout`).

pub mod atomic;
pub mod coded;
pub mod columns;
pub mod manifest;
pub mod parts;
pub mod place;
