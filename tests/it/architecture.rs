//! The module graph (ARCHITECTURE.md §1): read from the `crate::` paths in `src/`, it has no
//! cycle, and the simulation core never reaches up into the application.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use crate::repo;

/// Modules of the application, above the core (files, runs into folders, sweeps, figures,
/// the command line).
const APPLICATION: [&str; 6] = ["output", "app", "sweep", "plot", "view", "cli"];

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).expect("readable source folder") {
        let p = e.expect("entry").path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The top-level modules each top-level module names (`crate::m` or `use crate::{m, ..}`).
fn module_graph() -> BTreeMap<String, BTreeSet<String>> {
    let src = repo().join("src");
    let mut modules: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for e in std::fs::read_dir(&src).expect("src/") {
        let p = e.expect("entry").path();
        if p.is_dir() {
            modules.insert(
                p.file_name().unwrap().to_string_lossy().into_owned(),
                BTreeSet::new(),
            );
        }
    }
    let names: BTreeSet<String> = modules.keys().cloned().collect();
    for (m, deps) in modules.iter_mut() {
        let mut files = Vec::new();
        rust_files(&src.join(m), &mut files);
        for f in files {
            let text = std::fs::read_to_string(&f).expect("readable source");
            for (i, _) in text.match_indices("crate::") {
                let rest = &text[i + "crate::".len()..];
                let named: Vec<&str> = if let Some(group) = rest.strip_prefix('{') {
                    let group = &group[..group.find('}').unwrap_or(group.len())];
                    group
                        .split(',')
                        .map(|s| s.trim().split("::").next().unwrap_or(""))
                        .collect()
                } else {
                    vec![
                        rest.split(|c: char| !c.is_alphanumeric() && c != '_')
                            .next()
                            .unwrap_or(""),
                    ]
                };
                deps.extend(
                    named
                        .into_iter()
                        .filter(|n| names.contains(*n) && *n != m)
                        .map(String::from),
                );
            }
        }
    }
    modules
}

#[test]
fn the_module_graph_has_no_cycle() {
    let graph = module_graph();
    assert!(
        graph.len() >= 10 && graph["sim"].contains("engine"),
        "graph not read: {graph:?}"
    );
    // Kahn's algorithm: repeatedly remove modules that depend on nothing left.
    let mut left = graph.clone();
    while let Some(leaf) = left.iter().find(|(_, d)| d.is_empty()).map(|(m, _)| m.clone()) {
        left.remove(&leaf);
        left.values_mut().for_each(|d| {
            d.remove(&leaf);
        });
    }
    assert!(
        left.is_empty(),
        "modules in a cycle (with what they still use): {left:?}"
    );
}

#[test]
fn the_core_does_not_reach_into_the_application() {
    for (m, deps) in module_graph() {
        if APPLICATION.contains(&m.as_str()) {
            continue;
        }
        let up: Vec<&String> = deps
            .iter()
            .filter(|d| APPLICATION.contains(&d.as_str()))
            .collect();
        assert!(up.is_empty(), "core module `{m}` uses {up:?}");
    }
}
