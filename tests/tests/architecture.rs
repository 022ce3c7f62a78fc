//! The runtime's modules import one way: each top-level module of `runtime/src` uses only the
//! modules below it in [`LAYERS`], so no import cycle can form, and ARCHITECTURE.md states the
//! same order. The generated models use nothing of the runtime but `equations`.
//!
//! Each file is parsed (syn) as the compiler reads it, from `lib.rs` through its `mod`
//! declarations: only the items marked `#[cfg(test)]` are left out, wherever they stand, and
//! every path that starts at `crate::`, `super::` or `self::` (in a `use` tree, however
//! nested, or inline in the code) is followed to the top-level module it names.

use proc_macro2::{Delimiter, Spacing, TokenStream, TokenTree};
use quote::ToTokens;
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

/// Whether an attribute's contents (inside `#[…]`) are `cfg(test)`.
fn is_cfg_test(contents: &TokenStream) -> bool {
    contents.to_string().replace(' ', "") == "cfg(test)"
}

fn marked_test(attrs: &[syn::Attribute]) -> bool {
    attrs.iter().any(|a| is_cfg_test(&a.meta.to_token_stream()))
}

/// The top-level module a path names, from the module `module` it is written in: `crate::a`,
/// `super::super::a` or `self::a` (in `module`'s own top-level module unless written at the
/// root); `None` for a path into another crate, or one relative to `module` (`child::x`).
fn top_level(segments: &[String], module: &[String]) -> Option<String> {
    let mut absolute: Vec<String> = match segments.first().map(String::as_str) {
        Some("crate") => Vec::new(),
        Some("self") => module.to_vec(),
        Some("super") => module[..module.len().saturating_sub(1)].to_vec(),
        _ => return None,
    };
    for segment in &segments[1..] {
        match segment.as_str() {
            "super" => {
                absolute.pop();
            }
            "self" => {}
            _ => {
                absolute.push(segment.clone());
                break;
            }
        }
    }
    absolute.into_iter().next()
}

/// What one source file refers to: the top-level module of every path out of its module.
#[derive(Default)]
struct References {
    found: BTreeSet<String>,
}

impl References {
    fn path(&mut self, segments: &[String], module: &[String]) {
        if let Some(top) = top_level(segments, module) {
            self.found.insert(top);
        }
    }

    /// Every path of a `use` tree, each group's items with the prefix before them.
    fn use_tree(&mut self, tree: &syn::UseTree, prefix: &mut Vec<String>, module: &[String]) {
        match tree {
            syn::UseTree::Path(p) => {
                prefix.push(p.ident.to_string());
                self.use_tree(&p.tree, prefix, module);
                prefix.pop();
            }
            syn::UseTree::Name(n) => {
                prefix.push(n.ident.to_string());
                self.path(prefix, module);
                prefix.pop();
            }
            syn::UseTree::Rename(r) => {
                prefix.push(r.ident.to_string());
                self.path(prefix, module);
                prefix.pop();
            }
            syn::UseTree::Glob(_) => self.path(prefix, module),
            syn::UseTree::Group(g) => {
                for item in &g.items {
                    self.use_tree(item, prefix, module);
                }
            }
        }
    }

    fn item_use(&mut self, item: &syn::ItemUse, module: &[String]) {
        if item.leading_colon.is_none() {
            self.use_tree(&item.tree, &mut Vec::new(), module);
        }
    }

    /// The items of a module, those marked `#[cfg(test)]` left out; an inline module's items
    /// in their own module, for its `super::`.
    fn items(&mut self, items: &[syn::Item], module: &[String]) {
        for item in items {
            let attrs: &[syn::Attribute] = match item {
                syn::Item::Const(i) => &i.attrs,
                syn::Item::Enum(i) => &i.attrs,
                syn::Item::ExternCrate(i) => &i.attrs,
                syn::Item::Fn(i) => &i.attrs,
                syn::Item::ForeignMod(i) => &i.attrs,
                syn::Item::Impl(i) => &i.attrs,
                syn::Item::Macro(i) => &i.attrs,
                syn::Item::Mod(i) => &i.attrs,
                syn::Item::Static(i) => &i.attrs,
                syn::Item::Struct(i) => &i.attrs,
                syn::Item::Trait(i) => &i.attrs,
                syn::Item::TraitAlias(i) => &i.attrs,
                syn::Item::Type(i) => &i.attrs,
                syn::Item::Union(i) => &i.attrs,
                syn::Item::Use(i) => &i.attrs,
                _ => &[],
            };
            if marked_test(attrs) {
                continue;
            }
            match item {
                syn::Item::Use(u) => self.item_use(u, module),
                syn::Item::Mod(m) => {
                    if let Some((_, content)) = &m.content {
                        let mut inner = module.to_vec();
                        inner.push(m.ident.to_string());
                        self.items(content, &inner);
                    }
                }
                other => self.tokens(other.to_token_stream(), module),
            }
        }
    }

    /// The paths in code seen as tokens (function bodies, types, macro arguments): an item
    /// or statement marked `#[cfg(test)]` left out (to its `;`, `,` or body), a `use` inside
    /// read as a tree.
    fn tokens(&mut self, stream: TokenStream, module: &[String]) {
        let tokens: Vec<TokenTree> = stream.into_iter().collect();
        let mut i = 0;
        while i < tokens.len() {
            match &tokens[i] {
                TokenTree::Punct(p) if p.as_char() == '#' => {
                    if let Some(TokenTree::Group(g)) = tokens.get(i + 1)
                        && g.delimiter() == Delimiter::Bracket
                        && is_cfg_test(&g.stream())
                    {
                        i = skip_marked(&tokens, i + 2);
                        continue;
                    }
                }
                TokenTree::Ident(ident) if ident == "use" => {
                    let end = (i..tokens.len())
                        .find(|&j| matches!(&tokens[j], TokenTree::Punct(p) if p.as_char() == ';'));
                    if let Some(end) = end {
                        let statement: TokenStream = tokens[i..=end].iter().cloned().collect();
                        if let Ok(item) = syn::parse2::<syn::ItemUse>(statement) {
                            self.item_use(&item, module);
                            i = end + 1;
                            continue;
                        }
                    }
                }
                TokenTree::Ident(ident)
                    if matches!(ident.to_string().as_str(), "crate" | "super" | "self") =>
                {
                    let (segments, next) = path_at(&tokens, i);
                    if segments.len() > 1 {
                        self.path(&segments, module);
                        i = next;
                        continue;
                    }
                }
                TokenTree::Group(g) => self.tokens(g.stream(), module),
                _ => {}
            }
            i += 1;
        }
    }
}

/// Where the code marked at `start` ends: after its first `;` or `,`, or its first braced
/// body, whichever comes first.
fn skip_marked(tokens: &[TokenTree], start: usize) -> usize {
    for (j, token) in tokens.iter().enumerate().skip(start) {
        match token {
            TokenTree::Punct(p) if p.as_char() == ';' || p.as_char() == ',' => return j + 1,
            TokenTree::Group(g) if g.delimiter() == Delimiter::Brace => return j + 1,
            _ => {}
        }
    }
    tokens.len()
}

/// The segments of the path starting at `tokens[start]` (`a :: b :: c`) and the index after it.
fn path_at(tokens: &[TokenTree], start: usize) -> (Vec<String>, usize) {
    let mut segments = Vec::new();
    let mut i = start;
    while let Some(TokenTree::Ident(ident)) = tokens.get(i) {
        segments.push(ident.to_string());
        let colons = matches!(
            (tokens.get(i + 1), tokens.get(i + 2)),
            (Some(TokenTree::Punct(a)), Some(TokenTree::Punct(b)))
                if a.as_char() == ':' && a.spacing() == Spacing::Joint && b.as_char() == ':'
        );
        if !colons {
            return (segments, i + 1);
        }
        i += 3;
    }
    (segments, i)
}

/// The top-level modules `text`, the source of module `module`, refers to outside its own.
fn references(text: &str, module: &[String]) -> BTreeSet<String> {
    let file = syn::parse_file(text).unwrap_or_else(|e| panic!("{module:?} does not parse: {e}"));
    let mut references = References::default();
    references.items(&file.items, module);
    references.found
}

/// The `mod name;` declarations of a file (not those marked `#[cfg(test)]`, which hold only
/// tests), each with the module path inline modules around it add.
fn declared_modules(
    items: &[syn::Item],
    inline: &[String],
    out: &mut Vec<(Vec<String>, bool)>,
    test: bool,
) {
    for item in items {
        if let syn::Item::Mod(m) = item {
            let test = test || marked_test(&m.attrs);
            let mut path = inline.to_vec();
            path.push(m.ident.to_string());
            match &m.content {
                Some((_, content)) => declared_modules(content, &path, out, test),
                None => out.push((path, test)),
            }
        }
    }
}

/// A crate's source files from its root, each with its module path and whether it is
/// compiled for the tests alone.
fn module_files(root: &Path) -> Vec<(PathBuf, Vec<String>, bool)> {
    let mut files = Vec::new();
    let mut pending = vec![(root.to_path_buf(), Vec::<String>::new(), false)];
    while let Some((path, module, test)) = pending.pop() {
        let text = std::fs::read_to_string(&path).unwrap();
        let file = syn::parse_file(&text)
            .unwrap_or_else(|e| panic!("{} does not parse: {e}", path.display()));
        // a `mod.rs` or the crate root holds its children beside it, `a.rs` in `a/`
        let stem = path.file_stem().unwrap().to_string_lossy().to_string();
        let dir = match stem.as_str() {
            "mod" | "lib" | "main" => path.parent().unwrap().to_path_buf(),
            _ => path.parent().unwrap().join(&stem),
        };
        let mut declared = Vec::new();
        declared_modules(&file.items, &[], &mut declared, false);
        for (relative, child_test) in declared {
            let base = dir.join(relative[..relative.len() - 1].join("/"));
            let name = relative.last().unwrap();
            let file = [
                base.join(format!("{name}.rs")),
                base.join(name).join("mod.rs"),
            ]
            .into_iter()
            .find(|f| f.exists())
            .unwrap_or_else(|| panic!("no file for module {name} of {}", path.display()));
            let mut child = module.clone();
            child.extend(relative);
            pending.push((file, child, test || child_test));
        }
        files.push((path, module, test));
    }
    files.sort();
    files
}

/// Top-level module → (module it refers to → the files that refer to it), from every file
/// compiled outside the tests.
fn imports() -> BTreeMap<String, BTreeMap<String, BTreeSet<String>>> {
    let root = runtime_src();
    let mut graph: BTreeMap<String, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
    for (path, module, test) in module_files(&root.join("lib.rs")) {
        let Some(top) = module.first() else { continue };
        if test {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let relative = path.strip_prefix(&root).unwrap().display().to_string();
        let entry = graph.entry(top.clone()).or_default();
        for target in references(&text, &module) {
            if target != *top {
                entry.entry(target).or_default().insert(relative.clone());
            }
        }
    }
    graph
}

/// A module path from its segments, for the checker's own tests.
fn strings(names: &[&str]) -> Vec<String> {
    names.iter().map(|s| s.to_string()).collect()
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

/// The module tree from `lib.rs` and `main.rs` reaches every file of `runtime/src`, so the
/// check reads each file the compiler does.
#[test]
fn the_check_reads_every_file() {
    let root = runtime_src();
    let mut all = Vec::new();
    rust_files(&root, &mut all);
    let mut reached: Vec<PathBuf> = ["lib.rs", "main.rs"]
        .iter()
        .flat_map(|r| module_files(&root.join(r)))
        .map(|(path, _, _)| path)
        .collect();
    reached.sort();
    all.sort();
    assert_eq!(reached, all);
}

#[test]
fn the_reader_finds_every_kind_of_crate_path() {
    let module = strings(&["present", "overlay"]);
    let found = references(
        "use crate::a::B;\nuse crate::{b, c::{D, E}, d::F};\nfn f() { crate::e::g(); }\n\
         use super::super::h::I;\nuse self::j;\nfn k() { use crate::{l::M}; super::super::n::o(); }\n\
         impl X { fn p() -> crate::q::R { todo!() } }\nfn s() { format!(\"{}\", crate::t::U); }\n",
        &module,
    );
    let want: BTreeSet<String> = ["a", "b", "c", "d", "e", "h", "l", "n", "present", "q", "t"]
        .map(String::from)
        .into();
    assert_eq!(found, want);
    // `super::` of a nested module stays in its top-level module, as does a child's path
    let nested = references("use super::figures::X;\nuse child::Y;\n", &module);
    assert_eq!(nested, ["present".to_string()].into());
    // comments and doc text are no code
    assert!(references("// crate::a\n/// crate::b\nfn f() {}\n", &module).is_empty());
}

/// What the check read before: it cut each file at its first `#[cfg(test)]` and followed only
/// `crate::`, so an import after a test helper near the top, and one through `super::super::`,
/// went unseen. Both are seen now, and only what is marked for the tests is left out.
#[test]
fn the_reader_skips_only_what_is_marked_for_the_tests() {
    let source = "\
        struct Fill;\n\
        impl Fill {\n\
            #[cfg(test)]\n\
            fn new() -> Fill { crate::present::helper() }\n\
            fn keep() -> crate::command::Request { todo!() }\n\
        }\n\
        #[cfg(test)]\n\
        use crate::serve::Server;\n\
        use super::super::study::Sweep;\n\
        pub fn run() { crate::fit::fit(); }\n\
        #[cfg(test)]\n\
        mod tests { use crate::request::Request; }\n";
    // the old reader saw the text before the first mark, which refers to nothing
    let before_first_mark = source.split("#[cfg(test)]").next().unwrap();
    assert!(!before_first_mark.contains("crate::") && !before_first_mark.contains("super::"));
    let found = references(source, &strings(&["solve", "bdf"]));
    let want: BTreeSet<String> = ["command", "fit", "study"].map(String::from).into();
    assert_eq!(found, want);
    // inline modules marked for the tests hide their files too
    let file =
        syn::parse_file("#[cfg(test)]\nmod tests;\nmod bdf;\nmod inner { mod deep; }\n").unwrap();
    let mut declared = Vec::new();
    declared_modules(&file.items, &[], &mut declared, false);
    assert_eq!(
        declared,
        vec![
            (strings(&["tests"]), true),
            (strings(&["bdf"]), false),
            (strings(&["inner", "deep"]), false)
        ]
    );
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

/// `lib.rs`'s map of the modules names each of them, in the layers' order.
#[test]
fn lib_rs_maps_the_modules_in_the_layer_order() {
    let text = std::fs::read_to_string(runtime_src().join("lib.rs")).unwrap();
    let docs: String = text
        .lines()
        .filter_map(|line| line.strip_prefix("//!"))
        .collect::<Vec<_>>()
        .join(" ");
    let named: Vec<&str> = docs
        .split("[`")
        .skip(1)
        .filter_map(|rest| rest.split_once("`]").map(|(name, _)| name))
        .collect();
    assert_eq!(named, LAYERS, "lib.rs's module docs and LAYERS differ");
}

#[test]
fn generated_models_use_only_the_equations() {
    let module = strings(&["equations", "registry", "generated", "model"]);
    for model in whiplash::equations::registry::MODELS {
        let used = references(model.source, &module);
        assert!(
            used.iter().all(|m| m == "equations"),
            "{}'s generated code uses {used:?}",
            model.name
        );
    }
}
