//! Event throughput of the event-driven engine (criterion).
//!
//! - `ed::events/gas_phi0.5_n10000` and `ed::collisions/gas_phi0.5_n10000`:
//!   an elastic smooth gas (eps = 1, beta0 = -1) of 10^4 unit disks at
//!   packing fraction 0.5, periodic both ways, no gravity, seeded,
//!   equilibrated (20 collisions per disk) before timing. The same run
//!   measured in events (collisions + cell crossings) and in collisions.
//! - `ed::collisions/gas_phi0.5_n{1024,99856,1000000}`: the same gas at
//!   other sizes (the scaling series), and `ed::collisions/gas_phi0.7_n10000`:
//!   the dense gas.
//! - `ed::events/pipe_n1600_5ms`: the seed paper's pipe (docs/model.md section
//!   5): 1600 disks from `scene::packing` (width 20.2 d0, d0 = 1 mm,
//!   w0 = 0.2 mm, Fig. 1 materials), the first 5 ms after the bottom is
//!   removed, TC off (the run does not collapse in that time). Each sample
//!   restarts from the same initial state.
//!
//! - `ed::neighbours/*`: the two neighbour searches side by side on the
//!   same runs: `cells` (the cell list) and `lists_<shell>` (neighbour
//!   lists with that shell half-width, in diameters), on the gas at
//!   phi = 0.5 and 0.7 (N = 10^4, pair collisions) and on the pipe (events).
//!   The other groups use the default search (`Neighbours::Auto`: the cell
//!   list for the phi = 0.5 gas, lists for the phi = 0.7 gas and the pipe).
//! - `ed::layout/*`: array-of-structs against struct-of-arrays for the hot
//!   kernel, a prototype outside the engine: full predictions (the 3 x 3
//!   cell scan with the engine's pair kernel) of every disk of an
//!   equilibrated gas, taken in random order (as events come), on the
//!   engine's 64-byte records (`aos`), on one array per field (`soa`), and
//!   on one array per field sorted by cell so that a cell's members are
//!   contiguous (`soa_sorted`). N = 10^4 and 10^6.
//!
//! Quick run: `cargo bench --bench ed_events -- --warm-up-time 1 --measurement-time 3`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use ed::{EdParams, Engine, Neighbours};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use scene::packing::{pipe_packing, PipePacking};
use scene::{Disk, Material, Periodic, Rect, Scene, Vec2, WallRole};

/// Events (or collisions) per benchmark iteration for the gas.
const BATCH: u64 = 100_000;

/// An elastic smooth gas of `side^2` unit-diameter, unit-mass disks on a
/// square lattice at packing fraction `phi`, velocities uniform in
/// [-1, 1]^2 minus their mean.
fn gas(side: usize, phi: f64, seed: u64) -> Scene {
    let r = 0.5;
    let spacing = (std::f64::consts::PI * r * r / phi).sqrt();
    let len = side as f64 * spacing;
    let mut s = Scene::new(Rect::new(Vec2::ZERO, Vec2::new(len, len)));
    s.periodic = Periodic { x: true, y: true };
    s.gravity = Vec2::ZERO;
    s.material = Material::ELASTIC_SMOOTH;
    let mut rng = Pcg64::seed_from_u64(seed);
    let vels: Vec<Vec2> = (0..side * side)
        .map(|_| Vec2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)))
        .collect();
    let mean = vels.iter().copied().sum::<Vec2>() / vels.len() as f64;
    for (k, v) in vels.into_iter().enumerate() {
        let pos = Vec2::new(
            ((k % side) as f64 + 0.5) * spacing,
            ((k / side) as f64 + 0.5) * spacing,
        );
        s.add_disk(Disk::new(pos, r, 1.0).with_vel(v - mean));
    }
    s
}

/// A gas of `side^2` disks at packing fraction `phi`, equilibrated for
/// `equil` collisions per disk.
fn equilibrated(side: usize, phi: f64, equil: u64) -> Engine {
    equilibrated_with(side, phi, equil, Neighbours::Auto)
}

/// [`equilibrated`] with a given neighbour search.
fn equilibrated_with(side: usize, phi: f64, equil: u64, neighbours: Neighbours) -> Engine {
    let n = (side * side) as u64;
    let params = EdParams {
        neighbours,
        ..EdParams::default()
    };
    let mut engine = Engine::new(&gas(side, phi, 42), params).expect("valid gas");
    // (The engine numbers the disks in Morton order inside, `EdParams::renumber`.)
    while engine.stats().pair_collisions < equil * n {
        engine.step(&mut ()).expect("elastic gas runs");
    }
    engine
}

/// Prints the event mix of a gas run between two counters.
fn report_mix(name: &str, before: &ed::Stats, after: &ed::Stats) {
    let d = |f: fn(&ed::Stats) -> u64| f(after) - f(before);
    let collisions = d(|s| s.pair_collisions);
    eprintln!(
        "{name}: {} events = {} collisions + {} cell crossings ({:.3} crossings per collision) + {} shell exits ({:.3} per collision), {} stale ({:.3} per collision)",
        d(|s| s.events),
        collisions,
        d(|s| s.cell_crossings),
        d(|s| s.cell_crossings) as f64 / collisions as f64,
        d(|s| s.shell_exits),
        d(|s| s.shell_exits) as f64 / collisions as f64,
        d(|s| s.stale_events),
        d(|s| s.stale_events) as f64 / collisions as f64,
    );
}

/// One benchmark of [`BATCH`] pair collisions per iteration.
fn bench_collisions(c: &mut Criterion, name: &str, engine: Engine, samples: usize) {
    bench_collisions_in(c, "ed::collisions", name, engine, samples);
}

/// [`bench_collisions`] in a given group.
fn bench_collisions_in(
    c: &mut Criterion,
    group: &str,
    name: &str,
    mut engine: Engine,
    samples: usize,
) {
    let before = engine.stats();
    let mut group = c.benchmark_group(group);
    group.sample_size(samples);
    group.throughput(Throughput::Elements(BATCH));
    group.bench_function(name, |b| {
        b.iter(|| {
            let target = engine.stats().pair_collisions + BATCH;
            while engine.stats().pair_collisions < target {
                engine.step(&mut ()).expect("elastic gas runs");
            }
        })
    });
    group.finish();
    report_mix(name, &before, &engine.stats());
}

fn bench_gas(c: &mut Criterion) {
    let mut engine = equilibrated(100, 0.5, 20);
    let before = engine.stats();
    let mut group = c.benchmark_group("ed::events");
    group.throughput(Throughput::Elements(BATCH));
    group.bench_function("gas_phi0.5_n10000", |b| {
        b.iter(|| {
            for _ in 0..BATCH {
                engine.step(&mut ()).expect("elastic gas runs");
            }
        })
    });
    group.finish();
    report_mix("events gas_phi0.5_n10000", &before, &engine.stats());
    bench_collisions(c, "gas_phi0.5_n10000", engine, 100);
}

/// The scaling series: phi = 0.5 at N = 32^2, 316^2 and 1000^2 (N = 10^4
/// is [`bench_gas`]). The largest is equilibrated for 5 collisions per disk
/// instead of 20 (its set-up would otherwise take longer than the whole
/// rest) and sampled 10 times.
fn bench_scaling(c: &mut Criterion) {
    bench_collisions(c, "gas_phi0.5_n1024", equilibrated(32, 0.5, 20), 100);
    bench_collisions(c, "gas_phi0.5_n99856", equilibrated(316, 0.5, 20), 30);
    bench_collisions(c, "gas_phi0.5_n1000000", equilibrated(1000, 0.5, 5), 10);
}

/// The dense gas: phi = 0.7 (near the liquid-hexatic region), N = 10^4.
fn bench_dense(c: &mut Criterion) {
    bench_collisions(c, "gas_phi0.7_n10000", equilibrated(100, 0.7, 20), 100);
}

/// The searches compared side by side.
const SEARCHES: [(&str, Neighbours); 4] = [
    ("cells", Neighbours::CellList),
    ("lists_0.1", Neighbours::List { shell: 0.1 }),
    ("lists_0.2", Neighbours::List { shell: 0.2 }),
    ("lists_0.3", Neighbours::List { shell: 0.3 }),
];

/// The neighbour searches side by side: the same gases and the same pipe.
fn bench_neighbours(c: &mut Criterion) {
    for phi in [0.5, 0.7] {
        for (name, nb) in SEARCHES {
            let engine = equilibrated_with(100, phi, 20, nb);
            bench_collisions_in(
                c,
                "ed::neighbours",
                &format!("gas_phi{phi}_n10000_{name}"),
                engine,
                30,
            );
        }
    }
    for (name, nb) in SEARCHES {
        bench_pipe_with(c, "ed::neighbours", &format!("pipe_n1600_5ms_{name}"), nb);
    }
}

fn bench_pipe(c: &mut Criterion) {
    bench_pipe_with(c, "ed::events", "pipe_n1600_5ms", Neighbours::Auto);
}

/// The pipe's first 5 ms with a given neighbour search.
fn bench_pipe_with(c: &mut Criterion, group: &str, name: &str, neighbours: Neighbours) {
    let packing = pipe_packing(&PipePacking::default()).expect("default packing");
    let bottom = packing
        .scene
        .wall_with_role(WallRole::Bottom)
        .expect("the packing has a bottom");
    let params = EdParams {
        neighbours,
        ..EdParams::default()
    };
    let mut start = Engine::new(&packing.scene, params).expect("valid pipe");
    start.remove_wall(bottom).expect("bottom exists");
    // One dry run gives the (deterministic) event count of a sample.
    let mut dry = start.clone();
    dry.run_until(5e-3, &mut ()).expect("no collapse in 5 ms");
    let st = dry.stats();
    eprintln!(
        "{name}: {} events in 5 ms = {} pair + {} wall collisions + {} cell crossings + {} shell exits, {} stale",
        st.events, st.pair_collisions, st.wall_collisions, st.cell_crossings, st.shell_exits, st.stale_events
    );

    let mut group = c.benchmark_group(group);
    group.sample_size(10);
    group.throughput(Throughput::Elements(st.events));
    group.bench_function(name, |b| {
        b.iter(|| {
            let mut e = start.clone();
            e.run_until(5e-3, &mut ()).expect("no collapse in 5 ms");
            e.stats().events
        })
    });
    group.finish();
}

/// CPU time this thread has run, s (`/proc/thread-self/schedstat`; NaN
/// elsewhere).
fn cpu_s() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

/// The particle records of the layout prototype (as the engine's `Kin`).
#[derive(Clone, Copy)]
#[repr(C, align(64))]
struct AosRec {
    pos: Vec2,
    vel: Vec2,
    t: f64,
    radius: f64,
    next: u32,
}

/// The same state one array per field.
struct Soa {
    x: Vec<f64>,
    y: Vec<f64>,
    vx: Vec<f64>,
    vy: Vec<f64>,
    t: Vec<f64>,
    radius: Vec<f64>,
    next: Vec<u32>,
}

/// A gas state laid out three ways, with a cell grid (square, periodic,
/// cells at least one diameter) and a random visiting order.
struct Layouts {
    n_side: usize,
    cell: f64,
    period: f64,
    now: f64,
    /// Linked lists (`u32::MAX` ends), heads per cell: `aos` and `soa`.
    head: Vec<u32>,
    aos: Vec<AosRec>,
    soa: Soa,
    /// Sorted by cell: `start[c]..start[c + 1]` are cell `c`'s members.
    sorted: Soa,
    start: Vec<u32>,
    /// Cell of each disk, and where it went in `sorted`.
    cell_of: Vec<u32>,
    slot: Vec<u32>,
    order: Vec<u32>,
}

impl Layouts {
    fn new(side: usize) -> Self {
        let e = equilibrated_with(side, 0.5, 3, Neighbours::CellList);
        let snap = e.snapshot();
        let n = snap.len();
        let period = (std::f64::consts::PI * 0.25 / 0.5).sqrt() * side as f64;
        let n_side = (period / 1.0).floor() as usize;
        let cell = period / n_side as f64;
        let mut rng = Pcg64::seed_from_u64(3);
        // Own times spread over the last 0.1 s, as in a running engine.
        let t: Vec<f64> = (0..n).map(|_| -rng.random_range(0.0..0.1)).collect();
        let pos: Vec<Vec2> = (0..n).map(|k| snap.pos[k] - snap.vel[k] * -t[k]).collect();
        let cell_of: Vec<u32> = snap
            .pos
            .iter()
            .map(|p| {
                let cx = ((p.x / cell) as usize).min(n_side - 1);
                let cy = ((p.y / cell) as usize).min(n_side - 1);
                (cy * n_side + cx) as u32
            })
            .collect();
        let mut head = vec![u32::MAX; n_side * n_side];
        let mut next = vec![u32::MAX; n];
        for k in 0..n {
            next[k] = head[cell_of[k] as usize];
            head[cell_of[k] as usize] = k as u32;
        }
        let aos = (0..n)
            .map(|k| AosRec {
                pos: pos[k],
                vel: snap.vel[k],
                t: t[k],
                radius: snap.radius[k],
                next: next[k],
            })
            .collect();
        let soa_of = |ids: &[usize]| Soa {
            x: ids.iter().map(|&k| pos[k].x).collect(),
            y: ids.iter().map(|&k| pos[k].y).collect(),
            vx: ids.iter().map(|&k| snap.vel[k].x).collect(),
            vy: ids.iter().map(|&k| snap.vel[k].y).collect(),
            t: ids.iter().map(|&k| t[k]).collect(),
            radius: ids.iter().map(|&k| snap.radius[k]).collect(),
            next: ids.iter().map(|&k| next[k]).collect(),
        };
        let all: Vec<usize> = (0..n).collect();
        let soa = soa_of(&all);
        let mut by_cell = all.clone();
        by_cell.sort_by_key(|&k| cell_of[k]);
        let sorted = soa_of(&by_cell);
        let mut slot = vec![0u32; n];
        for (s, &k) in by_cell.iter().enumerate() {
            slot[k] = s as u32;
        }
        let mut start = vec![0u32; n_side * n_side + 1];
        for &k in &by_cell {
            start[cell_of[k] as usize + 1] += 1;
        }
        for c in 0..n_side * n_side {
            start[c + 1] += start[c];
        }
        let mut order: Vec<u32> = (0..n as u32).collect();
        for k in (1..n).rev() {
            order.swap(k, rng.random_range(0..=k));
        }
        Self {
            n_side,
            cell,
            period,
            now: 0.0,
            head,
            aos,
            soa,
            sorted,
            start,
            cell_of,
            slot,
            order,
        }
    }

    /// The 3 x 3 cells around cell `c` with their image shifts.
    fn stencil(&self, c: u32) -> [(usize, Vec2); 9] {
        let n = self.n_side as i64;
        let (cx, cy) = ((c as i64) % n, (c as i64) / n);
        let mut out = [(0, Vec2::ZERO); 9];
        let mut m = 0;
        for dy in -1..=1 {
            for dx in -1..=1 {
                let (x, y) = (cx + dx, cy + dy);
                let wrap = |k: i64| (k.rem_euclid(n), (k.div_euclid(n)) as f64 * self.period);
                let ((x, sx), (y, sy)) = (wrap(x), wrap(y));
                out[m] = ((y * n + x) as usize, Vec2::new(sx, sy));
                m += 1;
            }
        }
        out
    }

    /// Earliest contact of every disk (random order), records.
    fn scan_aos(&self) -> f64 {
        let mut sum = 0.0;
        for &i in &self.order {
            let k = &self.aos[i as usize];
            let (r, v) = (k.pos + k.vel * (self.now - k.t), k.vel);
            let mut best = f64::INFINITY;
            for (cell, s) in self.stencil(self.cell_of[i as usize]) {
                let mut j = self.head[cell];
                while j != u32::MAX {
                    let q = &self.aos[j as usize];
                    let rj = q.pos + q.vel * (self.now - q.t) + s;
                    let t = ed::predict::pair_time_or_inf(r - rj, v - q.vel, k.radius + q.radius);
                    best = best.min(t);
                    j = q.next;
                }
            }
            sum += best.min(1e3);
        }
        sum
    }

    /// The same, one array per field, lists linked as in `scan_aos`.
    fn scan_soa(&self) -> f64 {
        let a = &self.soa;
        let mut sum = 0.0;
        for &i in &self.order {
            let i = i as usize;
            let dt = self.now - a.t[i];
            let v = Vec2::new(a.vx[i], a.vy[i]);
            let r = Vec2::new(a.x[i], a.y[i]) + v * dt;
            let mut best = f64::INFINITY;
            for (cell, s) in self.stencil(self.cell_of[i]) {
                let mut j = self.head[cell];
                while j != u32::MAX {
                    let ju = j as usize;
                    let vj = Vec2::new(a.vx[ju], a.vy[ju]);
                    let rj = Vec2::new(a.x[ju], a.y[ju]) + vj * (self.now - a.t[ju]) + s;
                    let t =
                        ed::predict::pair_time_or_inf(r - rj, v - vj, a.radius[i] + a.radius[ju]);
                    best = best.min(t);
                    j = a.next[ju];
                }
            }
            sum += best.min(1e3);
        }
        sum
    }

    /// One array per field, each cell's members contiguous: the inner loop
    /// is a plain range (the layout a vectorised scan would need).
    fn scan_soa_sorted(&self) -> f64 {
        let a = &self.sorted;
        let mut sum = 0.0;
        for &i in &self.order {
            // The visited disk's own slot in the sorted arrays.
            let c = self.cell_of[i as usize];
            let iu = self.slot[i as usize] as usize;
            let dt = self.now - a.t[iu];
            let v = Vec2::new(a.vx[iu], a.vy[iu]);
            let r = Vec2::new(a.x[iu], a.y[iu]) + v * dt;
            let mut best = f64::INFINITY;
            for (cell, s) in self.stencil(c) {
                let (lo, hi) = (self.start[cell] as usize, self.start[cell + 1] as usize);
                for ju in lo..hi {
                    let vj = Vec2::new(a.vx[ju], a.vy[ju]);
                    let rj = Vec2::new(a.x[ju], a.y[ju]) + vj * (self.now - a.t[ju]) + s;
                    let t =
                        ed::predict::pair_time_or_inf(r - rj, v - vj, a.radius[iu] + a.radius[ju]);
                    best = best.min(t);
                }
            }
            sum += best.min(1e3);
        }
        sum
    }
}

/// Array-of-structs against struct-of-arrays, the full-prediction kernel.
fn bench_layout(c: &mut Criterion) {
    for side in [100, 1000] {
        let l = Layouts::new(side);
        let n = l.aos.len() as u64;
        // All three compute the same minima (same numbers, same order of
        // candidates for the linked layouts).
        let (a, b, s) = (l.scan_aos(), l.scan_soa(), l.scan_soa_sorted());
        assert!(a == b && a == s, "aos {a}, soa {b}, sorted {s}");
        eprintln!(
            "layout n{n}: {} cells of {:.3}",
            l.n_side * l.n_side,
            l.cell
        );
        // CPU time of the thread (steadier than criterion's wall clock on a
        // loaded machine): best of five alternating passes of each layout.
        let mut best = [f64::INFINITY; 3];
        let scans: [fn(&Layouts) -> f64; 3] = [
            Layouts::scan_aos,
            Layouts::scan_soa,
            Layouts::scan_soa_sorted,
        ];
        // Passes per timing: about 2 * 10^6 predictions (the clock ticks in
        // milliseconds).
        let reps = (2_000_000 / n).max(1);
        for _ in 0..5 {
            for (k, f) in scans.iter().enumerate() {
                let t0 = cpu_s();
                for _ in 0..reps {
                    std::hint::black_box(f(&l));
                }
                best[k] = best[k].min((cpu_s() - t0) / reps as f64);
            }
        }
        eprintln!(
            "layout n{n}, CPU time, M predictions/s: aos {:.2}, soa {:.2}, soa_sorted {:.2}",
            n as f64 / best[0] / 1e6,
            n as f64 / best[1] / 1e6,
            n as f64 / best[2] / 1e6
        );
        let mut group = c.benchmark_group("ed::layout");
        group.sample_size(if side > 100 { 10 } else { 30 });
        group.throughput(Throughput::Elements(n));
        group.bench_function(format!("aos_n{n}"), |b| b.iter(|| l.scan_aos()));
        group.bench_function(format!("soa_n{n}"), |b| b.iter(|| l.scan_soa()));
        group.bench_function(format!("soa_sorted_n{n}"), |b| {
            b.iter(|| l.scan_soa_sorted())
        });
        group.finish();
    }
}

criterion_group!(
    benches,
    bench_gas,
    bench_dense,
    bench_scaling,
    bench_pipe,
    bench_neighbours,
    bench_layout
);
criterion_main!(benches);
