//! The module graph (ARCHITECTURE.md §1): read from the `crate::` paths in `src/` (the
//! application) and `core/src/` (the core, whose crate cannot name the application's modules
//! at all), it has no cycle; nor do the files inside a module, read from their `super::` and
//! `crate::` paths, form a cycle.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use crate::repo;

/// The two crates' source folders: the application's, then the core's.
const SOURCES: [&str; 2] = ["src", "core/src"];

/// Modules of the application, above the core (the tokio sweep runner, figures, the replay
/// viewer, the command line).
const APPLICATION: [&str; 4] = ["runner", "plot", "view", "cli"];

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
    let mut modules: BTreeMap<String, std::path::PathBuf> = BTreeMap::new();
    for src in SOURCES.map(|s| repo().join(s)) {
        for e in std::fs::read_dir(&src).expect("a source folder") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                modules.insert(p.file_name().unwrap().to_string_lossy().into_owned(), p);
            }
        }
    }
    let mut graph = BTreeMap::new();
    for (m, dir) in &modules {
        let mut files = Vec::new();
        rust_files(dir, &mut files);
        let mut deps = BTreeSet::new();
        for f in files {
            let text = std::fs::read_to_string(&f).expect("readable source");
            deps.extend(
                named_after(&text, "crate::")
                    .into_iter()
                    .filter(|n| modules.contains_key(*n) && n != m)
                    .map(String::from),
            );
        }
        graph.insert(m.clone(), deps);
    }
    graph
}

/// What is left of `graph` once every node that depends on nothing left is taken away
/// (Kahn's algorithm): empty exactly when the graph has no cycle.
fn in_cycles(graph: &BTreeMap<String, BTreeSet<String>>) -> BTreeMap<String, BTreeSet<String>> {
    let mut left = graph.clone();
    while let Some(leaf) = left.iter().find(|(_, d)| d.is_empty()).map(|(m, _)| m.clone()) {
        left.remove(&leaf);
        left.values_mut().for_each(|d| {
            d.remove(&leaf);
        });
    }
    left
}

#[test]
fn the_module_graph_has_no_cycle() {
    let graph = module_graph();
    assert!(
        graph.len() >= 10 && graph["sim"].contains("engine"),
        "graph not read: {graph:?}"
    );
    let left = in_cycles(&graph);
    assert!(
        left.is_empty(),
        "modules in a cycle (with what they still use): {left:?}"
    );
}

/// The names a path names right after `at` in `text`: `x` of `x::…`, or each of a `{a, b}`.
fn named_after<'t>(text: &'t str, at: &str) -> Vec<&'t str> {
    let mut out = Vec::new();
    for (i, _) in text.match_indices(at) {
        if text[..i].ends_with("super::") {
            continue; // super::super:: reaches past the folder
        }
        let rest = &text[i + at.len()..];
        let word = |s: &'t str| {
            s.trim()
                .split(|c: char| !c.is_alphanumeric() && c != '_')
                .next()
                .unwrap_or("")
        };
        if let Some(group) = rest.strip_prefix('{') {
            let group = &group[..group.find('}').unwrap_or(group.len())];
            out.extend(group.split(',').map(word));
        } else {
            out.push(word(rest));
        }
    }
    out
}

/// Each file of `src/` and `core/src/` (a folder's mod.rs stands for the folder) with the files of its own
/// folder it names through `super::` or `crate::…::` paths, tests apart. A mod.rs and the
/// files it declares are one unit (Rust keeps a module's own items in its mod.rs), so the
/// edges between a folder and its files are not counted; between siblings, every one is.
fn file_graph() -> BTreeMap<String, BTreeSet<String>> {
    let mut graph = BTreeMap::new();
    for src in SOURCES.map(|s| repo().join(s)) {
        file_graph_of(&src, &mut graph);
    }
    graph
}

/// [`file_graph`] of one crate's source folder `src`, into `graph`.
fn file_graph_of(src: &Path, graph: &mut BTreeMap<String, BTreeSet<String>>) {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let key = |p: &Path| {
        p.strip_prefix(src)
            .unwrap()
            .with_extension("")
            .to_string_lossy()
            .into_owned()
    };
    for f in files {
        let stem = f.file_stem().unwrap().to_string_lossy().into_owned();
        if stem == "lib" || stem == "main" {
            continue;
        }
        // The node, and the folder whose other modules are its siblings.
        let (node, folder) = if stem == "mod" {
            let dir = f.parent().unwrap();
            (key(dir), dir.parent().unwrap().to_path_buf())
        } else {
            (key(&f), f.parent().unwrap().to_path_buf())
        };
        let text = std::fs::read_to_string(&f).expect("readable source");
        let text = &text[..text.find("#[cfg(test)]").unwrap_or(text.len())];
        let crate_path = folder
            .strip_prefix(src)
            .unwrap()
            .to_string_lossy()
            .replace('/', "::");
        let prefix = if crate_path.is_empty() {
            "crate::".to_string()
        } else {
            format!("crate::{crate_path}::")
        };
        let mut deps = BTreeSet::new();
        for name in named_after(text, "super::")
            .into_iter()
            .chain(named_after(text, &prefix))
        {
            let sibling = folder.join(name);
            if (sibling.with_extension("rs").is_file() || sibling.join("mod.rs").is_file())
                && key(&sibling) != node
            {
                deps.insert(key(&sibling));
            }
        }
        graph.insert(node, deps);
    }
}

#[test]
fn no_files_of_a_module_use_each_other_in_a_cycle() {
    let graph = file_graph();
    assert!(
        graph.len() >= 60 && graph["sim/planning"].contains("sim/payload"),
        "graph not read: {graph:?}"
    );
    let left = in_cycles(&graph);
    assert!(
        left.is_empty(),
        "files in a cycle (with the siblings they still use): {left:?}"
    );
}

#[test]
fn the_application_is_the_top_crate_and_the_rest_is_the_core() {
    // The core crate cannot name the application's modules (the compiler refuses); this
    // keeps the list above, and the folders, saying which is which.
    let top: BTreeSet<String> = std::fs::read_dir(repo().join("src"))
        .expect("src/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.is_dir())
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    let listed: BTreeSet<String> = APPLICATION.iter().map(|s| s.to_string()).collect();
    assert_eq!(top, listed);
}

/// The longest a source file may be, tests apart: past it, a file glues several concepts.
const MAX_LINES: usize = 600;

#[test]
fn no_source_file_is_over_600_lines_tests_apart() {
    let mut files = Vec::new();
    for src in SOURCES.map(|s| repo().join(s)) {
        rust_files(&src, &mut files);
    }
    assert!(files.len() > 60, "files not read: {}", files.len());
    let long: Vec<String> = files
        .iter()
        .filter_map(|f| {
            let text = std::fs::read_to_string(f).expect("readable source");
            let code = &text[..text.find("#[cfg(test)]\nmod tests").unwrap_or(text.len())];
            let n = code.lines().count();
            (n > MAX_LINES).then(|| format!("{} ({n} lines)", f.display()))
        })
        .collect();
    assert!(
        long.is_empty(),
        "over {MAX_LINES} lines before the tests: {long:?}"
    );
}
