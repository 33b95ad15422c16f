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

use crate::checkpoint::{invalid, Reader, Writer};
use crate::detect::{key, Detector, Layout, Other};
use crate::law::ContactLaw;
use crate::observer::{ContactForce, ContactSummary, Observer, Stats};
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

/// Minimum-image separation in a cell of size `size`, periodic along the
/// directions of `periodic`.
#[inline(always)]
fn min_image(mut d: Vec2, periodic: [bool; 2], size: Vec2) -> Vec2 {
    if periodic[0] {
        d.x -= size.x * (d.x / size.x).round();
    }
    if periodic[1] {
        d.y -= size.y * (d.y / size.y).round();
    }
    d
}

/// The kinetic energy a kick by force `f` (tangential part `ft`, torque
/// `-a f_t` on either disk) for `dt/2` gave the pair: `P . (v_a + v_b) / 2`,
/// exact for a kick. `si`: disk `i`'s velocity and spin summed over the
/// kick, `ri` its radius; `other`: the same of the partner disk (none for a
/// wall or a wall disk).
#[inline(always)]
fn kick_work(
    half: f64,
    (f, ft): (Vec2, f64),
    (ri, si): (f64, (Vec2, f64)),
    other: Option<(f64, (Vec2, f64))>,
) -> f64 {
    let mut p = f.dot(si.0) - ri * ft * si.1;
    if let Some((rj, sj)) = other {
        p += -f.dot(sj.0) - rj * ft * sj.1;
    }
    0.5 * p * half
}

/// The work of a contact's last closing kick, whose velocities after it are
/// those of `body` now (from `v(n-1/2)` to `v(n)`: between steps, or once
/// a step's closing kick is done).
fn closing_work(
    half: f64,
    body: &[Body],
    kin: &[Kin],
    i: usize,
    partner: Other,
    close: (Vec2, f64),
) -> f64 {
    let sum = |k: usize| {
        let b = &body[k];
        (kin[k].radius, (b.vel_half + b.vel, b.spin_half + b.spin))
    };
    let other = match partner {
        Other::Disk(j) => Some(sum(j)),
        Other::Wall(_) | Other::WallDisk(_) => None,
    };
    kick_work(half, close, sum(i), other)
}

/// The work of the kicks of a live contact so far: the last step's closing
/// kick (from `v(n-1/2)` to `v(n)`) and this step's opening one (`v(n)` to
/// `v(n+1/2)`).
#[inline(always)]
fn pending_work(
    half: f64,
    c: &Contact,
    ri: f64,
    si: &KickSums,
    other: Option<(f64, &KickSums)>,
) -> f64 {
    kick_work(
        half,
        c.close_prev,
        (ri, si.before),
        other.map(|(r, s)| (r, s.before)),
    ) + kick_work(
        half,
        (c.f_prev, c.fnt_prev.1),
        (ri, si.opening),
        other.map(|(r, s)| (r, s.opening)),
    )
}

/// What the evaluation of one contact reads: the disks, the partners, the
/// laws and the step.
struct Frame<'a> {
    kin: &'a [Kin],
    body: &'a [Body],
    sums: &'a [KickSums],
    walls: &'a [WallGeom],
    wall_disks: &'a [WallDiskGeom],
    disk_law: &'a ContactLaw,
    wall_laws: &'a [ContactLaw],
    periodic: [bool; 2],
    size: Vec2,
    dt: f64,
    half: f64,
    time: f64,
    edge: bool,
}

impl Frame<'_> {
    /// The minimum image of separation `d`; `PERIODIC`: whether the cell
    /// is periodic in any direction (if not, `d` itself).
    #[inline(always)]
    fn separation<const PERIODIC: bool>(&self, d: Vec2) -> Vec2 {
        if PERIODIC {
            min_image(d, self.periodic, self.size)
        } else {
            d
        }
    }

    /// Velocity and spin of disk `k` as the dashpots see them: the
    /// predicted ones, or the initial ones at t = 0 (`INIT`).
    #[inline(always)]
    fn velocity<const INIT: bool>(&self, k: usize) -> (Vec2, f64) {
        if INIT {
            (self.body[k].vel, self.body[k].spin)
        } else {
            (self.kin[k].vel_p, self.kin[k].spin_p)
        }
    }

    /// Evaluates pair `p` with history `c`, which touches or did at the
    /// last step: its forces into `acc`; a contact that begins starts its
    /// history, one that ended goes to `finishing`.
    #[inline(never)]
    fn contact<const INIT: bool, const PERIODIC: bool>(
        &self,
        p: &mut Pair,
        c: &mut Contact,
        acc: &mut [Acc],
        finishing: &mut Vec<(u32, Other, Contact, f64)>,
        stats: &mut Stats,
    ) {
        let (kin, sums) = (self.kin, self.sums);
        let (dt, half, time, edge) = (self.dt, self.half, self.time, self.edge);
        let i = p.i as usize;
        let ki = &kin[i];
        let (vi, wi) = self.velocity::<INIT>(i);
        let ri = ki.radius;
        // Geometry: normal, overlap, partner velocity and spin term.
        let (n, delta, vj, rwj, law, j) = match p.partner {
            Other::Disk(j) => {
                let kj = &kin[j];
                let d = self.separation::<PERIODIC>(ki.pos - kj.pos);
                let s = ri + kj.radius;
                let dist = d.length_squared().sqrt();
                let (vj, wj) = self.velocity::<INIT>(j);
                (
                    d / dist,
                    s - dist,
                    vj,
                    kj.radius * wj,
                    self.disk_law,
                    Some(j),
                )
            }
            Other::Wall(w) => {
                let g = &self.walls[w];
                let dist = g.normal.dot(ki.pos - g.point);
                (
                    g.normal,
                    ri - dist,
                    Vec2::ZERO,
                    0.0,
                    &self.wall_laws[w],
                    None,
                )
            }
            Other::WallDisk(k) => {
                // A disk that never moves nor spins, with its wall's law.
                let g = &self.wall_disks[k];
                let d = self.separation::<PERIODIC>(ki.pos - g.pos);
                let s = ri + g.radius;
                let dist = d.length_squared().sqrt();
                (
                    d / dist,
                    s - dist,
                    Vec2::ZERO,
                    0.0,
                    &self.wall_laws[g.wall],
                    None,
                )
            }
        };
        let t = Vec2::new(-n.y, n.x);
        let vc = vi - vj - (ri * wi + rwj) * t;
        let vn = vc.dot(n);
        let vt = vc.dot(t);
        let other = j.map(|j| (kin[j].radius, &sums[j]));

        if delta > 0.0 {
            let (onset, tau, xi) = if p.live {
                (false, dt, c.xi + half * (c.vt_prev + vt))
            } else {
                let tau = if INIT {
                    0.0
                } else if vn < 0.0 {
                    (delta / -vn).min(dt)
                } else {
                    dt
                };
                stats.contacts_begun += 1;
                *c = Contact {
                    t_start: time - tau,
                    normal_start: n,
                    normal: n,
                    overlap: delta,
                    vt_prev: vt,
                    ..Contact::default()
                };
                p.live = true;
                (true, tau, vt * tau)
            };
            let f = law.force(p.m_ij, delta, vn, vt, xi);
            let force = f.f_n * n + f.f_t * t;
            let (fn_c, ft_c) = if !edge || INIT {
                (f.f_n, f.f_t)
            } else if onset {
                let wgt = 2.0 * tau / dt - 1.0;
                (f.f_n + wgt * f.edge_n, f.f_t + wgt * f.edge_t)
            } else if c.margin_prev >= 0.0 && f.margin < 0.0 {
                // Stick turned to slip a time `s` into the step. The
                // tangential force jumps there when the cap collapses
                // (F_n -> 0 at the end of a contact, large mu): close with
                // the impulse of the force held at its old value for `s`
                // and at its new one after.
                let s = dt * c.margin_prev / (c.margin_prev - f.margin);
                let (old, new) = (c.fnt_prev.1, f.f_t);
                (
                    f.f_n,
                    old * (2.0 * s / dt - 1.0) + 2.0 * new * (1.0 - s / dt),
                )
            } else {
                (f.f_n, f.f_t)
            };
            let force_c = fn_c * n + ft_c * t;
            let ai = &mut acc[i];
            ai.force += force;
            ai.torque -= ri * f.f_t;
            ai.force_c += force_c;
            ai.torque_c -= ri * ft_c;
            if let Some(j) = j {
                let rj = kin[j].radius;
                let aj = &mut acc[j];
                aj.force -= force;
                aj.torque -= rj * f.f_t;
                aj.force_c -= force_c;
                aj.torque_c -= rj * ft_c;
            }
            if !INIT {
                c.impulse += (c.f_prev + force_c) * half;
                c.work += pending_work(half, c, ri, &sums[i], other);
                c.close_prev = (force_c, ft_c);
                c.steps += 1;
            }
            c.f_prev = force;
            c.edge_prev = (f.edge_n, f.edge_t);
            c.fnt_prev = (f.f_n, f.f_t);
            c.margin_prev = f.margin;
            c.vt_prev = vt;
            c.xi = f.xi;
            c.normal = n;
            c.overlap = delta;
            c.max_overlap = c.max_overlap.max(delta);
        } else if p.live {
            p.live = false;
            let mut c = *c;
            // The overlap closed during this step, `tau_out` ago.
            let tau_out = if vn > 0.0 { (-delta / vn).min(dt) } else { 0.0 };
            let wgt = if edge {
                2.0 * (dt - tau_out) / dt - 1.0
            } else {
                0.0
            };
            let tp = Vec2::new(-c.normal.y, c.normal.x);
            // The normal force's jump is its edge (dashpot) value; the
            // tangential force is released whole (its spring need not be
            // relaxed when the overlap closes).
            let (en, et) = (c.edge_prev.0, c.fnt_prev.1);
            let force_c = wgt * (en * c.normal + et * tp);
            let ai = &mut acc[i];
            ai.force_c += force_c;
            ai.torque_c -= ri * wgt * et;
            if let Some(j) = j {
                let aj = &mut acc[j];
                aj.force_c -= force_c;
                aj.torque_c -= kin[j].radius * wgt * et;
            }
            c.impulse += (c.f_prev + force_c) * half;
            c.work += pending_work(half, &c, ri, &sums[i], other);
            c.close_prev = (force_c, wgt * et);
            finishing.push((p.i, p.partner, c, time - tau_out));
        }
    }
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

    /// Runs rapier's detection at the current positions and rebuilds the
    /// Verlet list, carrying every live contact's history over.
    fn redetect(&mut self) {
        for &k in &self.alive_ids {
            let p = self.wrap(self.kin[k].pos);
            self.kin[k].pos = p;
            self.body[k].disp = Vec2::ZERO;
        }
        let pos: Vec<Vec2> = self.kin.iter().map(|k| k.pos).collect();
        let mut keys = std::mem::take(&mut self.keys);
        self.detector.detect(&pos, &mut keys);
        let old_pairs = std::mem::take(&mut self.pairs);
        let old_hist = std::mem::take(&mut self.hist);
        let mut pairs = Vec::with_capacity(keys.len() + 8);
        let mut hist = Vec::with_capacity(keys.len() + 8);
        let mut o = old_pairs.iter().zip(&old_hist).peekable();
        for &(i, partner) in &keys {
            let k = key(i, partner);
            let mut contact = None;
            while let Some(&(p, c)) = o.peek() {
                let pk = key(p.i, p.partner);
                if pk < k {
                    // A live contact the detection no longer reports (only
                    // possible with a zero skin): keep it so its end is seen.
                    if p.live {
                        pairs.push(*p);
                        hist.push(*c);
                    }
                    o.next();
                } else {
                    if pk == k {
                        contact = p.live.then_some(*c);
                        o.next();
                    }
                    break;
                }
            }
            let present = match partner {
                Other::Disk(_) => true,
                Other::Wall(w) => self.walls[w].present,
                Other::WallDisk(k) => self.wall_disks[k].present,
            };
            if !present {
                continue;
            }
            let iu = i as usize;
            // Walls and wall disks: a partner of infinite mass, m_ij = m_i.
            let m_ij = match partner {
                Other::Disk(j) => self.mass[iu] * self.mass[j] / (self.mass[iu] + self.mass[j]),
                Other::Wall(_) | Other::WallDisk(_) => self.mass[iu],
            };
            pairs.push(Pair {
                i,
                live: contact.is_some(),
                partner,
                m_ij,
            });
            hist.push(contact.unwrap_or_default());
        }
        for (p, c) in o {
            if p.live {
                pairs.push(*p);
                hist.push(*c);
            }
        }
        // The merge of two lists in key order is in key order.
        debug_assert!(pairs
            .windows(2)
            .all(|w| key(w[0].i, w[0].partner) < key(w[1].i, w[1].partner)));
        self.pairs = pairs;
        self.hist = hist;
        self.keys = keys;
    }

    /// Evaluates every contact at the current positions: opening forces into
    /// `force`/`torque`, closing forces (with the edge corrections) into
    /// `force_c`/`torque_c`, and the contacts that ended into `finishing`.
    /// `INIT`: the state at t = 0, no step to close (the velocities are the
    /// initial ones, not predicted).
    fn forces<const INIT: bool>(&mut self) {
        if self.periodic[0] || self.periodic[1] {
            self.forces_in::<INIT, true>();
        } else {
            self.forces_in::<INIT, false>();
        }
    }

    /// [`Soft::forces`] in a cell periodic in some direction or in none
    /// (`PERIODIC`).
    fn forces_in<const INIT: bool, const PERIODIC: bool>(&mut self) {
        for &k in &self.alive_ids {
            self.acc[k] = Acc::default();
        }
        let Self {
            kin,
            acc,
            body,
            sums,
            pairs,
            hist,
            walls,
            wall_disks,
            disk_law,
            wall_laws,
            finishing,
            stats,
            ..
        } = self;
        let frame = Frame {
            kin,
            body,
            sums,
            walls,
            wall_disks,
            disk_law,
            wall_laws,
            periodic: self.periodic,
            size: self.size,
            dt: self.dt,
            half: 0.5 * self.dt,
            time: self.time,
            edge: self.edge,
        };
        let hist = &mut hist[..pairs.len()];
        for (idx, p) in pairs.iter_mut().enumerate() {
            // Most candidates do not touch: tell them apart with the
            // positions alone (the comparisons of the full evaluation, so
            // that it takes every pair this one lets through).
            if !p.live {
                let ki = &kin[p.i as usize];
                let apart = match p.partner {
                    Other::Disk(j) => {
                        let kj = &kin[j];
                        let d = frame.separation::<PERIODIC>(ki.pos - kj.pos);
                        let s = ki.radius + kj.radius;
                        d.length_squared() >= s * s
                    }
                    Other::Wall(w) => {
                        let g = &walls[w];
                        g.normal.dot(ki.pos - g.point) >= ki.radius
                    }
                    Other::WallDisk(k) => {
                        let g = &wall_disks[k];
                        let d = frame.separation::<PERIODIC>(ki.pos - g.pos);
                        let s = ki.radius + g.radius;
                        d.length_squared() >= s * s
                    }
                };
                if apart {
                    continue;
                }
            }
            frame.contact::<INIT, PERIODIC>(p, &mut hist[idx], acc, finishing, stats);
        }
    }

    /// Adds the work of their last closing kick to the contacts that ended
    /// this step, now that the velocities after it are known, and reports
    /// them.
    fn finish_ended(&mut self) {
        let half = 0.5 * self.dt;
        for (i, partner, mut c, t_end) in self.finishing.drain(..) {
            let iu = i as usize;
            c.work += closing_work(half, &self.body, &self.kin, iu, partner, c.close_prev);
            let partner = report(&self.wall_disks, partner);
            self.ended.push(summary(iu, partner, &c, t_end));
        }
    }

    /// Removes disk `k` (fell through the outflow) and ends its contacts.
    /// Called within a step, after the opening kick.
    fn exit(&mut self, k: usize) {
        self.alive[k] = false;
        self.detector.remove_disk(k);
        let time = self.time;
        let half = 0.5 * self.dt;
        let (kin, sums, wall_disks) = (&self.kin, &self.sums, &self.wall_disks);
        let ended = &mut self.ended;
        let mut kept = 0;
        for idx in 0..self.pairs.len() {
            let p = self.pairs[idx];
            let involved = p.i as usize == k || p.partner == Other::Disk(k);
            if involved {
                if p.live {
                    let i = p.i as usize;
                    let mut c = self.hist[idx];
                    let other = match p.partner {
                        Other::Disk(j) => Some((kin[j].radius, &sums[j])),
                        Other::Wall(_) | Other::WallDisk(_) => None,
                    };
                    c.work += pending_work(half, &c, kin[i].radius, &sums[i], other);
                    ended.push(summary(i, report(wall_disks, p.partner), &c, time));
                }
            } else {
                self.pairs[kept] = p;
                self.hist[kept] = self.hist[idx];
                kept += 1;
            }
        }
        self.pairs.truncate(kept);
        self.hist.truncate(kept);
        self.alive_ids.retain(|&d| d != k);
        self.stats.exits += 1;
    }

    /// The step's opening kick and drift of every live disk (the first
    /// three lines of the integrator above), with the sums of velocities of
    /// its kicks so far; returns the largest squared displacement since the
    /// last detection.
    fn open(&mut self, g: Vec2, half: f64, dt: f64) -> f64 {
        let n = self.kin.len();
        let (kin, body, acc) = (&mut self.kin[..n], &mut self.body[..n], &self.acc[..n]);
        let (sums, alive) = (&mut self.sums[..n], &self.alive[..n]);
        let mut max_disp2: f64 = 0.0;
        for k in 0..n {
            let b = &mut body[k];
            if !alive[k] {
                // A gone disk's half-step copies trade places at every
                // step, as when they were whole arrays swapped (the
                // checkpoint holds both).
                std::mem::swap(&mut b.vel_half, &mut b.vel_half_prev);
                std::mem::swap(&mut b.spin_half, &mut b.spin_half_prev);
                continue;
            }
            let (kin, acc) = (&mut kin[k], &acc[k]);
            let a = acc.force * b.inv_mass + g;
            let alpha = acc.torque * b.inv_inertia;
            let v = b.vel;
            let w = b.spin;
            b.vel_half_prev = b.vel_half;
            b.spin_half_prev = b.spin_half;
            b.vel_old = v;
            b.spin_old = w;
            let vh = v + a * half;
            b.vel_half = vh;
            kin.vel_p = v + a * dt;
            b.vel = vh;
            kin.pos += vh * dt;
            let dk = b.disp + vh * dt;
            b.disp = dk;
            max_disp2 = max_disp2.max(dk.length_squared());
            kin.spin_p = w + alpha * dt;
            let wh = w + alpha * half;
            b.spin = wh;
            b.spin_half = wh;
            sums[k] = KickSums {
                before: (b.vel_half_prev + v, b.spin_half_prev + w),
                opening: (v + vh, w + wh),
            };
        }
        max_disp2
    }

    /// The step's closing kick of every live disk (the integrator's last
    /// line); returns the first disk whose state is no longer finite.
    fn close(&mut self, g: Vec2, half: f64) -> Option<usize> {
        let n = self.kin.len();
        let (kin, body, acc) = (&self.kin[..n], &mut self.body[..n], &self.acc[..n]);
        let alive = &self.alive[..n];
        let mut bad = None;
        for k in 0..n {
            if !alive[k] {
                continue;
            }
            let (b, acc) = (&mut body[k], &acc[k]);
            let v = b.vel + (acc.force_c * b.inv_mass + g) * half;
            b.vel = v;
            let w = b.spin + acc.torque_c * b.inv_inertia * half;
            b.spin = w;
            if bad.is_none() && !(v.is_finite() && w.is_finite() && kin[k].pos.is_finite()) {
                bad = Some(k);
            }
        }
        bad
    }

    pub(crate) fn step(&mut self, obs: &mut impl Observer) -> Result<(), DemError> {
        for s in self.pending.drain(..) {
            obs.on_collision(&s.record());
            obs.on_contact(&s);
        }
        let dt = self.dt;
        let half = 0.5 * dt;
        let g = self.gravity;
        let max_disp2 = self.open(g, half, dt);
        self.stats.steps += 1;
        self.time = self.stats.steps as f64 * dt;

        let mut exits = Vec::new();
        if let Some(y) = self.outflow {
            exits.extend(
                self.alive_ids
                    .iter()
                    .copied()
                    .filter(|&k| self.kin[k].pos.y < y),
            );
            for &k in &exits {
                self.exit(k);
            }
        }

        if max_disp2 > 0.25 * self.skin * self.skin || self.skin == 0.0 {
            self.redetect();
        }
        self.forces::<false>();

        let bad = self.close(g, half);
        self.finish_ended();
        self.stats.contacts_ended += self.ended.len() as u64;
        for s in self.ended.drain(..) {
            obs.on_collision(&s.record());
            obs.on_contact(&s);
        }
        for k in exits {
            obs.on_exit(k, self.time);
        }
        match bad {
            Some(disk) => Err(DemError::NonFinite {
                disk,
                time: self.time,
            }),
            None => Ok(()),
        }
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

    pub(crate) fn remove_wall(&mut self, w: usize) -> Result<(), DemError> {
        if w >= self.walls.len() || !self.walls[w].present {
            return Err(DemError::NoSuchWall {
                index: w,
                count: self.walls.len(),
            });
        }
        self.walls[w].present = false;
        self.detector.remove_wall(w);
        for (k, g) in self.wall_disks.iter_mut().enumerate() {
            if g.wall == w {
                g.present = false;
                self.detector.remove_wall_disk(k);
            }
        }
        let time = self.time;
        let half = 0.5 * self.dt;
        let mut ended = 0u64;
        let mut kept = 0;
        for idx in 0..self.pairs.len() {
            let p = self.pairs[idx];
            let of_wall = match p.partner {
                Other::Disk(_) => false,
                Other::Wall(v) => v == w,
                Other::WallDisk(k) => self.wall_disks[k].wall == w,
            };
            if !of_wall {
                self.pairs[kept] = p;
                self.hist[kept] = self.hist[idx];
                kept += 1;
                continue;
            }
            if p.live {
                let i = p.i as usize;
                let mut c = self.hist[idx];
                // Take the wall's force out of the pending opening kick.
                let a = &mut self.acc[i];
                a.force -= c.f_prev;
                let t = Vec2::new(-c.normal.y, c.normal.x);
                a.torque += self.kin[i].radius * c.f_prev.dot(t);
                // Called between steps: the last closing kick took the
                // velocities from v(n-1/2) to v(n).
                c.work += closing_work(half, &self.body, &self.kin, i, p.partner, c.close_prev);
                let partner = report(&self.wall_disks, p.partner);
                self.pending.push(summary(i, partner, &c, time));
                ended += 1;
            }
        }
        self.pairs.truncate(kept);
        self.hist.truncate(kept);
        self.stats.contacts_ended += ended;
        Ok(())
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

fn put_other(w: &mut Writer, o: Other) {
    let (tag, k) = match o {
        Other::Disk(j) => (0, j),
        Other::Wall(v) => (1, v),
        Other::WallDisk(k) => (2, k),
    };
    w.u8(tag);
    w.usize(k);
}

/// Reads a pair's partner; `counts`: disks, walls, wall disks.
fn get_other(r: &mut Reader, i: usize, counts: [usize; 3]) -> Result<Other, DemError> {
    match r.u8("a pair's partner kind")? {
        0 => {
            let j = r.index(counts[0], "a pair's partner disk")?;
            if j <= i {
                return Err(invalid(
                    format!("a pair ({i}, {j}) is not ordered"),
                    "pairs (i, j) of two disks with i < j",
                ));
            }
            Ok(Other::Disk(j))
        }
        1 => Ok(Other::Wall(r.index(counts[1], "a pair's partner wall")?)),
        2 => Ok(Other::WallDisk(
            r.index(counts[2], "a pair's partner wall disk")?,
        )),
        b => Err(invalid(
            format!("a pair's partner kind is {b}"),
            "0 (a disk), 1 (a wall) or 2 (a wall disk)",
        )),
    }
}

fn put_partner(w: &mut Writer, p: Partner) {
    match p {
        Partner::Disk(j) => {
            w.u8(0);
            w.usize(j);
        }
        Partner::Wall(k) => {
            w.u8(1);
            w.usize(k);
        }
    }
}

fn get_partner(r: &mut Reader, i: usize, disks: usize, walls: usize) -> Result<Partner, DemError> {
    match r.u8("a partner's kind")? {
        0 => {
            let j = r.index(disks, "a partner disk")?;
            if j == i {
                return Err(invalid(
                    format!("disk {i} is paired with itself"),
                    "a pair of two different disks",
                ));
            }
            Ok(Partner::Disk(j))
        }
        1 => Ok(Partner::Wall(r.index(walls, "a partner wall")?)),
        b => Err(invalid(
            format!("a partner's kind is {b}"),
            "0 (a disk) or 1 (a wall)",
        )),
    }
}

fn put_material(w: &mut Writer, m: &Material) {
    w.f64(m.eps);
    w.f64(m.mu);
    w.f64(m.beta0);
}

fn get_material(r: &mut Reader) -> Result<Material, DemError> {
    Ok(Material {
        eps: r.f64("a material's eps")?,
        mu: r.f64("a material's mu")?,
        beta0: r.f64("a material's beta0")?,
    })
}

fn put_summary(w: &mut Writer, s: &ContactSummary) {
    w.usize(s.i);
    put_partner(w, s.partner);
    w.f64(s.t_start);
    w.f64(s.t_end);
    w.vec2(s.normal_start);
    w.vec2(s.impulse);
    w.f64(s.energy_lost);
    w.f64(s.max_overlap);
    w.u64(s.steps);
}

fn get_summary(r: &mut Reader, disks: usize, walls: usize) -> Result<ContactSummary, DemError> {
    let i = r.index(disks, "a reported contact's disk")?;
    Ok(ContactSummary {
        i,
        partner: get_partner(r, i, disks, walls)?,
        t_start: r.f64("a contact's start")?,
        t_end: r.f64("a contact's end")?,
        normal_start: r.vec2("a contact's normal")?,
        impulse: r.vec2("a contact's impulse")?,
        energy_lost: r.f64("a contact's energy")?,
        max_overlap: r.f64("a contact's overlap")?,
        steps: r.u64("a contact's steps")?,
    })
}

fn put_contact(w: &mut Writer, c: &Contact) {
    w.f64(c.t_start);
    w.vec2(c.normal_start);
    w.vec2(c.normal);
    w.f64(c.overlap);
    w.f64(c.max_overlap);
    w.f64(c.xi);
    w.f64(c.vt_prev);
    w.vec2(c.f_prev);
    w.f64(c.edge_prev.0);
    w.f64(c.edge_prev.1);
    w.vec2(c.close_prev.0);
    w.f64(c.close_prev.1);
    w.f64(c.fnt_prev.0);
    w.f64(c.fnt_prev.1);
    w.f64(c.margin_prev);
    w.vec2(c.impulse);
    w.f64(c.work);
    w.u64(c.steps);
}

fn get_contact(r: &mut Reader) -> Result<Contact, DemError> {
    let what = "a contact's history";
    Ok(Contact {
        t_start: r.f64(what)?,
        normal_start: r.vec2(what)?,
        normal: r.vec2(what)?,
        overlap: r.f64(what)?,
        max_overlap: r.f64(what)?,
        xi: r.f64(what)?,
        vt_prev: r.f64(what)?,
        f_prev: r.vec2(what)?,
        edge_prev: (r.f64(what)?, r.f64(what)?),
        close_prev: (r.vec2(what)?, r.f64(what)?),
        fnt_prev: (r.f64(what)?, r.f64(what)?),
        margin_prev: r.f64(what)?,
        impulse: r.vec2(what)?,
        work: r.f64(what)?,
        steps: r.u64(what)?,
    })
}

fn positive(v: &[f64], what: &str) -> Result<(), DemError> {
    match v.iter().position(|x| !(x.is_finite() && *x > 0.0)) {
        Some(k) => Err(invalid(
            format!("{what} of disk {k} is {}", v[k]),
            "finite and positive",
        )),
        None => Ok(()),
    }
}

impl Soft {
    /// Writes the whole state (see [`crate::checkpoint`]). Called between
    /// steps, when no contact is waiting for its last kick.
    pub(crate) fn save(&self, w: &mut Writer) {
        debug_assert!(self.finishing.is_empty() && self.ended.is_empty());
        let n = self.kin.len();
        let (kin, body, acc) = (&self.kin, &self.body, &self.acc);
        // Per-disk quantities, one array after the other.
        let f64s = |w: &mut Writer, f: &dyn Fn(usize) -> f64| {
            w.usize(n);
            (0..n).for_each(|k| w.f64(f(k)));
        };
        let vec2s = |w: &mut Writer, f: &dyn Fn(usize) -> Vec2| {
            w.usize(n);
            (0..n).for_each(|k| w.vec2(f(k)));
        };
        w.usize(n);
        f64s(w, &|k| kin[k].radius);
        w.f64s(&self.mass);
        f64s(w, &|k| body[k].inv_mass);
        f64s(w, &|k| body[k].inv_inertia);
        w.usize(n);
        for &a in &self.alive {
            w.bool(a);
        }
        vec2s(w, &|k| kin[k].pos);
        vec2s(w, &|k| body[k].vel);
        f64s(w, &|k| body[k].spin);
        vec2s(w, &|k| acc[k].force);
        f64s(w, &|k| acc[k].torque);
        vec2s(w, &|k| acc[k].force_c);
        f64s(w, &|k| acc[k].torque_c);
        vec2s(w, &|k| kin[k].vel_p);
        f64s(w, &|k| kin[k].spin_p);
        vec2s(w, &|k| body[k].vel_old);
        f64s(w, &|k| body[k].spin_old);
        vec2s(w, &|k| body[k].vel_half);
        f64s(w, &|k| body[k].spin_half);
        vec2s(w, &|k| body[k].vel_half_prev);
        f64s(w, &|k| body[k].spin_half_prev);
        vec2s(w, &|k| body[k].disp);
        w.usize(self.walls.len());
        for (k, g) in self.walls.iter().enumerate() {
            w.str(&self.wall_names[k]);
            w.vec2(g.point);
            w.vec2(g.normal);
            w.bool(g.present);
            put_material(w, &self.wall_materials[k]);
        }
        w.usize(self.wall_disks.len());
        for g in &self.wall_disks {
            w.vec2(g.pos);
            w.f64(g.radius);
            w.usize(g.wall);
            w.bool(g.present);
        }
        put_material(w, &self.disk_material);
        w.vec2(self.gravity);
        w.bool(self.periodic[0]);
        w.bool(self.periodic[1]);
        w.vec2(self.min);
        w.vec2(self.size);
        w.bool(self.outflow.is_some());
        w.f64(self.outflow.unwrap_or(0.0));
        w.f64(self.skin);
        w.f64(self.dt);
        w.f64(self.time);
        let st = self.stats();
        for c in [
            st.steps,
            st.contacts_begun,
            st.contacts_ended,
            st.exits,
            st.detections,
            st.broad_phase_pairs,
        ] {
            w.u64(c);
        }
        w.usize(self.pairs.len());
        for (p, c) in self.pairs.iter().zip(&self.hist) {
            w.u32(p.i);
            put_other(w, p.partner);
            w.f64(p.m_ij);
            w.bool(p.live);
            if p.live {
                put_contact(w, c);
            }
        }
        w.usize(self.pending.len());
        for s in &self.pending {
            put_summary(w, s);
        }
    }

    /// Reads a state written by [`Soft::save`] with parameters `params`
    /// (already read and validated), checking every length and index.
    pub(crate) fn load(r: &mut Reader, params: &DemParams) -> Result<Self, DemError> {
        let n = r.len(8 * 4, "the disk count")?;
        let radius = r.f64s(n, "the radii")?;
        let mass = r.f64s(n, "the masses")?;
        let inv_mass = r.f64s(n, "the inverse masses")?;
        let inv_inertia = r.f64s(n, "the inverse moments of inertia")?;
        positive(&radius, "the radius")?;
        positive(&mass, "the mass")?;
        positive(&inv_mass, "the inverse mass")?;
        positive(&inv_inertia, "the inverse moment of inertia")?;
        r.len_eq(n, 1, "the alive flags")?;
        let alive = (0..n)
            .map(|_| r.bool("an alive flag"))
            .collect::<Result<Vec<_>, _>>()?;
        let pos = r.vec2s(n, "the positions")?;
        if let Some(k) = pos.iter().position(|p| !p.is_finite()) {
            return Err(invalid(
                format!("the position of disk {k} is {}", pos[k]),
                "finite positions",
            ));
        }
        let vel = r.vec2s(n, "the velocities")?;
        let spin = r.f64s(n, "the spins")?;
        let force = r.vec2s(n, "the forces")?;
        let torque = r.f64s(n, "the torques")?;
        let force_c = r.vec2s(n, "the closing forces")?;
        let torque_c = r.f64s(n, "the closing torques")?;
        let vel_p = r.vec2s(n, "the predicted velocities")?;
        let spin_p = r.f64s(n, "the predicted spins")?;
        let vel_old = r.vec2s(n, "the previous velocities")?;
        let spin_old = r.f64s(n, "the previous spins")?;
        let vel_half = r.vec2s(n, "the half-step velocities")?;
        let spin_half = r.f64s(n, "the half-step spins")?;
        let vel_half_prev = r.vec2s(n, "the previous half-step velocities")?;
        let spin_half_prev = r.f64s(n, "the previous half-step spins")?;
        let disp = r.vec2s(n, "the displacements since the last detection")?;
        let nw = r.len(8 + 16 + 16 + 1 + 24, "the wall count")?;
        let mut walls = Vec::with_capacity(nw);
        let mut wall_names = Vec::with_capacity(nw);
        let mut wall_materials = Vec::with_capacity(nw);
        for _ in 0..nw {
            wall_names.push(r.str("a wall's name")?);
            let point = r.vec2("a wall's point")?;
            let normal = r.vec2("a wall's normal")?;
            if !(point.is_finite() && normal.is_finite()) {
                return Err(invalid(
                    format!(
                        "wall '{}' has point {point}, normal {normal}",
                        wall_names[walls.len()]
                    ),
                    "a finite point and normal",
                ));
            }
            let present = r.bool("a wall's presence")?;
            walls.push(WallGeom {
                point,
                normal,
                present,
            });
            wall_materials.push(get_material(r)?);
        }
        let nwd = r.len(16 + 8 + 8 + 1, "the wall disk count")?;
        let mut wall_disks = Vec::with_capacity(nwd);
        for k in 0..nwd {
            let pos = r.vec2("a wall disk's centre")?;
            let radius = r.f64("a wall disk's radius")?;
            if !(pos.is_finite() && radius.is_finite() && radius > 0.0) {
                return Err(invalid(
                    format!("wall disk {k} has centre {pos}, radius {radius}"),
                    "a finite centre and a finite, positive radius",
                ));
            }
            let wall = r.index(nw, "a wall disk's wall")?;
            let present = r.bool("a wall disk's presence")?;
            if present && !walls[wall].present {
                return Err(invalid(
                    format!("wall disk {k} is present but its wall {wall} was removed"),
                    "wall disks removed with their wall",
                ));
            }
            wall_disks.push(WallDiskGeom {
                pos,
                radius,
                wall,
                present,
            });
        }
        let disk_material = get_material(r)?;
        let (disk_law, wall_laws) = laws(
            &disk_material,
            &wall_materials,
            &wall_names,
            params.t_c,
            params.clip_attractive,
            params.tangential_rescale,
            params.tangential_mapping,
        )?;
        let gravity = r.vec2("the gravity")?;
        let periodic = [r.bool("periodic x")?, r.bool("periodic y")?];
        let min = r.vec2("the domain's corner")?;
        let size = r.vec2("the domain's size")?;
        if !(min.is_finite() && size.is_finite() && size.x > 0.0 && size.y > 0.0) {
            return Err(invalid(
                format!("the domain is {min} + {size}"),
                "a finite domain of positive size",
            ));
        }
        let has_outflow = r.bool("the outflow flag")?;
        let outflow_y = r.f64("the outflow level")?;
        let outflow = has_outflow.then_some(outflow_y);
        let skin = r.f64("the skin")?;
        if !(skin.is_finite() && skin >= 0.0) {
            return Err(invalid(format!("the skin is {skin}"), "a finite skin >= 0"));
        }
        let dt = r.f64("the time step")?;
        if dt.to_bits() != params.dt().to_bits() {
            return Err(invalid(
                format!(
                    "the time step is {dt} s, the parameters give {} s",
                    params.dt()
                ),
                "the time step of the saved parameters",
            ));
        }
        let time = r.f64("the time")?;
        let mut counters = [0u64; 6];
        for c in counters.iter_mut() {
            *c = r.u64("a counter")?;
        }
        let [steps, contacts_begun, contacts_ended, exits, runs, broad_pairs] = counters;
        let np = r.len(4 + 9 + 8 + 1, "the pair count")?;
        let mut pairs: Vec<Pair> = Vec::with_capacity(np);
        let mut hist: Vec<Contact> = Vec::with_capacity(np);
        for _ in 0..np {
            let i = r.u32("a pair's disk")?;
            if i as usize >= n || !alive[i as usize] {
                return Err(invalid(
                    format!("a pair names disk {i}, which is absent or gone"),
                    "pairs of disks still in the simulation",
                ));
            }
            let partner = get_other(r, i as usize, [n, nw, nwd])?;
            if let Other::Disk(j) = partner {
                if !alive[j] {
                    return Err(invalid(
                        format!("a pair ({i}, {j}) names a disk gone"),
                        "pairs of disks still in the simulation",
                    ));
                }
            }
            if let Some(last) = pairs.last() {
                if key(last.i, last.partner) >= key(i, partner) {
                    return Err(invalid(
                        "the pairs are not in their canonical order",
                        "pairs sorted by disk, then partner",
                    ));
                }
            }
            let m_ij = r.f64("a pair's reduced mass")?;
            let live = r.bool("a pair's contact flag")?;
            hist.push(if live {
                get_contact(r)?
            } else {
                Contact::default()
            });
            pairs.push(Pair {
                i,
                live,
                partner,
                m_ij,
            });
        }
        let npend = r.len(8 + 9, "the pending reports")?;
        let pending = (0..npend)
            .map(|_| get_summary(r, n, nw))
            .collect::<Result<Vec<_>, _>>()?;
        let mut detector = detector(
            &pos,
            &radius,
            &walls,
            &wall_disks,
            (min, size, periodic),
            skin,
        );
        for (k, &a) in alive.iter().enumerate() {
            if !a {
                detector.remove_disk(k);
            }
        }
        detector.runs = runs;
        detector.broad_pairs = broad_pairs;
        Ok(Self {
            alive_ids: (0..n).filter(|&k| alive[k]).collect(),
            kin: (0..n)
                .map(|k| Kin {
                    pos: pos[k],
                    vel_p: vel_p[k],
                    spin_p: spin_p[k],
                    radius: radius[k],
                })
                .collect(),
            acc: (0..n)
                .map(|k| Acc {
                    force: force[k],
                    torque: torque[k],
                    force_c: force_c[k],
                    torque_c: torque_c[k],
                })
                .collect(),
            body: (0..n)
                .map(|k| Body {
                    vel: vel[k],
                    spin: spin[k],
                    vel_old: vel_old[k],
                    spin_old: spin_old[k],
                    vel_half: vel_half[k],
                    spin_half: spin_half[k],
                    vel_half_prev: vel_half_prev[k],
                    spin_half_prev: spin_half_prev[k],
                    disp: disp[k],
                    inv_mass: inv_mass[k],
                    inv_inertia: inv_inertia[k],
                })
                .collect(),
            // Recomputed by the next step's opening kick before any use.
            sums: vec![KickSums::default(); n],
            mass,
            alive,
            finishing: Vec::new(),
            pairs,
            hist,
            keys: Vec::new(),
            ended: Vec::new(),
            pending,
            disk_law,
            wall_laws,
            disk_material,
            wall_materials,
            walls,
            wall_disks,
            wall_names,
            gravity,
            periodic,
            min,
            size,
            outflow,
            detector,
            skin,
            dt,
            t_c: params.t_c,
            time,
            edge: params.edge_correction,
            clip: params.clip_attractive,
            rescale: params.tangential_rescale,
            mapping: params.tangential_mapping,
            stats: Stats {
                steps,
                contacts_begun,
                contacts_ended,
                exits,
                detections: runs,
                broad_phase_pairs: broad_pairs,
            },
        })
    }
}
