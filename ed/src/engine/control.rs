//! Changes between events: removing a wall (with its wall disks) and
//! replacing the materials, e.g. the pipe's bottom and dissipation at
//! t = 0 (docs/pipe-fall.md). Velocity rescaling is `rescale.rs`.

use scene::Material;

use super::state::{Engine, Pend};
use crate::EdError;

impl Engine {
    /// Removes wall `wall` (e.g. the bottom of the pipe at t = 0), and
    /// with it the wall disks that line it, and re-predicts the disks whose
    /// next event was with either.
    pub fn remove_wall(&mut self, wall: usize) -> Result<(), EdError> {
        let n_walls = self.walls.len();
        let w = self
            .walls
            .get_mut(wall)
            .ok_or(EdError::WallIndex { wall, n_walls })?;
        w.active = false;
        let had_disks = self.wall_disks.disks.iter().any(|d| d.wall == wall);
        if had_disks {
            let walls = &self.walls;
            self.wall_disks
                .rebuild(&self.grid, |w| walls.get(w).is_some_and(|x| x.active));
        }
        for i in 0..self.props.len() {
            let with_it = match self.sched[i].pend.what() {
                Pend::Wall(w) => w as usize == wall,
                Pend::WallDisk(k) => self.wall_disks.disks[k as usize].wall == wall,
                _ => false,
            };
            if self.active[i] && with_it {
                self.predict(i)?;
            }
        }
        Ok(())
    }

    /// Replaces the disk-disk material and every wall's material (one per
    /// wall, in scene order), e.g. to switch dissipation on at t = 0.
    /// Trajectories do not change, so nothing is re-predicted.
    pub fn set_materials(&mut self, disk: Material, walls: &[Material]) -> Result<(), EdError> {
        if walls.len() != self.walls.len() {
            return Err(EdError::WallMaterialCount {
                given: walls.len(),
                expected: self.walls.len(),
            });
        }
        crate::error::check_material(|| "disk-disk material".into(), &disk)?;
        for (k, m) in walls.iter().enumerate() {
            crate::error::check_material(|| format!("wall {k}"), m)?;
        }
        self.disk_material = disk;
        for (w, m) in self.walls.iter_mut().zip(walls) {
            w.material = *m;
        }
        Ok(())
    }
}
