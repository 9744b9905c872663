//! The house rules of `docs/architecture.md`, checked on the sources: no cycle between the rooms
//! (top-level modules) of any crate, no model importing the scene reader or the run set-up, no
//! source file past the size the rules allow.
//!
//! A room is a crate's top-level module (a file `src/x.rs` or a folder `src/x/`); an import is a
//! `crate::x` path outside comments and test modules. `lib.rs`/`main.rs` only declare and
//! re-export, so they are not rooms.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Every crate's `src` folder.
const CRATES: &[&str] = &[
    "server/engine/src",
    "server/gpu/src",
    "server/service/src",
    "server/validation/src",
    "server/daemon/src",
    "client-sdk/src",
    "proto/src",
    "examples/oceanwave/src",
];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The source without comments and without a trailing `#[cfg(test)] mod tests`.
fn code_of(text: &str) -> String {
    let text = match text.find("#[cfg(test)]\nmod tests") {
        Some(k) => &text[..k],
        None => text,
    };
    text.lines()
        .map(|l| match l.find("//") {
            Some(k) => &l[..k],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The rooms a source names through `crate::`: `crate::x::…` and the top-level names of
/// `crate::{x::…, y}` groups.
fn rooms_named(code: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let ident = |s: &str| -> String { s.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect() };
    let mut rest = code;
    while let Some(k) = rest.find("crate::") {
        let before = rest[..k].chars().last();
        rest = &rest[k + "crate::".len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue; // e.g. `surfzone_crate::`
        }
        if let Some(group) = rest.strip_prefix('{') {
            let mut depth = 0;
            let mut item = String::new();
            for c in group.chars() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        out.insert(ident(item.trim()));
                        item.clear();
                        continue;
                    }
                    _ => {}
                }
                item.push(c);
            }
            out.insert(ident(item.trim()));
        } else {
            out.insert(ident(rest));
        }
    }
    out.retain(|s| !s.is_empty());
    out
}

/// Each room of the crate at `src` and the rooms it imports.
fn room_graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in files {
        let rel = f.strip_prefix(src).expect("inside src");
        let first = rel
            .components()
            .next()
            .expect("a file")
            .as_os_str()
            .to_string_lossy()
            .to_string();
        let room = first.strip_suffix(".rs").unwrap_or(&first).to_string();
        if room == "lib" || room == "main" || f.file_name().is_some_and(|n| n == "tests.rs") {
            continue;
        }
        let text = std::fs::read_to_string(&f).expect("readable source");
        let named = rooms_named(&code_of(&text));
        let entry = graph.entry(room.clone()).or_default();
        entry.extend(named.into_iter().filter(|n| *n != room));
    }
    // Keep only names that are rooms (not items re-exported at the root).
    let rooms: BTreeSet<String> = graph.keys().cloned().collect();
    for deps in graph.values_mut() {
        deps.retain(|d| rooms.contains(d));
    }
    graph
}

/// A cycle of the graph, if it has one.
fn find_cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        g: &BTreeMap<String, BTreeSet<String>>,
        v: &str,
        state: &mut BTreeMap<String, u8>,
        path: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(v.to_string(), 1);
        path.push(v.to_string());
        for w in g.get(v).into_iter().flatten() {
            match state.get(w.as_str()).copied().unwrap_or(0) {
                1 => {
                    let k = path.iter().position(|p| p == w).expect("on the path");
                    let mut c = path[k..].to_vec();
                    c.push(w.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(g, w, state, path) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        path.pop();
        state.insert(v.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for v in graph.keys() {
        if state.get(v.as_str()).copied().unwrap_or(0) == 0
            && let Some(c) = visit(graph, v, &mut state, &mut Vec::new())
        {
            return Some(c);
        }
    }
    None
}

#[test]
fn no_crate_has_a_cycle_between_its_rooms() {
    for c in CRATES {
        let graph = room_graph(&root().join(c));
        if let Some(cycle) = find_cycle(&graph) {
            panic!("{c}: the rooms import each other in a circle: {}", cycle.join(" -> "));
        }
    }
}

#[test]
fn no_model_imports_the_scene_reader_or_the_run_setup() {
    let graph = room_graph(&root().join("server/engine/src"));
    // The engine's rooms that may unpack a scene: the reader itself, the run set-up, and the CPU
    // run that is built from it. Every other room is a model.
    let unpackers = ["scene", "setup", "simulation"];
    for (room, deps) in &graph {
        if unpackers.contains(&room.as_str()) {
            continue;
        }
        for u in unpackers {
            assert!(
                !deps.contains(u),
                "engine model `{room}` imports `{u}` (models take their own definitions)"
            );
        }
    }
    assert!(
        graph.contains_key("sph") && graph.contains_key("zones"),
        "the checker sees the models"
    );
}

#[test]
fn the_checker_finds_a_planted_cycle() {
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    g.insert("a".into(), ["b".to_string()].into());
    g.insert("b".into(), ["c".to_string()].into());
    g.insert("c".into(), ["a".to_string()].into());
    assert_eq!(
        find_cycle(&g),
        Some(vec!["a".into(), "b".into(), "c".into(), "a".into()])
    );
    let named = rooms_named("use crate::{sph::kernel::Kernel, zones};\nlet x = crate::gauges::Probe;");
    assert_eq!(named, ["gauges", "sph", "zones"].map(String::from).into());
}

/// The longest a source file may be (docs/architecture.md: "past ~800 lines, split"), with 5 %
/// over for a file that is one idea; tests and generated code are exempt.
const MAX_LINES: usize = 840;

#[test]
fn no_source_file_is_past_the_size_limit() {
    let mut files = Vec::new();
    for c in CRATES {
        rust_files(&root().join(c), &mut files);
    }
    let mut long = Vec::new();
    for f in files {
        if f.file_name().is_some_and(|n| n == "tests.rs") {
            continue;
        }
        let text = std::fs::read_to_string(&f).expect("readable source");
        let code = match text.find("#[cfg(test)]\nmod tests") {
            Some(k) => &text[..k],
            None => &text[..],
        };
        let n = code.lines().count();
        if n > MAX_LINES {
            long.push(format!(
                "{} ({n} lines)",
                f.strip_prefix(root()).unwrap_or(&f).display()
            ));
        }
    }
    assert!(long.is_empty(), "split these files: {long:?}");
}
