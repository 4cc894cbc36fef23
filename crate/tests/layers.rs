//! The crate's layering, checked on its source: each top-level module is a layer, a file may
//! import only from its own layer or the layers below it, and no two files import each other,
//! directly or round a longer circle (within the library and within the `pushwork` binary).
#![cfg(not(target_arch = "wasm32"))]

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A module path, e.g. ["sim", "world"].
type Module = Vec<String>;
/// Each file's module and the modules it imports.
type Graph = BTreeMap<Module, BTreeSet<Module>>;

/// The library's layers, lowest first (`lib.rs` declares them and is exempt).
const LAYERS: [&str; 12] =
    ["error", "math", "palette", "sim", "task", "env", "rl", "io", "eval", "train", "grid", "web"];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The code of a file without comments and without its `#[cfg(test)]` module.
fn code(text: &str) -> String {
    let text = match text.find("#[cfg(test)]\nmod tests") {
        Some(i) => &text[..i],
        None => text,
    };
    text.lines().map(|l| l.find("//").map_or(l, |i| &l[..i])).collect::<Vec<_>>().join("\n")
}

/// Module path of a file relative to `root` (`sim/world.rs` -> ["sim", "world"], `sim/mod.rs` ->
/// ["sim"]).
fn module_of(root: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(root).unwrap();
    let mut parts: Vec<String> = rel.iter().map(|s| s.to_string_lossy().into_owned()).collect();
    let last = parts.pop().unwrap();
    let stem = last.trim_end_matches(".rs").to_string();
    if stem != "mod" && stem != "lib" && stem != "main" {
        parts.push(stem);
    }
    parts
}

/// The paths that start at `at`: `a::b::c` gives [["a", "b", "c"]], and a group
/// `a::{b::c, d}` gives [["a", "b", "c"], ["a", "d"]].
fn paths_after(code: &str, at: usize) -> Vec<Vec<String>> {
    let mut prefix = vec![];
    let mut rest = &code[at..];
    loop {
        if let Some(group) = rest.strip_prefix('{') {
            // Split the group's top-level items and read each as a path of its own.
            let (mut depth, mut end) = (1, group.len());
            for (i, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    _ => {}
                }
                if depth == 0 {
                    end = i;
                    break;
                }
            }
            let inner = &group[..end];
            let (mut items, mut depth, mut start) = (vec![], 0, 0);
            for (i, c) in inner.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        items.push(start);
                        start = i + 1;
                    }
                    _ => {}
                }
            }
            items.push(start);
            let offset = code.len() - group.len();
            return items
                .into_iter()
                .flat_map(|s| {
                    let skip = inner[s..].len() - inner[s..].trim_start().len();
                    paths_after(code, offset + s + skip)
                })
                .map(|p| prefix.iter().cloned().chain(p).collect())
                .collect();
        }
        let ident: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        if ident.is_empty() {
            break;
        }
        rest = &rest[ident.len()..];
        prefix.push(ident);
        if let Some(r) = rest.strip_prefix("::") {
            rest = r;
        } else {
            break;
        }
    }
    vec![prefix]
}

/// Resolves a module path to the file that defines it: the longest prefix that is a file.
fn resolve(files: &BTreeMap<Vec<String>, PathBuf>, path: &[String]) -> Option<Vec<String>> {
    (0..=path.len()).rev().map(|n| path[..n].to_vec()).find(|p| files.contains_key(p))
}

/// The file-level import edges of the files under `root`.
fn edges(root: &Path) -> Graph {
    let mut list = vec![];
    rust_files(root, &mut list);
    let files: BTreeMap<Vec<String>, PathBuf> =
        list.iter().map(|f| (module_of(root, f), f.clone())).collect();
    let mut graph = Graph::new();
    for (module, file) in &files {
        let code = code(&std::fs::read_to_string(file).unwrap());
        // `self::` is this module, `super::` its parent (for `a/mod.rs` and `a/b.rs` alike).
        let parent = &module[..module.len().saturating_sub(1)];
        // Children declared by `mod x;` (declarations are structure, not imports).
        let children: BTreeSet<String> = code
            .lines()
            .filter_map(|l| {
                let l = l.trim().trim_start_matches("pub ");
                l.strip_prefix("mod ").and_then(|r| r.strip_suffix(';')).map(str::to_string)
            })
            .collect();
        let mut targets = BTreeSet::new();
        for (i, _) in code.match_indices("::") {
            let before: String =
                code[..i].chars().rev().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            let head: String = before.chars().rev().collect();
            let start = i - head.len();
            if start > 0 && code[..start].ends_with("::") {
                continue; // the middle of a longer path
            }
            let base: Vec<String> = match head.as_str() {
                "crate" => vec![],
                "self" => module.clone(),
                "super" => parent.to_vec(),
                h if children.contains(h) => {
                    module.iter().cloned().chain(std::iter::once(h.to_string())).collect()
                }
                _ => continue,
            };
            for tail in paths_after(&code, i + 2) {
                let full: Vec<String> = base.iter().cloned().chain(tail).collect();
                if let Some(t) = resolve(&files, &full) {
                    if t != *module && !t.is_empty() {
                        targets.insert(t);
                    }
                }
            }
        }
        graph.insert(module.clone(), targets);
    }
    graph
}

/// A circle in the graph, if there is one.
fn find_cycle(graph: &Graph) -> Option<Vec<Vec<String>>> {
    fn visit(
        n: &Vec<String>,
        graph: &Graph,
        state: &mut BTreeMap<Vec<String>, u8>,
        stack: &mut Vec<Vec<String>>,
    ) -> Option<Vec<Vec<String>>> {
        match state.get(n) {
            Some(2) => return None,
            Some(1) => {
                let i = stack.iter().position(|s| s == n).unwrap();
                let mut c = stack[i..].to_vec();
                c.push(n.clone());
                return Some(c);
            }
            _ => {}
        }
        state.insert(n.clone(), 1);
        stack.push(n.clone());
        for m in graph.get(n).into_iter().flatten() {
            if let Some(c) = visit(m, graph, state, stack) {
                return Some(c);
            }
        }
        stack.pop();
        state.insert(n.clone(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in graph.keys() {
        if let Some(c) = visit(n, graph, &mut state, &mut vec![]) {
            return Some(c);
        }
    }
    None
}

fn show(c: &[Vec<String>]) -> String {
    c.iter()
        .map(|m| if m.is_empty() { "<root>".into() } else { m.join("::") })
        .collect::<Vec<_>>()
        .join(" -> ")
}

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// The imports of library files that go up the layers.
fn upward_imports(graph: &Graph) -> Vec<String> {
    let layer = |m: &[String]| m.first().and_then(|l| LAYERS.iter().position(|x| x == l));
    let mut bad = vec![];
    for (from, targets) in graph {
        if from.is_empty() || from[0] == "bin" {
            continue;
        }
        let lf =
            layer(from).unwrap_or_else(|| panic!("{} is in no layer: add it to LAYERS", from.join("::")));
        for t in targets {
            if let Some(lt) = layer(t) {
                if lt > lf {
                    bad.push(format!(
                        "{} imports {} (layer {} above {})",
                        from.join("::"),
                        t.join("::"),
                        LAYERS[lt],
                        LAYERS[lf]
                    ));
                }
            }
        }
    }
    bad
}

#[test]
fn every_import_points_down_the_layers() {
    let graph = edges(&src());
    let bad = upward_imports(&graph);
    assert!(bad.is_empty(), "imports that go up the layers:\n{}", bad.join("\n"));
}

#[test]
fn no_import_circles_in_the_library_or_the_binary() {
    let graph = edges(&src());
    let lib: BTreeMap<_, _> = graph
        .iter()
        .filter(|(k, _)| k.first().is_none_or(|h| h != "bin"))
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect();
    // lib.rs declares every layer and re-exports from them: structure, not an import.
    let mut lib = lib;
    lib.remove(&Vec::<String>::new());
    if let Some(c) = find_cycle(&lib) {
        panic!("import circle in the library: {}", show(&c));
    }
    let bin: BTreeMap<_, _> =
        graph.into_iter().filter(|(k, _)| k.first().is_some_and(|h| h == "bin")).collect();
    if let Some(c) = find_cycle(&bin) {
        panic!("import circle in the binary: {}", show(&c));
    }
}

#[test]
fn the_checker_sees_a_circle_and_an_upward_import() {
    // The checker itself, on a scratch tree: a -> b -> a is a circle, and task importing train is
    // an upward import.
    let dir = std::env::temp_dir().join(format!("pushwork-layers-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("task")).unwrap();
    std::fs::write(dir.join("task/mod.rs"), "pub mod a;\npub mod b;\n").unwrap();
    std::fs::write(dir.join("task/a.rs"), "use crate::{task::b::X, train::Recipe};\n").unwrap();
    std::fs::write(dir.join("task/b.rs"), "use crate::task::a::Y;\n").unwrap();
    std::fs::create_dir_all(dir.join("train")).unwrap();
    std::fs::write(dir.join("train/mod.rs"), "pub struct Recipe;\n").unwrap();
    let graph = edges(&dir);
    let cycle = find_cycle(&graph).expect("a circle");
    assert!(show(&cycle).contains("task::a") && show(&cycle).contains("task::b"), "{}", show(&cycle));
    let up = upward_imports(&graph);
    assert_eq!(up.len(), 1, "{up:?}");
    assert!(up[0].starts_with("task::a imports train"), "{up:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
