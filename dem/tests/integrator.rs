//! The integrator's order (velocity Verlet with a predicted velocity for the
//! dashpots, docs/model.md section 6; docs/dem.md "Integrator").

use dem::{ContactSummary, DemParams, Engine, Observer};
use scene::{Disk, Material, Rect, Scene, Vec2, Wall, GLASS_DENSITY};

/// A disk dropped onto the floor with a sideways velocity, heavy enough
/// (t_c = 1 ms, approach 1 mm/s < g t_c) to stay in contact: normal and
/// tangential damped oscillations with spin, sticking (mu = 10), all
/// smooth. The state after 3 t_c against a run at t_c/dt = 6400: halving dt
/// divides the error by 4. Measured ratios 3.86 to 4.11 for position,
/// velocity and spin between t_c/dt = 25 and 200; bound [3.5, 4.5].
#[test]
fn sustained_contact_is_second_order_with_rotation() {
    let run = |frac: f64| {
        let mut sc = Scene::new(Rect::new(Vec2::new(-0.01, 0.0), Vec2::new(0.01, 0.01)));
        sc.add_wall(Wall::floor("floor", 0.0, Material::new(0.9, 10.0, 0.5)));
        sc.add_disk(
            Disk::with_density(Vec2::new(0.0, 0.5e-3), 0.5e-3, GLASS_DENSITY)
                .with_vel(Vec2::new(1e-3, -1e-3)),
        );
        let p = DemParams {
            t_c: 1e-3,
            dt_fraction: frac,
            ..Default::default()
        };
        let mut e = Engine::new(&sc, p).expect("valid");
        e.run_until(3e-3, &mut ()).expect("finite");
        assert_eq!(e.contacts().count(), 1, "the disk stays on the floor");
        let s = e.snapshot();
        (s.pos[0], s.vel[0], s.spin[0])
    };
    let r = run(6400.0);
    let errs: Vec<[f64; 3]> = [25.0, 50.0, 100.0, 200.0]
        .iter()
        .map(|&f| {
            let o = run(f);
            [
                (o.0 - r.0).length(),
                (o.1 - r.1).length(),
                (o.2 - r.2).abs(),
            ]
        })
        .collect();
    for w in errs.windows(2) {
        for (q, (coarse, fine)) in w[0].iter().zip(&w[1]).enumerate() {
            let ratio = coarse / fine;
            assert!((3.5..4.5).contains(&ratio), "quantity {q}: errors {errs:?}");
        }
    }
}

struct Bounces(usize);
impl Observer for Bounces {
    fn on_contact(&mut self, _: &ContactSummary) {
        self.0 += 1;
    }
}

/// eps = 1, no friction: a disk bouncing on the floor under gravity keeps
/// its energy to the integrator's order over 40 bounces. Verlet errs where
/// the spring force has its kink, at the onset and end of a contact: the
/// trapezoid impulse of a force growing as k v t from inside a step is off
/// by at most k v dt^2 / 8, an energy error of at most
/// (k/m) dt^2 / 4 = (pi dt / t_c)^2 / 4 per kink, so at most
/// (pi dt / t_c)^2 / 2 per bounce. Its sign and size depend on where in the
/// step the contact begins and ends (and partly cancel between the two, by
/// time reversibility), so the measured per-bounce errors sit well below
/// that second-order envelope and scatter with dt: largest per-bounce error
/// 2.5e-4 (t_c/dt = 25), 1.0e-4 (50), 5.1e-6 (100), 2.9e-5 (200); the
/// energy after 40 bounces is off by 1.3e-4, 6.9e-5, 1.4e-6, 1.1e-4.
/// Bound: every bounce within the envelope, at five time steps.
#[test]
fn elastic_bounces_conserve_energy_to_second_order() {
    for frac in [25.0, 50.0, 100.0, 200.0, 400.0] {
        let mut sc = Scene::new(Rect::new(Vec2::new(-0.01, 0.0), Vec2::new(0.01, 0.01)));
        sc.material = Material::ELASTIC_SMOOTH;
        sc.add_wall(Wall::floor("floor", 0.0, Material::ELASTIC_SMOOTH));
        sc.add_disk(Disk::with_density(
            Vec2::new(0.0, 1e-3),
            0.5e-3,
            GLASS_DENSITY,
        ));
        let p = DemParams {
            t_c: 1e-4,
            dt_fraction: frac,
            ..Default::default()
        };
        let mut e = Engine::new(&sc, p).expect("valid");
        let energy = |e: &Engine| {
            let s = e.snapshot();
            0.5 * s.mass[0] * s.vel[0].length_squared() + s.mass[0] * scene::G_STANDARD * s.pos[0].y
        };
        let e0 = energy(&e);
        let mut b = Bounces(0);
        let mut last = e0;
        let bound = (std::f64::consts::PI / frac).powi(2) / 2.0;
        while b.0 < 40 {
            let before = b.0;
            e.step(&mut b).expect("finite");
            if b.0 > before {
                let now = energy(&e);
                let per_bounce = (now - last) / e0;
                assert!(
                    per_bounce.abs() < bound,
                    "t_c/dt {frac}, bounce {}: energy error {per_bounce:.3e}, envelope {bound:.3e}",
                    b.0
                );
                last = now;
            }
        }
        // 40 bounces, each within the envelope.
        assert!((last / e0 - 1.0).abs() < 40.0 * bound);
    }
}
