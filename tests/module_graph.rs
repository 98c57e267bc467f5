//! The library's modules depend on each other along the data flow only. This test reads every
//! source file of the library, resolves the module paths it names (`crate::a::b`, `super::b`,
//! `use crate::{a, b::c}`), and fails on any import cycle between top-level modules, or
//! between the sub-modules of one folder module, printing the cycle and a file behind each
//! step of it.
//!
//! Test modules (from a file's `#[cfg(test)]` on, and a folder's `tests.rs`) are left out: a
//! test may use anything.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("readable source tree") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The module path of a source file: `a.rs` and `a/mod.rs` are `[a]`, `a/b.rs` is `[a, b]`.
fn module_path(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).expect("inside src");
    let mut parts: Vec<String> = rel.components().map(|c| c.as_os_str().to_string_lossy().into_owned()).collect();
    let last = parts.pop().expect("a file name");
    let stem = last.strip_suffix(".rs").unwrap_or(&last).to_string();
    if stem != "mod" {
        parts.push(stem);
    }
    parts
}

/// The code of a file without comments and without its test modules.
fn code_of(text: &str) -> String {
    let mut out = String::new();
    for line in text.lines() {
        if line.trim_start().starts_with("#[cfg(test)]") {
            break;
        }
        out.push_str(line.split("//").next().unwrap_or(""));
        out.push('\n');
    }
    out
}

/// The first segments of every path after `prefix` in `code`, expanding one `{…}` group:
/// `crate::{a, b::c}` gives `[a]` and `[b, c]`.
fn paths_after(code: &str, prefix: &str) -> Vec<Vec<String>> {
    let ident = |s: &str| -> Vec<String> {
        s.split("::")
            .map(|p| p.trim().chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect::<String>())
            .take_while(|p| !p.is_empty())
            .take(2)
            .collect()
    };
    let mut out = Vec::new();
    let mut at = 0;
    while let Some(i) = code[at..].find(prefix) {
        let before = &code[..at + i];
        at += i + prefix.len();
        let rest = &code[at..];
        // `prefix` must start a path: not the tail of a longer name or of a longer path
        if before.ends_with("::") || before.chars().next_back().is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        if let Some(group) = rest.strip_prefix('{') {
            // items at the group's top level, split at commas outside inner braces
            let mut depth = 0;
            let mut item = String::new();
            for c in group.chars() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        out.push(ident(&item));
                        item.clear();
                        continue;
                    }
                    _ => {}
                }
                item.push(c);
            }
            out.push(ident(&item));
        } else {
            out.push(ident(rest));
        }
    }
    out.retain(|p| !p.is_empty());
    out
}

/// Absolute module paths named in the code of the module at `here`.
fn references(code: &str, here: &[String]) -> Vec<Vec<String>> {
    let mut out = paths_after(code, "crate::");
    // `super::super::x` from `[a, b, c]` is `[a, x]`
    for depth in (1..=3).rev() {
        let prefix = "super::".repeat(depth);
        for p in paths_after(code, &prefix) {
            if p.first().is_some_and(|s| s == "super") || here.len() < depth {
                continue;
            }
            let mut abs = here[..here.len() - depth].to_vec();
            abs.extend(p);
            abs.truncate(2);
            out.push(abs);
        }
    }
    out
}

type Graph = BTreeMap<String, BTreeMap<String, String>>;

/// A cycle in `graph`, as its nodes with the first repeated at the end.
fn find_cycle(graph: &Graph) -> Option<Vec<String>> {
    fn visit(m: &str, g: &Graph, state: &mut BTreeMap<String, u8>, stack: &mut Vec<String>) -> Option<Vec<String>> {
        state.insert(m.to_string(), 1);
        stack.push(m.to_string());
        for n in g.get(m).into_iter().flat_map(BTreeMap::keys) {
            match state.get(n.as_str()).copied().unwrap_or(0) {
                1 => {
                    let start = stack.iter().position(|s| s == n).unwrap_or(0);
                    let mut cycle = stack[start..].to_vec();
                    cycle.push(n.clone());
                    return Some(cycle);
                }
                0 => {
                    if let Some(c) = visit(n, g, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(m.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for m in graph.keys() {
        if state.get(m.as_str()).copied().unwrap_or(0) == 0
            && let Some(c) = visit(m, graph, &mut state, &mut Vec::new())
        {
            return Some(c);
        }
    }
    None
}

fn explain(cycle: &[String], graph: &Graph) -> String {
    cycle
        .windows(2)
        .map(|w| format!("{} -> {} (in {})", w[0], w[1], graph[&w[0]][&w[1]]))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The import graphs of the library in `src`: between top-level modules, and within each
/// folder module between its children (keyed `parent::child`).
fn graphs(src: &Path) -> (Graph, BTreeMap<String, Graph>) {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    files.sort();
    let modules: Vec<(PathBuf, Vec<String>)> = files
        .into_iter()
        .map(|f| {
            let m = module_path(src, &f);
            (f, m)
        })
        // the binary and its command-line layer are not the library; a folder's `tests.rs`
        // is its test module (declared under `#[cfg(test)]`)
        .filter(|(_, m)| !m.is_empty() && m[0] != "lib" && m[0] != "main" && m[0] != "cli")
        .filter(|(_, m)| m.last().is_none_or(|l| l != "tests"))
        .collect();
    let known: BTreeSet<Vec<String>> =
        modules.iter().flat_map(|(_, m)| (1..=m.len().min(2)).map(|k| m[..k].to_vec())).collect();
    let mut top = Graph::new();
    let mut inner: BTreeMap<String, Graph> = BTreeMap::new();
    for (file, here) in &modules {
        let text = std::fs::read_to_string(file).expect("readable");
        let rel = file.strip_prefix(src).expect("inside src").display().to_string();
        top.entry(here[0].clone()).or_default();
        for target in references(&code_of(&text), here) {
            if !known.contains(&target[..1]) {
                continue;
            }
            if target[0] != here[0] {
                top.entry(here[0].clone()).or_default().entry(target[0].clone()).or_insert_with(|| rel.clone());
            } else if here.len() >= 2 && target.len() >= 2 && here[1] != target[1] && known.contains(&target[..2]) {
                inner
                    .entry(here[0].clone())
                    .or_default()
                    .entry(here[1].clone())
                    .or_default()
                    .entry(target[1].clone())
                    .or_insert_with(|| rel.clone());
            }
        }
    }
    (top, inner)
}

#[test]
fn modules_import_each_other_in_no_cycle() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let (top, inner) = graphs(&src);
    for m in ["geometry", "threat", "scenario", "planner", "sim", "mission", "verify"] {
        assert!(top.contains_key(m), "the source tree was read: {m} is missing from {:?}", top.keys());
    }
    if let Some(c) = find_cycle(&top) {
        panic!("top-level modules import each other in a cycle: {}", explain(&c, &top));
    }
    for (parent, g) in &inner {
        if let Some(c) = find_cycle(g) {
            panic!("the sub-modules of {parent} import each other in a cycle: {}", explain(&c, g));
        }
    }
}

#[test]
fn the_scanner_sees_every_kind_of_path() {
    let here = vec!["planner".to_string(), "through_out".to_string()];
    let code = code_of(
        "use crate::{sim::Run, geometry::{Vec2, Aabb}};\nlet x = crate::planner::f(); // crate::nothing\n\
         use super::global::Route;\nuse super::super::threat::Circle;\nlet y = my_crate::geo::x;\n\
         #[cfg(test)]\nmod tests { use crate::verify; }",
    );
    let mut got = references(&code, &here);
    got.sort();
    let want: Vec<Vec<String>> = [
        vec!["geometry"],
        vec!["planner", "f"],
        vec!["planner", "global"],
        vec!["sim", "Run"],
        vec!["threat", "Circle"],
    ]
    .iter()
    .map(|p| p.iter().map(|s| s.to_string()).collect())
    .collect();
    assert_eq!(got, want);
}

#[test]
fn the_cycle_finder_finds_a_planted_cycle() {
    let mut g = Graph::new();
    let edge = |g: &mut Graph, a: &str, b: &str| {
        g.entry(a.into()).or_default().insert(b.into(), format!("{a}.rs"));
    };
    edge(&mut g, "mission", "planner");
    edge(&mut g, "planner", "geometry");
    assert_eq!(find_cycle(&g), None);
    edge(&mut g, "geometry", "mission");
    let c = find_cycle(&g).expect("a cycle");
    assert_eq!(c.first(), c.last());
    assert_eq!(c.len(), 4, "{c:?}");
}
