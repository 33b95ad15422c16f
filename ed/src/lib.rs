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
//!
//! ```
//! use scene::{Disk, Material, Rect, Scene, Vec2, Wall};
//!
//! // A disk thrown up and sideways under gravity, over a floor it does not reach.
//! let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(0.1, 0.1)));
//! s.add_wall(Wall::floor("bottom", 0.0, Material::default()));
//! let (r0, v0) = (Vec2::new(0.01, 0.05), Vec2::new(0.2, 0.5));
//! s.add_disk(Disk::with_density(r0, 0.5e-3, 2500.0).with_vel(v0));
//!
//! let mut engine = ed::Engine::new(&s, ed::EdParams::default())?;
//! let mut rec = ed::Recorder::default();
//! engine.run_until(0.05, &mut rec)?;
//! // Free flight between events is exact: r0 + v0 t + g t^2 / 2.
//! let t = 0.05;
//! let want = r0 + v0 * t + 0.5 * s.gravity * t * t;
//! assert!((engine.snapshot().pos[0] - want).length() < 1e-15);
//! assert!(rec.collisions.is_empty());
//! # Ok::<(), ed::EdError>(())
//! ```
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
pub use error::{EdError, Short};
pub use event::{Axis, Event, EventKind};
pub use observer::{Observer, Recorder};
pub use params::{CollapseGuard, EdParams, Neighbours, QueueKind};
