use dem::impact::{measure, walton_beta, ImpactSetup, Target};
use dem::{DemParams, TangentialMapping};
use scene::Material;

fn beta(target: Target, m: Material, tan_psi: f64, v_n: f64, params: DemParams) -> f64 {
    let s = ImpactSetup {
        v_n,
        ..ImpactSetup::new(target, m)
    }
    .with_tangential(v_n * tan_psi);
    measure(&s, params).expect("impact runs").beta
}

#[test]
#[ignore]
fn measure_all() {
    for mapping in [TangentialMapping::Release, TangentialMapping::HalfPeriod] {
        println!("=== {mapping:?}");
        let p = |f: f64| DemParams {
            dt_fraction: f,
            tangential_mapping: mapping,
            ..Default::default()
        };
        let m = Material::new(0.9, 0.5, 0.5);
        for target in [Target::Wall, Target::Disk] {
            let v: Vec<String> = [0.1, 0.3, 0.5, 1.0, 1.5, 1.8]
                .iter()
                .map(|&t| format!("{t}:{:.4}", beta(target, m, t, 0.1, p(50.0))))
                .collect();
            println!("stick {target:?} {}", v.join(" "));
        }
        let m2 = Material::new(0.99, 10.0, 0.5);
        for f in [50.0, 400.0] {
            let v: Vec<String> = [0.1, 1.0, 3.0, 10.0]
                .iter()
                .map(|&t| format!("{t}:{:.4}", beta(Target::Wall, m2, t, 0.1, p(f))))
                .collect();
            println!("highmu f{f} {}", v.join(" "));
        }
        let v: Vec<String> = [2.5, 3.0, 4.0, 6.0, 10.0, 20.0]
            .iter()
            .map(|&t| {
                format!(
                    "{t}:{:.4}/{:.4}",
                    beta(Target::Wall, m, t, 0.1, p(50.0)),
                    walton_beta(&m, t)
                )
            })
            .collect();
        println!("slide wall {}", v.join(" "));
        let v: Vec<String> = [2.5, 4.0, 10.0]
            .iter()
            .map(|&t| {
                format!(
                    "{t}:{:+.2e}",
                    beta(Target::Disk, m, t, 0.01, p(50.0)) - walton_beta(&m, t)
                )
            })
            .collect();
        println!("slide disk {}", v.join(" "));
        println!(
            "rescale default f200 {:.4}",
            beta(Target::Wall, m, 0.3, 0.1, p(200.0))
        );
        for f in [50.0, 200.0, 800.0] {
            for b0 in [0.5, 0.1, -0.5] {
                let v: Vec<String> = [0.5, 0.7, 0.9, 0.98, 1.0]
                    .iter()
                    .map(|&e| {
                        let mm = Material::new(e, 0.5, b0);
                        format!("{e}:{:+.2e}", beta(Target::Wall, mm, 0.02, 0.1, p(f)) - b0)
                    })
                    .collect();
                println!("small-psi f{f} b0 {b0} tan 0.02: {}", v.join(" "));
            }
        }
    }
}
