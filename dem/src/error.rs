//! The errors of the DEM crate: bad parameters, bad scenes, bad calls and a
//! simulation that blew up. Each message names the key or index, the value
//! found and what was expected.

use scene::SceneError;

/// Everything that can go wrong when building or driving a DEM [`crate::Engine`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DemError {
    /// The scene failed [`scene::Scene::validate`].
    #[error("invalid scene: {0}")]
    Scene(#[from] SceneError),
    /// A [`crate::DemParams`] field out of its range (or not finite).
    #[error("DEM parameter {key} = {value} is out of range, expected {expected}")]
    Param {
        /// The field name, as in the parameter file.
        key: &'static str,
        /// The value found.
        value: f64,
        /// The allowed range, in words.
        expected: &'static str,
    },
    /// A material the spring-dashpot law cannot represent.
    #[error("{owner}: {param} = {value} cannot be used by the spring-dashpot contact law, expected {expected}")]
    Material {
        /// "disk-disk material" or "wall 'left'".
        owner: String,
        /// "eps", "mu" or "beta0".
        param: &'static str,
        /// The value found.
        value: f64,
        /// The allowed range, in words.
        expected: &'static str,
    },
    /// A wall index that the scene does not have (or a wall already removed).
    #[error("wall {index} does not exist or was removed, expected one of the scene's {count} walls still present")]
    NoSuchWall {
        /// The index given.
        index: usize,
        /// Number of walls in the scene.
        count: usize,
    },
    /// `set_materials` was given the wrong number of wall materials.
    #[error("{found} wall materials given, expected {expected} (one per wall of the scene, in scene order)")]
    WallCount {
        /// Number of materials given.
        found: usize,
        /// Number of walls in the scene.
        expected: usize,
    },
    /// A scene feature a mode does not support.
    #[error("the {mode} mode does not support {feature}, expected a scene without it")]
    Unsupported {
        /// The mode's name.
        mode: &'static str,
        /// What the scene asked for.
        feature: &'static str,
    },
    /// Bytes that are not a checkpoint this build can read.
    #[error("unreadable DEM checkpoint: {problem}, expected {expected}")]
    Checkpoint {
        /// What was found.
        problem: String,
        /// What a valid checkpoint has there.
        expected: &'static str,
    },
    /// A mode whose state cannot be saved was asked for a checkpoint.
    #[error("the {mode} mode cannot be checkpointed (rapier's solver state is not saved), expected the spring-dashpot mode")]
    NoCheckpoint {
        /// The mode's name.
        mode: &'static str,
    },
    /// A mode that cannot rescale velocities was asked to.
    #[error("the {mode} mode cannot rescale velocities (rapier's solver keeps its own), expected the spring-dashpot mode")]
    NoRescale {
        /// The mode's name.
        mode: &'static str,
    },
    /// A velocity scale factor that is not finite and positive.
    #[error("velocity scale factor {factor}, expected a finite factor > 0")]
    ScaleFactor {
        /// The factor given.
        factor: f64,
    },
    /// The state became NaN or infinite.
    #[error("disk {disk} has a non-finite state at t = {time} s, expected finite positions and velocities (is dt small enough for the contact stiffness?)")]
    NonFinite {
        /// The first disk found with a non-finite state.
        disk: usize,
        /// Simulated time, s.
        time: f64,
    },
}
