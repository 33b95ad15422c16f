//! The shared problem statement of the suite, in parry2d-f64 terms.
//!
//! A [`Scene`] is what both engines (`ed`, the event-driven hard-disk engine,
//! and `dem`, the soft-sphere reference) are built from: disks (a parry2d
//! [`Ball`] plus position, velocity, spin and mass), walls (parry2d
//! [`HalfSpace`]s at a pose), optional periodic boundaries, gravity, an
//! optional outflow level, and the materials of the collision model
//! (`docs/model.md` sections 1 and 3).
//!
//! Vectors are parry2d-f64's own [`Vec2`] (glam's `DVec2`, which rapier2d-f64
//! and parry2d-f64 both expose), so one vector type serves the whole
//! workspace.
//!
//! Units are SI (m, s, kg) throughout. Masses are per unit length of a
//! cylinder (a disk of density `rho` and radius `a` has `m = rho pi a^2`, in
//! kg/m), see [`Disk::with_density`].
//!
//! ```
//! use scene::{Disk, Material, Rect, Scene, Vec2, Wall};
//!
//! // A 10 mm box with a floor, and a glass disk of 1 mm diameter above it.
//! let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(0.01, 0.01)));
//! s.add_wall(Wall::floor("bottom", 0.0, Material::FIG1_WALL));
//! let id = s.add_disk(Disk::with_density(Vec2::new(0.005, 0.002), 0.5e-3, scene::GLASS_DENSITY));
//! assert_eq!(id, 0);
//! s.validate().expect("no overlap, every value in range");
//! // A disk through the floor is refused, with the reason.
//! s.add_disk(Disk::with_density(Vec2::new(0.002, 0.0001), 0.5e-3, 2500.0));
//! assert!(s.validate().is_err());
//! ```
#![warn(missing_docs)]

pub mod container;
mod disk;
mod error;
mod grid;
mod material;
pub mod packing;
pub mod rough_wall;
mod snapshot;
mod wall;
mod wall_disk;

pub use disk::{Disk, Q_DISK};
pub use error::SceneError;
pub use material::{Material, MaterialFault};
pub use rough_wall::RoughWall;
pub use snapshot::{CollisionRecord, Partner, Snapshot};
pub use wall::{Wall, WallRole};
pub use wall_disk::WallDisk;

pub use parry2d_f64::math::{Pose, Real, Vector as Vec2};
pub use parry2d_f64::shape::{Ball, HalfSpace};

/// Standard gravity, m/s^2 (docs/model.md section 1).
pub const G_STANDARD: f64 = 9.81;

/// Density of glass, kg/m^3 (docs/model.md section 1).
pub const GLASS_DENSITY: f64 = 2500.0;

/// An axis-aligned rectangle, in m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    /// Lower-left corner, m.
    pub min: Vec2,
    /// Upper-right corner, m.
    pub max: Vec2,
}

impl Rect {
    /// A rectangle from its corners.
    pub fn new(min: Vec2, max: Vec2) -> Self {
        Self { min, max }
    }

    /// Width and height, m.
    pub fn size(&self) -> Vec2 {
        self.max - self.min
    }
}

/// Periodic boundaries: which directions wrap around the scene's domain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Periodic {
    /// Wrap in x over `[domain.min.x, domain.max.x)`.
    pub x: bool,
    /// Wrap in y over `[domain.min.y, domain.max.y)`.
    pub y: bool,
}

/// The problem statement both engines are built from.
///
/// Build one with [`Scene::new`], add disks and walls, then call
/// [`Scene::validate`] (the engines call it too, and refuse invalid scenes).
#[derive(Debug, Clone)]
pub struct Scene {
    /// The disks, indexed by their position in this vector (their id).
    pub disks: Vec<Disk>,
    /// The walls, indexed by their position in this vector.
    pub walls: Vec<Wall>,
    /// The immobile disks of rough walls, indexed by their position in this
    /// vector. Default: none (flat walls).
    pub wall_disks: Vec<WallDisk>,
    /// The region the disks live in, m. In periodic directions it is the
    /// periodic cell; otherwise it sizes the engines' spatial grids, and disks
    /// may leave it (upwards, say) without error.
    pub domain: Rect,
    /// Which directions are periodic. Default: none.
    pub periodic: Periodic,
    /// Gravity, m/s^2. Default `(0, -9.81)`.
    pub gravity: Vec2,
    /// Disks whose centre falls below this height (m) leave the simulation
    /// and are counted. `None`: nobody leaves. Default `None`.
    pub outflow_y: Option<f64>,
    /// The disk-disk material `(eps, mu, beta0)`.
    pub material: Material,
}

impl Scene {
    /// An empty scene over `domain`, with standard gravity, no walls, no
    /// periodicity, no outflow and the default material.
    pub fn new(domain: Rect) -> Self {
        Self {
            disks: Vec::new(),
            walls: Vec::new(),
            wall_disks: Vec::new(),
            domain,
            periodic: Periodic::default(),
            gravity: Vec2::new(0.0, -G_STANDARD),
            outflow_y: None,
            material: Material::default(),
        }
    }

    /// Adds a disk and returns its id.
    pub fn add_disk(&mut self, disk: Disk) -> usize {
        self.disks.push(disk);
        self.disks.len() - 1
    }

    /// Adds a wall and returns its index.
    pub fn add_wall(&mut self, wall: Wall) -> usize {
        self.walls.push(wall);
        self.walls.len() - 1
    }

    /// Adds an immobile wall disk and returns its index.
    pub fn add_wall_disk(&mut self, wall_disk: WallDisk) -> usize {
        self.wall_disks.push(wall_disk);
        self.wall_disks.len() - 1
    }

    /// The materials of every wall, in wall order, with the side walls'
    /// replaced by `side` (the other walls keep their own): what a pipe
    /// run hands the engines when its walls' friction comes on.
    pub fn materials_with_sides(&self, side: Material) -> Vec<Material> {
        self.walls
            .iter()
            .map(|w| {
                if w.role == WallRole::Side {
                    side
                } else {
                    w.material
                }
            })
            .collect()
    }

    /// Index of the first wall with this role, if any.
    pub fn wall_with_role(&self, role: WallRole) -> Option<usize> {
        self.walls.iter().position(|w| w.role == role)
    }

    /// Minimum-image separation `a - b` under the scene's periodicity.
    pub fn separation(&self, a: Vec2, b: Vec2) -> Vec2 {
        let mut d = a - b;
        let size = self.domain.size();
        if self.periodic.x {
            d.x -= size.x * (d.x / size.x).round();
        }
        if self.periodic.y {
            d.y -= size.y * (d.y / size.y).round();
        }
        d
    }

    /// Checks every rule of a well-posed scene and returns the first
    /// violation found, naming the particle or wall and the value.
    ///
    /// Rules: every number finite; radius and mass positive; materials with
    /// `eps` in `[0, 1]`, `mu >= 0`, `beta0` in `[-1, 1]`; no two disks
    /// overlapping (minimum image where periodic); no disk crossing a wall;
    /// a periodic direction has no wall across it and the domain is at least
    /// two largest diameters wide in it.
    pub fn validate(&self) -> Result<(), SceneError> {
        error::validate(self)
    }

    /// Largest disk radius, m (0 for an empty scene).
    pub fn max_radius(&self) -> f64 {
        self.disks.iter().map(|d| d.radius()).fold(0.0, f64::max)
    }
}
