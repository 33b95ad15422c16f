//! The event-driven (ED) engine for hard, inelastic, rough disks under
//! gravity (`docs/model.md` sections 1-4; design in `docs/ed.md`).
//!
//! Build an [`Engine`] from a [`scene::Scene`] and [`EdParams`], then
//! [`Engine::step`] (one event) or [`Engine::run_until`] a time; read the
//! state with [`Engine::snapshot`] and listen to collisions and exits with
//! an [`Observer`].
//!
//! Layers, from the bottom: [`predict`] (pure functions: when will a pair
//! touch, a disk hit a wall, cross a cell boundary or fall out) and
//! [`rules`] (pure functions: Walton's collision rule), the event [`queue`]
//! behind one small interface, the cell list, and the engine loop that ties
//! them together. Nothing below the loop reaches back into it.
#![warn(missing_docs)]

mod cells;
mod engine;
mod error;
mod event;
mod mem;
mod observer;
mod params;
pub mod predict;
pub mod queue;
pub mod rules;

pub use engine::{Checkpoint, Engine, Overlap, Stats};
pub use error::EdError;
pub use event::{Axis, Event, EventKind};
pub use observer::{Observer, Recorder};
pub use params::{CollapseGuard, EdParams, Neighbours, QueueKind};
