//! The spring-dashpot engine: rapier finds the contacts, the law of
//! [`crate::law`] gives the forces, velocity Verlet moves the disks.
//!
//! Integrator (velocity Verlet with a predicted velocity, docs/model.md
//! section 6 for the forces):
//!
//! ```text
//! v(n+1/2) = v(n) + a(n) dt/2          w(n+1/2) = w(n) + alpha(n) dt/2
//! x(n+1)   = x(n) + v(n+1/2) dt
//! v*       = v(n) + a(n) dt            (predicted v(n+1), for the dashpots)
//! a(n+1)   = F(x(n+1), v*) / m + g
//! v(n+1)   = v(n+1/2) + a(n+1) dt/2
//! ```
//!
//! The dashpot forces depend on the velocity, so they are evaluated with the
//! second-order prediction `v*` (the half-step velocity would make the
//! scheme first order). The tangential elongation advances by the trapezoid
//! rule on the contact-point velocity, `xi += dt (v_t(n) + v_t(n+1)) / 2`.
//!
//! Edge correction: the dashpot force jumps from zero to `-gamma v_n` when
//! the overlap appears (and back at the end), at a time inside the step. The
//! trapezoid rule of the Verlet kicks then misses an impulse of order
//! `gamma v dt`, a first-order error in `eps`. The step in which a contact
//! starts therefore closes with its edge force weighted by `2 tau / dt`
//! (`tau`: time since the onset, `delta / (-v_n)`), and the step in which it
//! ends closes with the previous edge force weighted by `2 s / dt - 1` (`s`:
//! the part of the step still in contact). Both make that step's impulse
//! exact to `O(dt^2)`, which restores second order for impacts
//! (docs/dem.md, "Integrator").
//!
//! Partners: other disks (reduced mass `m_i m_j / (m_i + m_j)`), flat walls
//! and wall disks (the immobile disks of rough walls), the last two of
//! infinite mass and inertia (`m_ij = m_i`, docs/model.md section 3) with the
//! wall's law; a wall disk has the geometry of a disk that never moves.
//!
//! The engine's rooms: this module holds the state (the per-disk records,
//! the candidate pairs and their contact histories, the walls) and its
//! construction and queries; `step` the integrator's step; `forces` the
//! evaluation of the contacts; `pairs` the Verlet list's rebuild and the
//! contacts ended by an exit, a removed wall or a separation; `codec` the
//! checkpoint's encoding of the state (docs/dem.md, "Checkpoints").

mod codec;
mod forces;
mod pairs;
mod step;

use crate::detect::{Detector, Layout, Other};
use crate::law::ContactLaw;
use crate::observer::{ContactForce, ContactSummary, Stats};
use crate::{DemError, DemParams, TangentialMapping, TangentialRescale};
use scene::{Material, Partner, Scene, Snapshot, Vec2};

/// One live contact's history.
#[derive(Debug, Clone, Copy, Default)]
struct Contact {
    t_start: f64,
    normal_start: Vec2,
    normal: Vec2,
    overlap: f64,
    max_overlap: f64,
    xi: f64,
    vt_prev: f64,
    /// Force on `i` at the last step (used by that step's opening kick), N.
    f_prev: Vec2,
    /// Edge force components (normal, tangential) at the last step, N.
    edge_prev: (f64, f64),
    /// The last step's closing kick (force on `i`, its tangential part),
    /// whose work is added once the velocities after it are known.
    close_prev: (Vec2, f64),
    /// Normal and tangential force at the last step, N.
    fnt_prev: (f64, f64),
    /// Stick margin at the last step (see [`crate::law::LawForce`]), N.
    margin_prev: f64,
    impulse: Vec2,
    /// Work of the contact force on the relative motion, J.
    work: f64,
    steps: u64,
}

/// A candidate pair of the Verlet list. Its contact history, if the two
/// touch (`live`), is the entry of the same index in `Soft::hist`: the
/// force loop reads the short pairs of every candidate and the long
/// histories of the live ones only.
#[derive(Debug, Clone, Copy)]
struct Pair {
    i: u32,
    live: bool,
    partner: Other,
    m_ij: f64,
}

#[derive(Debug, Clone, Copy)]
struct WallGeom {
    point: Vec2,
    normal: Vec2,
    present: bool,
}

/// An immobile disk of a rough wall: a partner of infinite mass and
/// inertia with its wall's law, present while its wall is.
#[derive(Debug, Clone, Copy)]
struct WallDiskGeom {
    pos: Vec2,
    radius: f64,
    wall: usize,
    present: bool,
}

/// What the force loop reads of a disk: its centre, the predicted velocity
/// and spin the dashpots see (`v*`, see the integrator above), its radius.
#[derive(Debug, Clone, Copy, Default)]
struct Kin {
    pos: Vec2,
    vel_p: Vec2,
    spin_p: f64,
    radius: f64,
}

/// The force and torque sums on a disk: the opening ones (at the current
/// positions and `v*`) and the closing ones (with the edge corrections).
#[derive(Debug, Clone, Copy, Default)]
struct Acc {
    force: Vec2,
    torque: f64,
    force_c: Vec2,
    torque_c: f64,
}

/// The integrator's velocities of a disk: now, at the start of the step
/// (`old`), after its opening kick (`half`) and after the last step's
/// (`half_prev`), with the displacement since the last detection and the
/// inverse mass and inertia.
#[derive(Debug, Clone, Copy, Default)]
struct Body {
    vel: Vec2,
    spin: f64,
    vel_old: Vec2,
    spin_old: f64,
    vel_half: Vec2,
    spin_half: f64,
    vel_half_prev: Vec2,
    spin_half_prev: f64,
    disp: Vec2,
    inv_mass: f64,
    inv_inertia: f64,
}

/// The sums of a disk's velocities and spins across this step's two kicks
/// so far, the terms of their work (see [`kick_work`]): the last step's
/// closing kick, `v(n-1/2) + v(n)`, and this step's opening kick,
/// `v(n) + v(n+1/2)`. Computed once per disk and step.
#[derive(Debug, Clone, Copy, Default)]
struct KickSums {
    before: (Vec2, f64),
    opening: (Vec2, f64),
}

/// The partner as records name it: a wall disk is its wall.
fn report(wall_disks: &[WallDiskGeom], o: Other) -> Partner {
    match o {
        Other::Disk(j) => Partner::Disk(j),
        Other::Wall(w) => Partner::Wall(w),
        Other::WallDisk(k) => Partner::Wall(wall_disks[k].wall),
    }
}

pub(crate) struct Soft {
    kin: Vec<Kin>,
    acc: Vec<Acc>,
    body: Vec<Body>,
    sums: Vec<KickSums>,
    mass: Vec<f64>,
    alive: Vec<bool>,
    alive_ids: Vec<usize>,
    /// Contacts that ended this step, waiting for their last kick's work.
    finishing: Vec<(u32, Other, Contact, f64)>,
    pairs: Vec<Pair>,
    /// Contact histories, one per pair (meaningful where the pair is live).
    hist: Vec<Contact>,
    keys: Vec<(u32, Other)>,
    ended: Vec<ContactSummary>,
    pending: Vec<ContactSummary>,
    disk_law: ContactLaw,
    wall_laws: Vec<ContactLaw>,
    /// The materials the laws were built from (saved in checkpoints).
    disk_material: Material,
    wall_materials: Vec<Material>,
    walls: Vec<WallGeom>,
    wall_disks: Vec<WallDiskGeom>,
    wall_names: Vec<String>,
    gravity: Vec2,
    periodic: [bool; 2],
    min: Vec2,
    size: Vec2,
    outflow: Option<f64>,
    detector: Detector,
    skin: f64,
    dt: f64,
    t_c: f64,
    time: f64,
    edge: bool,
    clip: bool,
    rescale: TangentialRescale,
    mapping: TangentialMapping,
    stats: Stats,
}

fn laws(
    disk: &Material,
    walls: &[Material],
    names: &[String],
    t_c: f64,
    clip: bool,
    rescale: TangentialRescale,
    mapping: TangentialMapping,
) -> Result<(ContactLaw, Vec<ContactLaw>), DemError> {
    let d = ContactLaw::new(disk, t_c, clip, rescale, mapping, &|| {
        "disk-disk material".into()
    })?;
    let w = walls
        .iter()
        .zip(names)
        .map(|(m, name)| {
            ContactLaw::new(m, t_c, clip, rescale, mapping, &|| format!("wall '{name}'"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((d, w))
}

impl Soft {
    pub(crate) fn new(scene: &Scene, params: &DemParams) -> Result<Self, DemError> {
        let wall_names: Vec<String> = scene.walls.iter().map(|w| w.name.clone()).collect();
        let wall_mats: Vec<Material> = scene.walls.iter().map(|w| w.material).collect();
        let (disk_law, wall_laws) = laws(
            &scene.material,
            &wall_mats,
            &wall_names,
            params.t_c,
            params.clip_attractive,
            params.tangential_rescale,
            params.tangential_mapping,
        )?;
        let n = scene.disks.len();
        let min_radius = scene
            .disks
            .iter()
            .map(|d| d.radius())
            .fold(f64::INFINITY, f64::min);
        let skin = if n == 0 {
            0.0
        } else {
            params.skin_fraction * min_radius
        };
        let pos: Vec<Vec2> = scene.disks.iter().map(|d| d.pos).collect();
        let radius: Vec<f64> = scene.disks.iter().map(|d| d.radius()).collect();
        let walls: Vec<WallGeom> = scene
            .walls
            .iter()
            .map(|w| WallGeom {
                point: w.point(),
                normal: w.normal(),
                present: true,
            })
            .collect();
        let wall_disks: Vec<WallDiskGeom> = scene
            .wall_disks
            .iter()
            .map(|w| WallDiskGeom {
                pos: w.pos,
                radius: w.radius(),
                wall: w.wall,
                present: true,
            })
            .collect();
        let periodic = [scene.periodic.x, scene.periodic.y];
        let detector = detector(
            &pos,
            &radius,
            &walls,
            &wall_disks,
            (scene.domain.min, scene.domain.size(), periodic),
            skin,
        );
        let mut s = Self {
            kin: scene
                .disks
                .iter()
                .map(|d| Kin {
                    pos: d.pos,
                    radius: d.radius(),
                    ..Kin::default()
                })
                .collect(),
            acc: vec![Acc::default(); n],
            body: scene
                .disks
                .iter()
                .map(|d| Body {
                    vel: d.vel,
                    spin: d.spin,
                    inv_mass: 1.0 / d.mass,
                    inv_inertia: 1.0 / d.inertia(),
                    ..Body::default()
                })
                .collect(),
            sums: vec![KickSums::default(); n],
            mass: scene.disks.iter().map(|d| d.mass).collect(),
            alive: vec![true; n],
            alive_ids: (0..n).collect(),
            finishing: Vec::new(),
            pairs: Vec::new(),
            hist: Vec::new(),
            keys: Vec::new(),
            ended: Vec::new(),
            pending: Vec::new(),
            disk_law,
            wall_laws,
            disk_material: scene.material,
            wall_materials: wall_mats,
            walls,
            wall_disks,
            wall_names,
            gravity: scene.gravity,
            periodic,
            min: scene.domain.min,
            size: scene.domain.size(),
            outflow: scene.outflow_y,
            detector,
            skin,
            dt: params.dt(),
            t_c: params.t_c,
            time: 0.0,
            edge: params.edge_correction,
            clip: params.clip_attractive,
            rescale: params.tangential_rescale,
            mapping: params.tangential_mapping,
            stats: Stats::default(),
        };
        s.redetect();
        s.forces::<true>();
        Ok(s)
    }

    pub(crate) fn time(&self) -> f64 {
        self.time
    }

    pub(crate) fn dt(&self) -> f64 {
        self.dt
    }

    pub(crate) fn stats(&self) -> Stats {
        Stats {
            detections: self.detector.runs,
            broad_phase_pairs: self.detector.broad_pairs,
            ..self.stats
        }
    }

    /// Wraps `p` into the periodic cell.
    fn wrap(&self, mut p: Vec2) -> Vec2 {
        for axis in 0..2 {
            if self.periodic[axis] {
                let rel = (p[axis] - self.min[axis]).rem_euclid(self.size[axis]);
                p[axis] = self.min[axis] + rel;
            }
        }
        p
    }

    pub(crate) fn snapshot(&self) -> Snapshot {
        let mut s = Snapshot {
            time: self.time,
            ..Default::default()
        };
        for &k in &self.alive_ids {
            s.id.push(k);
            s.pos.push(self.wrap(self.kin[k].pos));
            s.vel.push(self.body[k].vel);
            s.spin.push(self.body[k].spin);
            s.radius.push(self.kin[k].radius);
            s.mass.push(self.mass[k]);
        }
        s
    }

    pub(crate) fn contacts(&self) -> impl Iterator<Item = ContactForce> + '_ {
        self.pairs
            .iter()
            .zip(&self.hist)
            .filter(|(p, _)| p.live)
            .map(move |(p, c)| {
                let i = p.i as usize;
                let ri = self.kin[i].radius;
                // Disks: from the partner's centre; walls and wall disks: from
                // the contact point on the wall's line or the wall disk's rim.
                let reach = match p.partner {
                    Other::Disk(j) => ri + self.kin[j].radius - c.overlap,
                    Other::Wall(_) | Other::WallDisk(_) => ri - c.overlap,
                };
                ContactForce {
                    i,
                    partner: report(&self.wall_disks, p.partner),
                    normal: c.normal,
                    overlap: c.overlap,
                    force: c.f_prev,
                    branch: c.normal * reach,
                    pos: self.wrap(self.kin[i].pos),
                }
            })
    }

    /// Velocities and spins of the live disks scaled about their
    /// mass-weighted mean velocity `u`, `v -> u + f (v - u)`, `w -> f w`,
    /// between two steps; returns `u`. The step's state is the positions,
    /// the full-step velocities and the forces of the last step (velocity
    /// Verlet), so scaling `vel` and `spin` is the whole change; the
    /// previous-step copies only serve the dissipated-energy bookkeeping of
    /// contacts that end at the next step.
    pub(crate) fn scale_fluctuations(&mut self, f: f64) -> Vec2 {
        let (mut m, mut p) = (0.0, Vec2::ZERO);
        for &k in &self.alive_ids {
            m += self.mass[k];
            p += self.mass[k] * self.body[k].vel;
        }
        let u = if m > 0.0 { p / m } else { Vec2::ZERO };
        for &k in &self.alive_ids {
            let b = &mut self.body[k];
            b.vel = u + f * (b.vel - u);
            b.spin *= f;
        }
        u
    }

    pub(crate) fn set_materials(
        &mut self,
        disk: Material,
        walls: &[Material],
    ) -> Result<(), DemError> {
        if walls.len() != self.walls.len() {
            return Err(DemError::WallCount {
                found: walls.len(),
                expected: self.walls.len(),
            });
        }
        let (d, w) = laws(
            &disk,
            walls,
            &self.wall_names,
            self.t_c,
            self.clip,
            self.rescale,
            self.mapping,
        )?;
        self.disk_law = d;
        self.wall_laws = w;
        self.disk_material = disk;
        self.wall_materials = walls.to_vec();
        Ok(())
    }

    /// Energy in the live contacts' normal and tangential springs, J.
    pub(crate) fn spring_energy(&self) -> f64 {
        self.pairs
            .iter()
            .zip(&self.hist)
            .filter(|(p, _)| p.live)
            .map(|(p, c)| {
                let law = match p.partner {
                    Other::Disk(_) => &self.disk_law,
                    Other::Wall(w) => &self.wall_laws[w],
                    Other::WallDisk(k) => &self.wall_laws[self.wall_disks[k].wall],
                };
                0.5 * p.m_ij * (law.kn * c.overlap * c.overlap + law.kt * c.xi * c.xi)
            })
            .sum()
    }

    pub(crate) fn wall_disk_positions(&self) -> Vec<Vec2> {
        self.wall_disks.iter().map(|w| w.pos).collect()
    }

    /// Normal stiffness `k_n` of disk `i` against wall `w`, N/m.
    pub(crate) fn wall_stiffness(&self, i: usize, w: usize) -> Option<f64> {
        Some(self.wall_laws.get(w)?.k_n(*self.mass.get(i)?))
    }
}

fn summary(i: usize, partner: Partner, c: &Contact, t_end: f64) -> ContactSummary {
    ContactSummary {
        i,
        partner,
        t_start: c.t_start,
        t_end,
        normal_start: c.normal_start,
        impulse: c.impulse,
        energy_lost: -c.work,
        max_overlap: c.max_overlap,
        steps: c.steps,
    }
}

/// The rapier detection world for disks at `pos` and the walls and wall
/// disks still present (removed ones get a collider that is taken out at
/// once, so the indices stay those of the scene). `cell`: the domain's
/// corner, size and periodic directions.
fn detector(
    pos: &[Vec2],
    radius: &[f64],
    walls: &[WallGeom],
    wall_disks: &[WallDiskGeom],
    (min, size, periodic): (Vec2, Vec2, [bool; 2]),
    skin: f64,
) -> Detector {
    let lines: Vec<(Vec2, Vec2)> = walls.iter().map(|w| (w.point, w.normal)).collect();
    let rims: Vec<(Vec2, f64)> = wall_disks.iter().map(|w| (w.pos, w.radius)).collect();
    let mut d = Detector::new(
        &Layout {
            pos,
            radius,
            walls: &lines,
            wall_disks: &rims,
            min,
            size,
            periodic,
        },
        skin,
    );
    for (k, w) in walls.iter().enumerate() {
        if !w.present {
            d.remove_wall(k);
        }
    }
    for (k, w) in wall_disks.iter().enumerate() {
        if !w.present {
            d.remove_wall_disk(k);
        }
    }
    d
}
