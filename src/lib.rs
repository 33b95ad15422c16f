//! The granular ED/DEM suite's root package. It exists so that the top-level
//! `tests/` (ED/DEM discrepancy regression tests) and `benches/` (criterion
//! benchmarks) build; the code lives in the member crates `scene`, `ed`,
//! `dem` and `compare`, re-exported here.

pub use dem;
pub use ed;
pub use scene;
