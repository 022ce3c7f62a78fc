//! The runtime's modules import one way: each top-level module of `runtime/src` uses only the
//! modules below it in [`LAYERS`], so no import cycle can form, and ARCHITECTURE.md states the
//! same order. The generated models use nothing of the runtime but `equations`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The top-level modules of `runtime/src`, from the bottom up: each may import those before it.
const LAYERS: [&str; 18] = [
    "base",
    "error",
    "equations",
    "solve",
    "signal",
    "scenario",
    "simulate",
    "criteria",
    "measured",
    "compare",
    "study",
    "sensitivity",
    "fit",
    "biofidelity",
    "present",
    "request",
    "command",
    "serve",
];

fn runtime_src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../runtime/src")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The source without its tests (from the first `#[cfg(test)]`) and without line comments.
fn code(text: &str) -> String {
    let text = text.split("#[cfg(test)]").next().unwrap_or_default();
    text.lines()
        .map(|line| match line.find("//") {
            Some(i) => &line[..i],
            None => line,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn identifier(text: &str) -> &str {
    let end = text
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(text.len());
    &text[..end]
}

/// The first path segments after every `crate::` in `code`, the items of a
/// `use crate::{a::b, c}` group among them.
fn crate_references(code: &str) -> BTreeSet<String> {
    let mut found = BTreeSet::new();
    for (i, _) in code.match_indices("crate::") {
        let rest = &code[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            // the items of the group at depth one, each's first segment
            let (mut depth, mut item_start) = (1usize, 0usize);
            for (j, c) in group.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => {
                        depth -= 1;
                        if depth == 0 {
                            found.insert(identifier(group[item_start..].trim_start()).to_string());
                            break;
                        }
                    }
                    ',' if depth == 1 => {
                        found.insert(identifier(group[item_start..].trim_start()).to_string());
                        item_start = j + 1;
                    }
                    _ => {}
                }
            }
        } else {
            found.insert(identifier(rest).to_string());
        }
    }
    found.remove("");
    found
}

/// Top-level module → (module it imports → the files that import it).
fn imports() -> BTreeMap<String, BTreeMap<String, BTreeSet<String>>> {
    let root = runtime_src();
    let mut files = Vec::new();
    rust_files(&root, &mut files);
    let mut graph: BTreeMap<String, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
    for path in files {
        let relative = path.strip_prefix(&root).unwrap();
        let top = relative.components().next().unwrap().as_os_str();
        let top = top.to_string_lossy().trim_end_matches(".rs").to_string();
        // the binary (`main.rs` and its own modules in `cli/`) is no layer of the library
        if top == "lib" || top == "main" || top == "cli" {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let entry = graph.entry(top.clone()).or_default();
        for module in crate_references(&code(&text)) {
            if module != top {
                entry
                    .entry(module)
                    .or_default()
                    .insert(relative.display().to_string());
            }
        }
    }
    graph
}

#[test]
fn every_module_imports_only_modules_below_it() {
    let graph = imports();
    let modules: BTreeSet<&str> = graph.keys().map(String::as_str).collect();
    let layered: BTreeSet<&str> = LAYERS.into_iter().collect();
    assert_eq!(
        modules, layered,
        "runtime/src's top-level modules and LAYERS differ: place a new module in LAYERS"
    );
    let rank = |m: &str| LAYERS.iter().position(|l| *l == m);
    let mut upward = Vec::new();
    for (module, used) in &graph {
        for (target, files) in used {
            match (rank(module), rank(target)) {
                (Some(a), Some(b)) if b >= a => {
                    upward.push(format!("{module} -> {target} ({files:?})"))
                }
                (_, None) => panic!("{module} refers to crate::{target}, which is no module"),
                _ => {}
            }
        }
    }
    assert!(
        upward.is_empty(),
        "imports against the layer order:\n{}",
        upward.join("\n")
    );
}

#[test]
fn the_reader_finds_every_kind_of_crate_path() {
    let found = crate_references(
        "use crate::a::B;\nuse crate::{b, c::{D, E}, d::F};\nfn f() { crate::e::g(); }\n",
    );
    let want: BTreeSet<String> = ["a", "b", "c", "d", "e"].map(String::from).into();
    assert_eq!(found, want);
    assert!(crate_references(&code("// crate::a\nfn f() {}\n")).is_empty());
    assert!(crate_references(&code("fn f() {}\n#[cfg(test)]\nuse crate::a;\n")).is_empty());
}

#[test]
fn architecture_states_the_layer_order() {
    let architecture =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../ARCHITECTURE.md"))
            .unwrap();
    let order = LAYERS.map(|l| format!("`{l}`")).join(" ← ");
    assert!(
        architecture.contains(&order),
        "ARCHITECTURE.md does not state the runtime's layer order as\n{order}"
    );
}

#[test]
fn generated_models_use_only_the_equations() {
    for model in whiplash::equations::registry::MODELS {
        let used = crate_references(&code(model.source));
        assert!(
            used.iter().all(|m| m == "equations"),
            "{}'s generated code uses {used:?}",
            model.name
        );
    }
}
