//! No room (a directory of modules) has an import circle: within one directory, the files that
//! use each other through `super::name` form no cycle, so every room has an order in which to
//! read it. Comments and `#[cfg(test)]` modules are not counted: a doc link or a test's
//! `use super::*` is no dependency.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn repo(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// The code of a file without comments and without what follows its first `#[cfg(test)]`
/// (test modules sit at the end of our files).
fn code(text: &str) -> String {
    let text = text.split("#[cfg(test)]").next().unwrap_or("");
    text.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The sibling modules a file uses through `super::`.
fn uses(code: &str, siblings: &BTreeSet<String>, own: &str) -> BTreeSet<String> {
    code.match_indices("super::")
        .filter_map(|(i, _)| {
            let rest = &code[i + "super::".len()..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            (siblings.contains(&name) && name != own).then_some(name)
        })
        .collect()
}

/// One cycle of the graph, if there is any (depth-first, with the path kept).
fn find_cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        u: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(k) = path.iter().position(|p| p == u) {
            let mut c = path[k..].to_vec();
            c.push(u.to_string());
            return Some(c);
        }
        if done.contains(u) {
            return None;
        }
        path.push(u.to_string());
        for v in graph.get(u).into_iter().flatten() {
            if let Some(c) = visit(v, graph, path, done) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(u.to_string());
        None
    }
    let mut done = BTreeSet::new();
    graph
        .keys()
        .find_map(|u| visit(u, graph, &mut Vec::new(), &mut done))
}

fn rooms(dir: &Path, out: &mut Vec<PathBuf>) {
    out.push(dir.to_path_buf());
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rooms(&p, out);
        }
    }
}

#[test]
fn no_room_has_an_import_circle() {
    let mut dirs = Vec::new();
    for root in ["src", "runtime/src", "runtime-c/src", "python/src"] {
        if repo(root).is_dir() {
            rooms(&repo(root), &mut dirs);
        }
    }
    let mut circles = Vec::new();
    for dir in &dirs {
        let files: Vec<PathBuf> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "rs"))
            .filter(|p| p.file_stem().is_some_and(|s| s != "mod" && s != "lib"))
            .collect();
        let siblings: BTreeSet<String> = files
            .iter()
            .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
            .collect();
        let graph: BTreeMap<String, BTreeSet<String>> = files
            .iter()
            .map(|p| {
                let own = p.file_stem().unwrap().to_string_lossy().into_owned();
                let text = std::fs::read_to_string(p).unwrap();
                let deps = uses(&code(&text), &siblings, &own);
                (own, deps)
            })
            .collect();
        if let Some(c) = find_cycle(&graph) {
            circles.push(format!("{}: {}", dir.display(), c.join(" → ")));
        }
    }
    assert!(circles.is_empty(), "import circles: {circles:#?}");
}

/// The check finds a circle where there is one.
#[test]
fn a_circle_is_found() {
    let siblings: BTreeSet<String> = ["a", "b", "c"].iter().map(|s| s.to_string()).collect();
    let graph: BTreeMap<String, BTreeSet<String>> = [
        ("a", "use super::b::X; // super::c in a comment"),
        ("b", "use super::c::Y;"),
        (
            "c",
            "fn f() { super::a::g() }\n#[cfg(test)]\nmod t { use super::b::*; }",
        ),
    ]
    .iter()
    .map(|(n, t)| (n.to_string(), uses(&code(t), &siblings, n)))
    .collect();
    assert_eq!(graph["a"].len(), 1, "comments are not uses");
    let c = find_cycle(&graph).expect("a → b → c → a");
    assert_eq!(c.first(), c.last());
    assert_eq!(c.len(), 4);
    let mut acyclic = graph.clone();
    acyclic.get_mut("c").unwrap().clear();
    assert!(find_cycle(&acyclic).is_none());
}
