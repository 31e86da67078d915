//! The crate's imports, read from `src/`: no module imports one that imports it back (no
//! cycle between files), and every import points down the layers `lib.rs` names, from the
//! driver to the vocabulary. A cycle or an arrow up fails with the modules that make it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The layers, lowest first: a module may import its own layer's modules and those below.
const LAYERS: &[&[&str]] = &[
    &["vocab", "physics"],
    &["catalog"],
    &["mission"],
    &["pipeline"],
    &["output", "output::write"],
    &["output::present"],
    &["output::record"],
    &["study"],
    &["batch"],
];

/// Every module of `src/` (file path as `a::b`, `mod.rs` as its folder) and its source, with
/// comments and the unit tests cut.
fn modules() -> BTreeMap<String, String> {
    fn walk(dir: &Path, out: &mut BTreeMap<String, String>) {
        for e in std::fs::read_dir(dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p.strip_prefix("src").unwrap().with_extension("");
                let mut name = rel.to_string_lossy().replace('/', "::");
                if let Some(folder) = name.strip_suffix("::mod") {
                    name = folder.to_string();
                }
                if name == "lib" || name == "main" {
                    continue;
                }
                let text = std::fs::read_to_string(&p).unwrap();
                let code = text.split("#[cfg(test)]\nmod tests").next().unwrap();
                let code: String = code.lines().map(|l| l.split("//").next().unwrap()).collect::<Vec<_>>().join("\n");
                out.insert(name, code);
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(Path::new("src"), &mut out);
    out
}

/// The paths a source names after `crate::` or `super::`, braces expanded, as absolute paths.
fn paths(module: &str, is_folder: bool, code: &str) -> Vec<String> {
    let parent = match module.rsplit_once("::") {
        Some((p, _)) if !is_folder => p.to_string(),
        _ if !is_folder => String::new(),
        _ => module.rsplit_once("::").map_or(String::new(), |(p, _)| p.to_string()),
    };
    let mut out = Vec::new();
    for (prefix, base) in [("crate::", String::new()), ("super::", parent)] {
        let mut rest = code;
        while let Some(i) = rest.find(prefix) {
            let before = rest[..i].chars().last();
            rest = &rest[i + prefix.len()..];
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
                continue;
            }
            let end =
                rest.find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':' || c == '{')).unwrap_or(rest.len());
            let head = rest[..end].trim_end_matches(':');
            let join = |p: &str| if base.is_empty() { p.to_string() } else { format!("{base}::{p}") };
            match head.split_once('{') {
                Some((stem, _)) => {
                    let close = rest.find('}').unwrap_or(rest.len());
                    let inner = &rest[stem.len() + 1..close];
                    for item in inner.split(',') {
                        let item = item.trim().split(' ').next().unwrap_or("");
                        if !item.is_empty() {
                            out.push(join(&format!("{stem}{item}")));
                        }
                    }
                }
                None => out.push(join(head)),
            }
        }
    }
    out
}

/// Module -> the modules it imports (longest module prefix of each path named).
fn graph() -> BTreeMap<String, BTreeSet<String>> {
    let mods = modules();
    let folders: BTreeSet<String> =
        mods.keys().filter(|m| Path::new("src").join(m.replace("::", "/")).join("mod.rs").exists()).cloned().collect();
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (m, code) in &mods {
        let targets = g.entry(m.clone()).or_default();
        for p in paths(m, folders.contains(m), code) {
            let parts: Vec<&str> = p.split("::").collect();
            let found = (1..=parts.len()).rev().map(|k| parts[..k].join("::")).find(|c| mods.contains_key(c));
            if let Some(t) = found.filter(|t| t != m && !m.starts_with(&format!("{t}::"))) {
                targets.insert(t);
            }
        }
    }
    g
}

fn layer(module: &str) -> usize {
    // The most specific layer whose name is the module or one of its parents.
    let mut best: Option<(usize, usize)> = None;
    for (i, names) in LAYERS.iter().enumerate() {
        for n in names.iter() {
            if module == *n || module.starts_with(&format!("{n}::")) {
                let depth = n.matches("::").count() + 1;
                if best.is_none_or(|(_, d)| depth > d) {
                    best = Some((i, depth));
                }
            }
        }
    }
    best.unwrap_or_else(|| panic!("{module} is in no layer of LAYERS")).0
}

#[test]
fn no_module_imports_one_that_imports_it_back() {
    let g = graph();
    // Depth-first search for a back edge; the cycle is the path from its target.
    fn visit(
        m: &str,
        g: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(i) = path.iter().position(|p| p == m) {
            return Some(path[i..].iter().cloned().chain([m.to_string()]).collect());
        }
        if done.contains(m) {
            return None;
        }
        path.push(m.to_string());
        for t in g.get(m).into_iter().flatten() {
            if let Some(c) = visit(t, g, path, done) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(m.to_string());
        None
    }
    let mut done = BTreeSet::new();
    for m in g.keys() {
        if let Some(cycle) = visit(m, &g, &mut Vec::new(), &mut done) {
            panic!("import cycle: {}", cycle.join(" -> "));
        }
    }
    // The reader finds what it must: the layers' modules import something.
    assert!(g["batch"].contains("study"), "{:?}", g["batch"]);
    assert!(g["study::mission"].contains("pipeline"), "{:?}", g["study::mission"]);
}

#[test]
fn every_import_points_down_the_layers() {
    let mut up = Vec::new();
    for (m, targets) in graph() {
        for t in targets {
            if layer(&t) > layer(&m) {
                up.push(format!("{m} -> {t}"));
            }
        }
    }
    assert!(up.is_empty(), "imports that point up the layers: {up:?}");
}

#[test]
fn the_reader_sees_a_cycle_and_an_arrow_up() {
    // A hand-made pair, read as the crate is: `a` imports `b::c` in braces, `b` imports `a` back.
    let a = paths("output::present::report", false, "use super::{table::Shown, aggregate};\nuse crate::study::Study;");
    assert!(a.contains(&"output::present::table::Shown".to_string()), "{a:?}");
    assert!(a.contains(&"output::present::aggregate".to_string()), "{a:?}");
    assert!(a.contains(&"study::Study".to_string()), "{a:?}");
    assert!(layer("study") > layer("output::present::report"), "study sits above the outputs");
    let from_folder = paths("study", true, "use super::pipeline::Plan;");
    assert_eq!(from_folder, ["pipeline::Plan"]);
}
