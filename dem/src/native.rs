//! The rapier-native mode: rapier2d's own `PhysicsPipeline` and impulse
//! solver on the same scene (docs/model.md section 7).
//!
//! Each disk is a dynamic rigid body with a ball collider of the disk's mass
//! (rapier then gives it `I = m a^2 / 2`, the solid disk); each wall a fixed
//! half-space collider. A physics hook sets every contact's restitution and
//! friction coefficient to the pair's `eps` and `mu` (disk-disk, or the
//! wall's own). rapier has no `beta0`: in stick its friction drives the
//! tangential contact velocity to zero (`beta = 0`). The contact softness
//! (position correction) is made stiff: natural frequency
//! `native_frequency_dt / dt`, damping ratio `native_damping_ratio`. The
//! step is the same `dt = t_c / dt_fraction` as the spring-dashpot mode.
//!
//! A contact is active in a step when the solver applied a normal impulse
//! to it. Its record is built from the two bodies' states before its first
//! and after its last active step: impulse `m_i dv_i - m_i g dt_contact`,
//! energy lost the drop of kinetic plus potential energy of the two. This is
//! exact for an isolated contact (a binary collision), which is what this
//! mode is for; in a dense packing it mixes in the other contacts.
//!
//! Wall disks (rough walls) are fixed rigid bodies with ball colliders and
//! their wall's material; a contact with one is reported as a contact with
//! its wall, with the normal from the wall disk's centre to the disk.
//!
//! Periodic scenes are refused (rapier has no periodicity and ghost bodies
//! would need their own solver coupling).

use crate::observer::{ContactForce, ContactSummary, Observer, Stats};
use crate::{DemError, DemMode, DemParams};
use rapier2d_f64::prelude::{
    ActiveCollisionTypes, ActiveHooks, BroadPhaseBvh, CCDSolver, ColliderBuilder, ColliderHandle,
    ColliderSet, ContactModificationContext, ImpulseJointSet, IntegrationParameters, IslandManager,
    MultibodyJointSet, NarrowPhase, PhysicsHooks, PhysicsPipeline, RigidBodyBuilder,
    RigidBodyHandle, RigidBodySet, SharedShape, SpringCoefficients,
};
use scene::{Material, Partner, Scene, Snapshot, Vec2};
use std::collections::BTreeMap;

const WALL_BIT: u128 = 1 << 64;
const WALL_DISK_BIT: u128 = 2 << 64;
const INDEX: u128 = u64::MAX as u128;

struct Hooks {
    disk: Material,
    walls: Vec<Material>,
    /// The wall of each wall disk.
    wall_of: Vec<usize>,
}

impl PhysicsHooks for Hooks {
    fn modify_solver_contacts(&self, ctx: &mut ContactModificationContext) {
        let d1 = ctx.colliders[ctx.collider1].user_data;
        let d2 = ctx.colliders[ctx.collider2].user_data;
        let fixed = [d1, d2].into_iter().find(|d| d & !INDEX != 0);
        let m = match fixed {
            Some(d) if d & WALL_DISK_BIT != 0 => self.walls[self.wall_of[(d & INDEX) as usize]],
            Some(d) => self.walls[(d & INDEX) as usize],
            None => self.disk,
        };
        *ctx.restitution = m.eps;
        *ctx.friction = m.mu;
    }
}

#[derive(Debug, Clone, Copy)]
struct Live {
    t_start: f64,
    normal_start: Vec2,
    energy_start: f64,
    vel_start: Vec2,
    steps: u64,
}

pub(crate) struct Native {
    pipeline: PhysicsPipeline,
    ip: IntegrationParameters,
    islands: IslandManager,
    broad: BroadPhaseBvh,
    narrow: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    joints: ImpulseJointSet,
    multibody: MultibodyJointSet,
    ccd: CCDSolver,
    hooks: Hooks,
    disk_bodies: Vec<Option<RigidBodyHandle>>,
    wall_colliders: Vec<Option<ColliderHandle>>,
    wall_geom: Vec<(Vec2, Vec2)>,
    /// Wall disks: body, centre, radius.
    wall_disks: Vec<(Option<RigidBodyHandle>, Vec2, f64)>,
    radius: Vec<f64>,
    mass: Vec<f64>,
    prev: Vec<(Vec2, Vec2, f64)>,
    live: BTreeMap<Key, Live>,
    pending: Vec<ContactSummary>,
    gravity: Vec2,
    outflow: Option<f64>,
    time: f64,
    stats: Stats,
}

/// Contact keys: `(i, 0, j)` disk pair, `(i, 1, w)` wall, `(i, 2, k)` wall
/// disk `k`.
type Key = (usize, u8, usize);

/// rapier's integration parameters for the DEM time step of `params`: the
/// length unit the mean diameter, the contact softness of the native mode.
fn integration_parameters(scene: &Scene, params: &DemParams) -> IntegrationParameters {
    let dt = params.dt();
    let mut ip = IntegrationParameters {
        dt,
        ..Default::default()
    };
    let mean_d = if scene.disks.is_empty() {
        1.0
    } else {
        2.0 * scene.disks.iter().map(|d| d.radius()).sum::<f64>() / scene.disks.len() as f64
    };
    ip.length_unit = mean_d;
    let soft =
        SpringCoefficients::new(params.native_frequency_dt / dt, params.native_damping_ratio);
    ip.contact_softness = soft;
    ip.static_contact_softness = soft;
    ip
}

/// One dynamic body and ball collider per disk, in scene order.
fn insert_disks(
    scene: &Scene,
    bodies: &mut RigidBodySet,
    colliders: &mut ColliderSet,
) -> Vec<Option<RigidBodyHandle>> {
    let mut disk_bodies = Vec::with_capacity(scene.disks.len());
    for (k, d) in scene.disks.iter().enumerate() {
        let h = bodies.insert(
            RigidBodyBuilder::dynamic()
                .translation(d.pos)
                .linvel(d.vel)
                .angvel(d.spin)
                .can_sleep(false)
                .build(),
        );
        colliders.insert_with_parent(
            ColliderBuilder::ball(d.radius())
                .mass(d.mass)
                .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS)
                .user_data(k as u128)
                .build(),
            h,
            bodies,
        );
        disk_bodies.push(Some(h));
    }
    disk_bodies
}

/// One collider per wall, in scene order.
fn insert_walls(scene: &Scene, colliders: &mut ColliderSet) -> Vec<Option<ColliderHandle>> {
    scene
        .walls
        .iter()
        .enumerate()
        .map(|(k, w)| {
            Some(
                colliders.insert(
                    ColliderBuilder::new(SharedShape::new(w.shape))
                        .position(w.pose)
                        .active_collision_types(ActiveCollisionTypes::default())
                        .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS)
                        .user_data(WALL_BIT | k as u128)
                        .build(),
                ),
            )
        })
        .collect()
}

/// One fixed body and ball collider per wall disk: its handle, centre and
/// radius.
fn insert_wall_disks(
    scene: &Scene,
    bodies: &mut RigidBodySet,
    colliders: &mut ColliderSet,
) -> Vec<(Option<RigidBodyHandle>, Vec2, f64)> {
    scene
        .wall_disks
        .iter()
        .enumerate()
        .map(|(k, w)| {
            let h = bodies.insert(RigidBodyBuilder::fixed().translation(w.pos).build());
            colliders.insert_with_parent(
                ColliderBuilder::ball(w.radius())
                    .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS)
                    .user_data(WALL_DISK_BIT | k as u128)
                    .build(),
                h,
                bodies,
            );
            (Some(h), w.pos, w.radius())
        })
        .collect()
}

impl Native {
    /// Takes body `h` out of the world with its collider and joints.
    fn remove_body(&mut self, h: RigidBodyHandle) {
        self.bodies.remove(
            h,
            &mut self.islands,
            &mut self.colliders,
            &mut self.joints,
            &mut self.multibody,
            true,
        );
    }

    pub(crate) fn new(scene: &Scene, params: &DemParams) -> Result<Self, DemError> {
        if scene.periodic.x || scene.periodic.y {
            return Err(DemError::Unsupported {
                mode: DemMode::RapierNative.name(),
                feature: "periodic boundaries",
            });
        }
        let ip = integration_parameters(scene, params);
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let disk_bodies = insert_disks(scene, &mut bodies, &mut colliders);
        let wall_colliders = insert_walls(scene, &mut colliders);
        let wall_disks = insert_wall_disks(scene, &mut bodies, &mut colliders);
        let mut s = Self {
            pipeline: PhysicsPipeline::new(),
            ip,
            islands: IslandManager::new(),
            broad: BroadPhaseBvh::new(),
            narrow: NarrowPhase::new(),
            bodies,
            colliders,
            joints: ImpulseJointSet::new(),
            multibody: MultibodyJointSet::new(),
            ccd: CCDSolver::new(),
            hooks: Hooks {
                disk: scene.material,
                walls: scene.walls.iter().map(|w| w.material).collect(),
                wall_of: scene.wall_disks.iter().map(|w| w.wall).collect(),
            },
            wall_disks,
            disk_bodies,
            wall_colliders,
            wall_geom: scene
                .walls
                .iter()
                .map(|w| (w.point(), w.normal()))
                .collect(),
            radius: scene.disks.iter().map(|d| d.radius()).collect(),
            mass: scene.disks.iter().map(|d| d.mass).collect(),
            prev: Vec::new(),
            live: BTreeMap::new(),
            pending: Vec::new(),
            gravity: scene.gravity,
            outflow: scene.outflow_y,
            time: 0.0,
            stats: Stats::default(),
        };
        s.prev = s.states();
        Ok(s)
    }

    pub(crate) fn time(&self) -> f64 {
        self.time
    }

    pub(crate) fn dt(&self) -> f64 {
        self.ip.dt
    }

    pub(crate) fn stats(&self) -> Stats {
        self.stats
    }

    fn states(&self) -> Vec<(Vec2, Vec2, f64)> {
        self.disk_bodies
            .iter()
            .map(|h| match h {
                Some(h) => {
                    let b = &self.bodies[*h];
                    (b.translation(), b.linvel(), b.angvel())
                }
                None => (Vec2::ZERO, Vec2::ZERO, 0.0),
            })
            .collect()
    }

    fn energy(&self, k: usize, s: &[(Vec2, Vec2, f64)]) -> f64 {
        let (p, v, w) = s[k];
        let (m, a) = (self.mass[k], self.radius[k]);
        0.5 * m * v.length_squared() + 0.25 * m * a * a * w * w - m * self.gravity.dot(p)
    }

    /// Every contact that received a normal impulse in the last step, with
    /// its impulse on disk `i`.
    fn acting(&self) -> Vec<(Key, Vec2, Vec2)> {
        let mut out = Vec::new();
        for pair in self.narrow.contact_pairs() {
            let (Some(c1), Some(c2)) = (
                self.colliders.get(pair.collider1),
                self.colliders.get(pair.collider2),
            ) else {
                continue;
            };
            let mut imp1 = Vec2::ZERO;
            let mut any = false;
            for m in pair.solver_manifolds() {
                let n = m.data.normal;
                let t = Vec2::new(n.y, -n.x);
                for p in &m.points {
                    if p.data.impulse > 0.0 {
                        any = true;
                    }
                    imp1 += -p.data.impulse * n + p.data.tangent_impulse[0] * t;
                }
            }
            if !any {
                continue;
            }
            let (d1, d2) = (c1.user_data, c2.user_data);
            let idx = |d: u128| (d & INDEX) as usize;
            // 0: a disk, 1: a wall, 2: a wall disk.
            let kind = |d: u128| (d >> 64) as u8;
            let entry = match (kind(d1), kind(d2)) {
                (0, 0) => {
                    let (a, b) = (idx(d1), idx(d2));
                    let imp_a = imp1;
                    let (i, j, imp) = if a < b { (a, b, imp_a) } else { (b, a, -imp_a) };
                    let p = self.prev_pos(i) - self.prev_pos(j);
                    ((i, 0u8, j), p.normalize_or_zero(), imp)
                }
                (0, f) => {
                    let (i, k) = (idx(d1), idx(d2));
                    ((i, f, k), self.fixed_normal(f, k, i), imp1)
                }
                (f, 0) => {
                    let (i, k) = (idx(d2), idx(d1));
                    ((i, f, k), self.fixed_normal(f, k, i), -imp1)
                }
                _ => continue,
            };
            out.push(entry);
        }
        out.sort_by_key(|a| a.0);
        out
    }

    fn prev_pos(&self, k: usize) -> Vec2 {
        self.prev[k].0
    }

    /// The normal towards disk `i` of wall (`kind` 1) or wall disk
    /// (`kind` 2) `k`.
    fn fixed_normal(&self, kind: u8, k: usize, i: usize) -> Vec2 {
        if kind == 1 {
            self.wall_geom[k].1
        } else {
            (self.prev_pos(i) - self.wall_disks[k].1).normalize_or_zero()
        }
    }

    /// The partner as records name it: a wall disk is its wall.
    fn partner_of(&self, k: Key) -> Partner {
        match k.1 {
            0 => Partner::Disk(k.2),
            1 => Partner::Wall(k.2),
            _ => Partner::Wall(self.hooks.wall_of[k.2]),
        }
    }

    fn finish(&self, key: Key, l: &Live, now: &[(Vec2, Vec2, f64)], t_end: f64) -> ContactSummary {
        let (i, partner) = (key.0, self.partner_of(key));
        let mut e_end = self.energy(i, now);
        if let Partner::Disk(j) = partner {
            e_end += self.energy(j, now);
        }
        let impulse = self.mass[i] * (now[i].1 - l.vel_start)
            - self.mass[i] * self.gravity * (t_end - l.t_start);
        ContactSummary {
            i,
            partner,
            t_start: l.t_start,
            t_end,
            normal_start: l.normal_start,
            impulse,
            energy_lost: l.energy_start - e_end,
            max_overlap: 0.0,
            steps: l.steps,
        }
    }

    pub(crate) fn step(&mut self, obs: &mut impl Observer) -> Result<(), DemError> {
        for s in self.pending.drain(..) {
            obs.on_collision(&s.record());
            obs.on_contact(&s);
        }
        let t0 = self.time;
        self.pipeline.step(
            self.gravity,
            &self.ip,
            &mut self.islands,
            &mut self.broad,
            &mut self.narrow,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.joints,
            &mut self.multibody,
            &mut self.ccd,
            &self.hooks,
            &(),
        );
        self.stats.steps += 1;
        self.time = self.stats.steps as f64 * self.ip.dt;
        let acting = self.acting();
        let now = self.states();

        // Contacts that stopped acting: they ended at the start of this step.
        let acting_keys: Vec<_> = acting.iter().map(|a| a.0).collect();
        let ended: Vec<_> = self
            .live
            .keys()
            .copied()
            .filter(|k| acting_keys.binary_search(k).is_err())
            .collect();
        let mut done = Vec::new();
        for k in ended {
            let l = self.live.remove(&k).expect("key taken from the map");
            done.push(self.finish(k, &l, &self.prev, t0));
        }
        for (k, normal, _) in &acting {
            let e0 = {
                let mut e = self.energy(k.0, &self.prev);
                if k.1 == 0 {
                    e += self.energy(k.2, &self.prev);
                }
                e
            };
            let v0 = self.prev[k.0].1;
            let l = self.live.entry(*k).or_insert_with(|| Live {
                t_start: t0,
                normal_start: *normal,
                energy_start: e0,
                vel_start: v0,
                steps: 0,
            });
            if l.steps == 0 {
                self.stats.contacts_begun += 1;
            }
            l.steps += 1;
        }
        self.prev = now;

        let mut exits = Vec::new();
        if let Some(y) = self.outflow {
            for k in 0..self.disk_bodies.len() {
                if let Some(h) = self.disk_bodies[k] {
                    if self.bodies[h].translation().y < y {
                        self.remove_body(h);
                        self.disk_bodies[k] = None;
                        exits.push(k);
                    }
                }
            }
            for &k in &exits {
                let keys: Vec<_> = self
                    .live
                    .keys()
                    .copied()
                    .filter(|key| key.0 == k || (key.1 == 0 && key.2 == k))
                    .collect();
                for key in keys {
                    let l = self.live.remove(&key).expect("key taken from the map");
                    done.push(self.finish(key, &l, &self.prev, self.time));
                }
            }
        }
        self.stats.exits += exits.len() as u64;
        self.stats.contacts_ended += done.len() as u64;
        for s in &done {
            obs.on_collision(&s.record());
            obs.on_contact(s);
        }
        for k in exits {
            obs.on_exit(k, self.time);
        }
        for (k, h) in self.disk_bodies.iter().enumerate() {
            if let Some(h) = h {
                let b = &self.bodies[*h];
                if !(b.translation().is_finite()
                    && b.linvel().is_finite()
                    && b.angvel().is_finite())
                {
                    return Err(DemError::NonFinite {
                        disk: k,
                        time: self.time,
                    });
                }
            }
        }
        Ok(())
    }

    pub(crate) fn snapshot(&self) -> Snapshot {
        let mut s = Snapshot {
            time: self.time,
            ..Default::default()
        };
        for (k, h) in self.disk_bodies.iter().enumerate() {
            if let Some(h) = h {
                let b = &self.bodies[*h];
                s.id.push(k);
                s.pos.push(b.translation());
                s.vel.push(b.linvel());
                s.spin.push(b.angvel());
                s.radius.push(self.radius[k]);
                s.mass.push(self.mass[k]);
            }
        }
        s
    }

    pub(crate) fn contacts(&self) -> Vec<ContactForce> {
        let dt = self.ip.dt;
        self.acting()
            .into_iter()
            .map(|(k, normal, imp)| {
                let i = k.0;
                let pi = self.prev[i].0;
                let (branch, overlap) = match k.1 {
                    0 => {
                        let d = pi - self.prev[k.2].0;
                        (d, self.radius[i] + self.radius[k.2] - d.length())
                    }
                    1 => {
                        let (pt, n) = self.wall_geom[k.2];
                        let dist = n.dot(pi - pt);
                        (n * dist, self.radius[i] - dist)
                    }
                    _ => {
                        // From the contact point on the wall disk's rim.
                        let (_, c, r) = self.wall_disks[k.2];
                        let d = pi - c;
                        let dist = d.length();
                        (d * ((dist - r) / dist), self.radius[i] + r - dist)
                    }
                };
                ContactForce {
                    i,
                    partner: self.partner_of(k),
                    normal,
                    overlap,
                    force: imp / dt,
                    branch,
                    pos: pi,
                }
            })
            .collect()
    }

    pub(crate) fn wall_disk_positions(&self) -> Vec<Vec2> {
        self.wall_disks
            .iter()
            .map(|&(h, p, _)| h.map_or(p, |h| self.bodies[h].translation()))
            .collect()
    }

    pub(crate) fn remove_wall(&mut self, w: usize) -> Result<(), DemError> {
        let count = self.wall_colliders.len();
        let Some(h) = self.wall_colliders.get_mut(w).and_then(Option::take) else {
            return Err(DemError::NoSuchWall { index: w, count });
        };
        self.colliders
            .remove(h, &mut self.islands, &mut self.bodies, true);
        // The wall's rough lining goes with it.
        for k in 0..self.wall_disks.len() {
            if self.hooks.wall_of[k] != w {
                continue;
            }
            if let Some(b) = self.wall_disks[k].0.take() {
                self.remove_body(b);
            }
        }
        let wall_of = &self.hooks.wall_of;
        let keys: Vec<_> = self
            .live
            .keys()
            .copied()
            .filter(|k| (k.1 == 1 && k.2 == w) || (k.1 == 2 && wall_of[k.2] == w))
            .collect();
        for key in keys {
            let l = self.live.remove(&key).expect("key taken from the map");
            let s = self.finish(key, &l, &self.prev, self.time);
            self.pending.push(s);
            self.stats.contacts_ended += 1;
        }
        Ok(())
    }

    pub(crate) fn set_materials(
        &mut self,
        disk: Material,
        walls: &[Material],
    ) -> Result<(), DemError> {
        if walls.len() != self.hooks.walls.len() {
            return Err(DemError::WallCount {
                found: walls.len(),
                expected: self.hooks.walls.len(),
            });
        }
        crate::law::ContactLaw::new(
            &disk,
            1.0,
            false,
            Default::default(),
            Default::default(),
            &|| "disk-disk material".into(),
        )?;
        for (k, m) in walls.iter().enumerate() {
            crate::law::ContactLaw::new(
                m,
                1.0,
                false,
                Default::default(),
                Default::default(),
                &|| format!("wall {k}"),
            )?;
        }
        self.hooks.disk = disk;
        self.hooks.walls = walls.to_vec();
        Ok(())
    }
}
