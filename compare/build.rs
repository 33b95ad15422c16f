//! Records the locked versions of rapier2d-f64 and parry2d-f64 (from the
//! workspace's Cargo.lock) for the versions a comparison reports.

fn main() {
    let lock = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../Cargo.lock");
    println!("cargo:rerun-if-changed={}", lock.display());
    let text = std::fs::read_to_string(&lock).unwrap_or_default();
    for (name, var) in [
        ("rapier2d-f64", "COMPARE_RAPIER2D_VERSION"),
        ("parry2d-f64", "COMPARE_PARRY2D_VERSION"),
    ] {
        let needle = format!("name = \"{name}\"\nversion = \"");
        let version = text
            .find(&needle)
            .map(|k| &text[k + needle.len()..])
            .and_then(|rest| rest.split('"').next())
            .unwrap_or("unknown");
        println!("cargo:rustc-env={var}={version}");
    }
}
