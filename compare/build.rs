//! Records, for what a run reports about the binary that made it:
//!
//! - the locked versions of rapier2d-f64 and parry2d-f64 (from the
//!   workspace's Cargo.lock), for the versions a comparison reports;
//! - the source revision (docs/output-formats.md, "Provenance"): the
//!   commit `git rev-parse HEAD` names, when the workspace is a git
//!   checkout, else `unknown` (a source archive, or no git). It is the
//!   commit only: whether the work tree differs from it is not recorded,
//!   which would rebuild the crate on every edit. The build never fails
//!   for want of git.

use std::path::{Path, PathBuf};
use std::process::Command;

fn main() {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    locked_versions(&manifest);
    let revision = source_revision(&manifest.join("..")).unwrap_or_else(|| "unknown".into());
    println!("cargo:rustc-env=COMPARE_SOURCE_REVISION={revision}");
}

fn locked_versions(manifest: &Path) {
    let lock = manifest.join("../Cargo.lock");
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

/// The output of `git ARGS` run in `dir`, trimmed; `None` if git is
/// absent or fails.
fn git(dir: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .arg("-C")
        .arg(dir)
        .args(args)
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    Some(String::from_utf8(out.stdout).ok()?.trim().to_string())
}

/// The commit the workspace at `root` is checked out at (40 hex digits),
/// or `None` when `root` is not the top of a git work tree (a source
/// archive unpacked inside some other repository is not that repository's
/// commit). Asks cargo to run the script again when HEAD moves: the HEAD
/// file, the branch's loose ref and the packed refs.
fn source_revision(root: &Path) -> Option<String> {
    let top = git(root, &["rev-parse", "--show-toplevel"])?;
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if !same(Path::new(&top), root) {
        return None;
    }
    let absolute = |p: String| {
        let p = PathBuf::from(p);
        if p.is_absolute() {
            p
        } else {
            root.join(p)
        }
    };
    let git_dir = absolute(git(root, &["rev-parse", "--git-dir"])?);
    let common = absolute(git(root, &["rev-parse", "--git-common-dir"])?);
    // Only paths that exist: cargo runs the script on every build for a
    // path that does not. A branch whose ref is only packed so far is
    // watched through its folder, where its next commit writes it.
    let mut watched = vec![git_dir.join("HEAD"), common.join("packed-refs")];
    if let Some(head_ref) = git(root, &["symbolic-ref", "-q", "HEAD"]) {
        let loose = common.join(head_ref);
        match loose.parent() {
            Some(folder) if !loose.exists() => watched.push(folder.to_path_buf()),
            _ => watched.push(loose),
        }
    }
    for p in watched.iter().filter(|p| p.exists()) {
        println!("cargo:rerun-if-changed={}", p.display());
    }
    let hash = git(root, &["rev-parse", "HEAD"])?;
    let is_hash = hash.len() == 40 && hash.bytes().all(|b| b.is_ascii_hexdigit());
    is_hash.then_some(hash)
}
