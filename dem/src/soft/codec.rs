//! The checkpoint codec of the spring-dashpot engine: every field of the
//! state in a fixed order, written by [`Soft::save`] and read back, checked,
//! by [`Soft::load`] (the byte format: docs/dem.md, "Checkpoints").

use super::{
    detector, laws, Acc, Body, Contact, KickSums, Kin, Pair, Soft, WallDiskGeom, WallGeom,
};
use crate::checkpoint::{invalid, Reader, Writer};
use crate::detect::{key, Other};
use crate::observer::{ContactSummary, Stats};
use crate::{DemError, DemParams};
use scene::{Material, Partner, Vec2};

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

/// The per-disk part of a state.
struct Disks {
    kin: Vec<Kin>,
    acc: Vec<Acc>,
    body: Vec<Body>,
    mass: Vec<f64>,
    alive: Vec<bool>,
}

/// Reads the disks' arrays (see [`Soft::save`]) into their records.
fn get_disks(r: &mut Reader) -> Result<Disks, DemError> {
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
    Ok(Disks {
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
        mass,
        alive,
    })
}

/// The walls of a state: geometries, names, materials.
type Walls = (Vec<WallGeom>, Vec<String>, Vec<Material>);

/// Reads the walls.
fn get_walls(r: &mut Reader) -> Result<Walls, DemError> {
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
    Ok((walls, wall_names, wall_materials))
}

/// Reads the wall disks of `walls`.
fn get_wall_disks(r: &mut Reader, walls: &[WallGeom]) -> Result<Vec<WallDiskGeom>, DemError> {
    let nw = walls.len();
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
    Ok(wall_disks)
}

/// Reads the candidate pairs and their contact histories, checking that
/// they name disks still in the simulation (`alive`), existing partners
/// (`counts`: disks, walls, wall disks) and come in their canonical order.
fn get_pairs(
    r: &mut Reader,
    alive: &[bool],
    counts: [usize; 3],
) -> Result<(Vec<Pair>, Vec<Contact>), DemError> {
    let n = alive.len();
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
        let partner = get_other(r, i as usize, counts)?;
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
    Ok((pairs, hist))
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
        let Disks {
            kin,
            acc,
            body,
            mass,
            alive,
        } = get_disks(r)?;
        let n = kin.len();
        let (walls, wall_names, wall_materials) = get_walls(r)?;
        let wall_disks = get_wall_disks(r, &walls)?;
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
        let (pairs, hist) = get_pairs(r, &alive, [n, walls.len(), wall_disks.len()])?;
        let npend = r.len(8 + 9, "the pending reports")?;
        let pending = (0..npend)
            .map(|_| get_summary(r, n, walls.len()))
            .collect::<Result<Vec<_>, _>>()?;
        let pos: Vec<Vec2> = kin.iter().map(|k| k.pos).collect();
        let radius: Vec<f64> = kin.iter().map(|k| k.radius).collect();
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
            kin,
            acc,
            body,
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
