//! The modules of each crate import one another without loops
//! (`docs/architecture.md`, "The crates and their rooms").
//!
//! The test reads every source file of `scene`, `ed`, `dem` and `compare`
//! (up to its `#[cfg(test)]` module), collects the paths it names through
//! `crate::`, `super::` and `self::`, and resolves each to the module that
//! defines it (following the `pub use` re-exports of a module, so that
//! `crate::harness::Comparison` counts as a use of `harness::comparison`
//! when that is where it is defined). A use of module `b` by module `a`
//! is an edge between the two children of their closest common ancestor
//! that contain them (a use of an ancestor or a descendant is not an
//! edge: a module and its parts are one room). Among the children of every
//! module the edges must form no cycle. The engines are also checked never
//! to depend on each other.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

type ModPath = Vec<String>;

/// One crate's modules: for each, its file's text (tests cut off).
struct Crate {
    modules: BTreeMap<ModPath, String>,
}

fn rs_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rs_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The module path of a file under `src`: `a/b.rs` and `a/b/mod.rs` are
/// `a::b`; `lib.rs` and `main.rs` the crate root.
fn module_of(src: &Path, file: &Path) -> ModPath {
    let rel = file.strip_prefix(src).unwrap();
    let mut parts: Vec<String> = rel
        .iter()
        .map(|s| s.to_string_lossy().into_owned())
        .collect();
    let last = parts.pop().unwrap();
    let stem = last.trim_end_matches(".rs");
    if !matches!(stem, "mod" | "lib" | "main") {
        parts.push(stem.to_string());
    }
    // `src/bin/x.rs` is its own crate root.
    if parts.first().is_some_and(|p| p == "bin") {
        return vec!["#bin".into()];
    }
    parts
}

/// A file's text without comments, string literals and its test module.
fn code(text: &str) -> String {
    let cut = text
        .lines()
        .take_while(|l| !l.trim_start().starts_with("#[cfg(test)]"))
        .map(|l| match l.find("//") {
            Some(k) => &l[..k],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n");
    // String literals may hold `crate::` in messages: blank them.
    let mut out = String::with_capacity(cut.len());
    let mut in_str = false;
    let mut prev = ' ';
    for c in cut.chars() {
        if c == '"' && prev != '\\' && prev != '\'' {
            in_str = !in_str;
            out.push('"');
        } else if !in_str {
            out.push(c);
        }
        prev = if prev == '\\' && c == '\\' { ' ' } else { c };
    }
    out
}

fn load(root: &Path, name: &str) -> Crate {
    let src = root.join(name).join("src");
    let mut files = Vec::new();
    rs_files(&src, &mut files);
    let mut modules = BTreeMap::new();
    for f in files {
        let m = module_of(&src, &f);
        if m.first().is_some_and(|p| p == "#bin") {
            continue;
        }
        let text = fs::read_to_string(&f).unwrap();
        modules
            .entry(m)
            .and_modify(|t: &mut String| t.push_str(&code(&text)))
            .or_insert_with(|| code(&text));
    }
    Crate { modules }
}

fn is_ident(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// Expands a `use` tree (`a::{b, c::d}` and so on) into its paths.
fn expand(tree: &str) -> Vec<Vec<String>> {
    let tree: String = tree
        .replace(" as ", "@")
        .chars()
        .filter(|c| !c.is_whitespace())
        .collect();
    fn go(prefix: &[String], t: &str, out: &mut Vec<Vec<String>>) {
        if let Some(k) = t.find('{') {
            let head: Vec<String> = t[..k]
                .split("::")
                .filter(|s| !s.is_empty())
                .map(String::from)
                .collect();
            let inner = &t[k + 1..t.rfind('}').unwrap_or(t.len())];
            let mut p = prefix.to_vec();
            p.extend(head);
            let (mut depth, mut start) = (0, 0);
            for (i, c) in inner.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        go(&p, &inner[start..i], out);
                        start = i + 1;
                    }
                    _ => {}
                }
            }
            go(&p, &inner[start..], out);
        } else if !t.is_empty() {
            let t = t.split('@').next().unwrap_or(t);
            let mut p = prefix.to_vec();
            p.extend(t.split("::").filter(|s| !s.is_empty()).map(String::from));
            out.push(p);
        }
    }
    let mut out = Vec::new();
    go(&[], &tree, &mut out);
    out
}

/// Every path a module's code names from `crate`, `super` or `self`,
/// made absolute (a path from the crate root).
fn references(module: &ModPath, text: &str) -> Vec<ModPath> {
    let absolute = |p: &[String]| -> Option<ModPath> {
        let mut base: ModPath = match p.first().map(String::as_str) {
            Some("crate") => Vec::new(),
            Some("self") | Some("super") => module.clone(),
            _ => return None,
        };
        let mut rest = p;
        if rest[0] == "crate" {
            rest = &rest[1..];
        } else {
            while rest.first().is_some_and(|s| s == "self" || s == "super") {
                if rest[0] == "super" {
                    base.pop()?;
                }
                rest = &rest[1..];
            }
        }
        base.extend(rest.iter().cloned());
        Some(base)
    };
    let mut out = Vec::new();
    // `use` statements, whole (they may span lines and hold groups).
    let mut rest = text;
    while let Some(k) = rest.find("use ") {
        let before = rest[..k].chars().last();
        let after = &rest[k + 4..];
        rest = after;
        if before.is_some_and(is_ident) {
            continue;
        }
        let Some(end) = after.find(';') else { break };
        for p in expand(&after[..end]) {
            if let Some(a) = absolute(&p) {
                out.push(a);
            }
        }
    }
    // Paths in expressions and types: `crate::a::b`, `super::x`.
    let chars: Vec<char> = text.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let start_ok = i == 0 || !(is_ident(chars[i - 1]) || chars[i - 1] == ':');
        if start_ok && is_ident(chars[i]) {
            let mut j = i;
            let mut segs = Vec::new();
            loop {
                let s = j;
                while j < chars.len() && is_ident(chars[j]) {
                    j += 1;
                }
                segs.push(chars[s..j].iter().collect::<String>());
                if j + 2 < chars.len()
                    && chars[j] == ':'
                    && chars[j + 1] == ':'
                    && is_ident(chars[j + 2])
                {
                    j += 2;
                } else {
                    break;
                }
            }
            if segs.len() > 1 && matches!(segs[0].as_str(), "crate" | "super" | "self") {
                if let Some(a) = absolute(&segs) {
                    out.push(a);
                }
            }
            i = j.max(i + 1);
        } else {
            i += 1;
        }
    }
    out
}

/// The `pub use` re-exports of each module: the name and the path it
/// stands for (absolute).
fn reexports(c: &Crate) -> BTreeMap<(ModPath, String), ModPath> {
    let mut map = BTreeMap::new();
    for (m, text) in &c.modules {
        let mut rest = text.as_str();
        while let Some(k) = rest.find("pub use ") {
            let after = &rest[k + 8..];
            rest = after;
            let Some(end) = after.find(';') else { break };
            for p in expand(&after[..end]) {
                let abs: ModPath = match p.first().map(String::as_str) {
                    Some("crate") => p[1..].to_vec(),
                    Some("self") => m.iter().cloned().chain(p[1..].iter().cloned()).collect(),
                    Some("super") => {
                        let mut b = m.clone();
                        b.pop();
                        b.extend(p[1..].iter().cloned());
                        b
                    }
                    // A child module's item (`pub use child::Name`).
                    Some(first) if c.modules.contains_key(&child(m, first)) => {
                        m.iter().cloned().chain(p.iter().cloned()).collect()
                    }
                    _ => continue,
                };
                if let Some(name) = abs.last() {
                    map.insert((m.clone(), name.clone()), abs.clone());
                }
            }
        }
    }
    map
}

fn child(m: &ModPath, name: &str) -> ModPath {
    let mut c = m.clone();
    c.push(name.to_string());
    c
}

/// The module that defines what `path` names: the deepest module on it,
/// then through that module's re-exports.
fn resolve(
    c: &Crate,
    re: &BTreeMap<(ModPath, String), ModPath>,
    path: &ModPath,
    depth: usize,
) -> ModPath {
    let mut m: ModPath = Vec::new();
    let mut k = 0;
    while k < path.len() && c.modules.contains_key(&child(&m, &path[k])) {
        m.push(path[k].clone());
        k += 1;
    }
    if k < path.len() && depth < 8 {
        if let Some(target) = re.get(&(m.clone(), path[k].clone())) {
            if target != path {
                return resolve(c, re, target, depth + 1);
            }
        }
    }
    m
}

/// The cycles among the children of each module, as lists of module
/// paths with an example reference for each edge.
fn cycles(name: &str, c: &Crate) -> Vec<String> {
    let re = reexports(c);
    // parent -> (from child, to child) -> an example.
    let mut edges: BTreeMap<ModPath, BTreeMap<(String, String), String>> = BTreeMap::new();
    for (m, text) in &c.modules {
        for r in references(m, text) {
            let t = resolve(c, &re, &r, 0);
            let l = m.iter().zip(&t).take_while(|(a, b)| a == b).count();
            if l == m.len() || l == t.len() {
                continue;
            }
            let parent: ModPath = m[..l].to_vec();
            edges
                .entry(parent)
                .or_default()
                .entry((m[l].clone(), t[l].clone()))
                .or_insert_with(|| format!("{} names {}", m.join("::"), r.join("::")));
        }
    }
    let mut found = Vec::new();
    for (parent, es) in &edges {
        let nodes: BTreeSet<&String> = es.keys().flat_map(|(a, b)| [a, b]).collect();
        // A cycle exists where some edge a -> b has a path b -> a.
        for ((a, b), why) in es {
            let mut seen = BTreeSet::new();
            let mut stack = vec![b];
            let mut back = None;
            while let Some(x) = stack.pop() {
                if x == a {
                    back = Some(x);
                    break;
                }
                if !seen.insert(x) {
                    continue;
                }
                for ((p, q), _) in es.iter() {
                    if p == x && nodes.contains(q) {
                        stack.push(q);
                    }
                }
            }
            if back.is_some() && a < b {
                // The direct way back if there is one, else the first step
                // of a longer one.
                let back_why = es
                    .get(&(b.clone(), a.clone()))
                    .or_else(|| es.iter().find(|((p, _), _)| p == b).map(|(_, w)| w))
                    .cloned()
                    .unwrap_or_default();
                found.push(format!(
                    "{name}: {} and {} import each other (under '{}'): {why}; {back_why}",
                    a,
                    b,
                    parent.join("::")
                ));
            }
        }
    }
    found
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn no_crate_has_an_import_loop() {
    let mut found = Vec::new();
    for name in ["scene", "ed", "dem", "compare"] {
        let c = load(&root(), name);
        // The reading found the crate's modules (a wrong folder would
        // find none and pass vacuously).
        assert!(c.modules.len() >= 5, "{name}: {} modules", c.modules.len());
        found.extend(cycles(name, &c));
    }
    assert!(found.is_empty(), "import loops:\n{}", found.join("\n"));
}

#[test]
fn a_loop_is_seen() {
    // Two sibling modules naming each other, and a re-export that hides
    // one side: the check must see both loops.
    let mut modules = BTreeMap::new();
    modules.insert(vec![], "pub mod a; pub mod b;".to_string());
    modules.insert(vec!["a".into()], "use crate::b::Thing;".into());
    modules.insert(
        vec!["b".into()],
        "pub use inner::Thing; fn f() { super::a::g() }".into(),
    );
    modules.insert(vec!["b".into(), "inner".into()], "pub struct Thing;".into());
    let c = Crate { modules };
    let found = cycles("test", &c);
    assert_eq!(found.len(), 1, "{found:?}");
    let mut modules = BTreeMap::new();
    modules.insert(vec![], "pub mod h; pub mod s;".to_string());
    modules.insert(vec!["h".into()], "pub use table::T;".into());
    modules.insert(vec!["h".into(), "table".into()], "pub struct T;".into());
    modules.insert(vec!["s".into()], "use crate::h::T;".into());
    let c = Crate { modules };
    // s uses h (through h's re-export of h::table), h does not use s.
    assert!(cycles("test", &c).is_empty());
}

#[test]
fn the_engines_never_depend_on_each_other() {
    for (crate_, other) in [
        ("ed", "dem"),
        ("dem", "ed"),
        ("scene", "ed"),
        ("scene", "dem"),
    ] {
        let manifest = fs::read_to_string(root().join(crate_).join("Cargo.toml")).unwrap();
        let deps = manifest
            .split("\n[")
            .filter(|s| s.starts_with("dependencies") || s.starts_with("dev-dependencies"))
            .collect::<Vec<_>>()
            .join("\n");
        // `ed = ...`, `ed.workspace = true`, `ed={...}`.
        let named = deps.lines().any(|l| {
            l.trim_start()
                .strip_prefix(other)
                .is_some_and(|r| r.starts_with([' ', '=', '.']))
        });
        assert!(!named, "{crate_} depends on {other}");
    }
}
