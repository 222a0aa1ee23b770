//! The source tree's rules, checked on the files themselves: layers use only the layers below
//! them (`model <- estimate <- session <- stream`, `cli` and `tui` on top), and no two files
//! import each other, directly or around a longer circle.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers each top-level module may use besides itself.
fn allowed(layer: &str) -> &'static [&'static str] {
    match layer {
        "model" => &[],
        "estimate" => &["model"],
        "session" => &["model", "estimate"],
        "stream" => &["model", "estimate", "session"],
        "tui" => &["model", "estimate", "session", "stream", "plot"],
        "plot" => &["model", "estimate", "session"],
        "cli" => &["model", "estimate", "session", "stream", "tui", "plot"],
        _ => &[],
    }
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// `src/session/log.rs` -> `["session", "log"]`; `src/session/mod.rs` -> `["session"]`.
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if parts
        .last()
        .is_some_and(|p| p == "mod" || p == "lib" || p == "main")
    {
        parts.pop();
    }
    parts
}

/// The code of a file without its `#[cfg(test)]` module and without comments.
fn code(text: &str) -> String {
    let text = match text.find("#[cfg(test)]") {
        Some(i) => &text[..i],
        None => text,
    };
    text.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every path the file names: `use crate::a::b::{C, D}` gives `a::b::C` and `a::b::D`,
/// `crate::a::f(...)` in code gives `a::f`, and `super::x` is resolved against the file.
fn named_paths(module: &[String], text: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let flat = text.replace('\n', " ");
    for (start, prefix) in [("crate::", 0usize), ("super::", 1)] {
        let mut from = 0;
        while let Some(i) = flat[from..].find(start) {
            let at = from + i;
            from = at + start.len();
            if at > 0 && flat.as_bytes()[at - 1].is_ascii_alphanumeric() {
                continue;
            }
            let base: Vec<String> = if prefix == 0 {
                Vec::new()
            } else {
                module[..module.len().saturating_sub(1)].to_vec()
            };
            let rest = &flat[from..];
            let end = rest
                .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':' || c == '{'))
                .unwrap_or(rest.len());
            let head = &rest[..end];
            if let Some(brace) = head.find('{') {
                let stem: Vec<String> = head[..brace]
                    .split("::")
                    .filter(|s| !s.is_empty())
                    .map(String::from)
                    .collect();
                let close = rest[brace..].find('}').map_or(rest.len(), |j| brace + j);
                for item in rest[brace + 1..close].split(',') {
                    let item: Vec<String> = item
                        .split("::")
                        .map(|s| s.trim_matches(|c: char| !(c.is_alphanumeric() || c == '_')))
                        .filter(|s| !s.is_empty())
                        .map(String::from)
                        .collect();
                    let mut p = base.clone();
                    p.extend(stem.iter().cloned());
                    p.extend(item);
                    out.push(p);
                }
            } else {
                let mut p = base.clone();
                p.extend(head.split("::").filter(|s| !s.is_empty()).map(String::from));
                out.push(p);
            }
        }
    }
    out
}

struct Tree {
    /// Module path -> file.
    files: BTreeMap<Vec<String>, PathBuf>,
    /// Module path of a `mod.rs` -> names it re-exports (`pub use child::{A, B}`) -> child.
    reexports: BTreeMap<Vec<String>, BTreeMap<String, Vec<String>>>,
}

impl Tree {
    /// The file a named path lands in: the deepest module file on the path, looking through
    /// a `mod.rs`'s re-exports to the child that defines the name.
    fn file_of(&self, path: &[String]) -> Option<Vec<String>> {
        let mut best = None;
        for n in 1..=path.len() {
            if self.files.contains_key(&path[..n]) {
                best = Some(n);
            }
        }
        let n = best?;
        let module = path[..n].to_vec();
        if let (Some(name), Some(map)) = (path.get(n), self.reexports.get(&module))
            && let Some(child) = map.get(name)
        {
            return Some(child.clone());
        }
        Some(module)
    }
}

fn load() -> (Tree, BTreeMap<Vec<String>, String>) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut paths = Vec::new();
    rust_files(&src, &mut paths);
    let mut files = BTreeMap::new();
    let mut texts = BTreeMap::new();
    for p in &paths {
        let m = module_of(&src, p);
        texts.insert(m.clone(), code(&std::fs::read_to_string(p).unwrap()));
        files.insert(m, p.clone());
    }
    let mut reexports = BTreeMap::new();
    for (m, text) in &texts {
        let mut map = BTreeMap::new();
        for line in text.split(';') {
            let line = line.trim();
            let Some(rest) = line.strip_prefix("pub use ") else {
                continue;
            };
            let rest = rest.replace(['\n', ' '], "");
            let (stem, items) = match rest.find('{') {
                Some(b) => (
                    rest[..b].trim_end_matches("::").to_string(),
                    rest[b + 1..rest.len() - 1].to_string(),
                ),
                None => {
                    let (s, i) = rest.rsplit_once("::").unwrap_or(("", &rest));
                    (s.to_string(), i.to_string())
                }
            };
            let stem = stem.trim_start_matches("self::");
            let mut child = m.clone();
            if let Some(s) = stem.strip_prefix("crate::") {
                child = s.split("::").map(String::from).collect();
            } else {
                child.extend(stem.split("::").filter(|s| !s.is_empty()).map(String::from));
            }
            for item in items.split(',').filter(|s| !s.is_empty()) {
                map.insert(item.to_string(), child.clone());
            }
        }
        reexports.insert(m.clone(), map);
    }
    (Tree { files, reexports }, texts)
}

/// File -> the other files it imports from.
fn graph() -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let (tree, texts) = load();
    let mut g = BTreeMap::new();
    for (m, text) in &texts {
        let mut deps = BTreeSet::new();
        for p in named_paths(m, text) {
            if let Some(f) = tree.file_of(&p)
                && f != *m
                && !f.is_empty()
                // A parent module's file only declares and re-exports its children.
                && !(f.len() < m.len() && m.starts_with(&f) && texts[&f].trim_start().starts_with("//!"))
            {
                deps.insert(f);
            }
        }
        g.insert(m.clone(), deps);
    }
    g
}

#[test]
fn layers_use_only_the_layers_below_them() {
    let mut wrong = Vec::new();
    for (file, deps) in graph() {
        let Some(layer) = file.first() else { continue };
        for d in deps {
            let other = &d[0];
            if other != layer && !allowed(layer).contains(&other.as_str()) {
                wrong.push(format!("{} uses {}", file.join("::"), d.join("::")));
            }
        }
    }
    assert!(wrong.is_empty(), "layering broken:\n{}", wrong.join("\n"));
}

#[test]
fn no_two_files_import_each_other() {
    let g = graph();
    // Depth-first search for a circle, reporting the first found.
    fn visit(
        n: &Vec<String>,
        g: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>,
        state: &mut BTreeMap<Vec<String>, u8>,
        stack: &mut Vec<Vec<String>>,
    ) -> Option<Vec<Vec<String>>> {
        state.insert(n.clone(), 1);
        stack.push(n.clone());
        for d in g.get(n).into_iter().flatten() {
            match state.get(d).copied().unwrap_or(0) {
                1 => {
                    let i = stack.iter().position(|s| s == d).unwrap();
                    let mut c = stack[i..].to_vec();
                    c.push(d.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = visit(d, g, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(n.clone(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in g.keys() {
        if state.get(n).copied().unwrap_or(0) == 0 {
            let mut stack = Vec::new();
            if let Some(c) = visit(n, &g, &mut state, &mut stack) {
                let names: Vec<String> = c.iter().map(|m| m.join("::")).collect();
                panic!("import circle: {}", names.join(" -> "));
            }
        }
    }
}

#[test]
fn the_checker_sees_imports() {
    // Guards the two tests above against passing because they parse nothing.
    let g = graph();
    let pipeline = &g[&vec!["session".to_string(), "pipeline".to_string()]];
    assert!(pipeline.contains(&vec!["session".to_string(), "reading".to_string()]));
    assert!(pipeline.contains(&vec!["estimate".to_string()]));
    let stream_cli = &g[&vec!["cli".to_string(), "stream".to_string()]];
    assert!(stream_cli.contains(&vec!["session".to_string(), "pipeline".to_string()]));
}

/// Whether `code` has a result whose error is a bare `String` (`Result<T, String>`, at any
/// nesting of `T`).
fn string_errors(code: &str) -> Vec<String> {
    let mut found = Vec::new();
    for (i, _) in code.match_indices("Result<") {
        // The matching `>` of this `Result<`, then whether its last argument is `String`.
        let mut depth = 0;
        for (j, c) in code[i + 6..].char_indices() {
            match c {
                '<' | '(' | '[' => depth += 1,
                '>' | ')' | ']' => {
                    depth -= 1;
                    if depth == 0 {
                        let inner = &code[i + 7..i + 6 + j];
                        let last = inner.rsplit(',').next().unwrap_or("").trim();
                        if inner.contains(',') && last == "String" {
                            found.push(format!("Result<{inner}>"));
                        }
                        break;
                    }
                }
                _ => {}
            }
        }
    }
    found
}

#[test]
fn errors_are_types_below_the_command_line() {
    // The checker sees what it looks for.
    assert_eq!(
        string_errors("fn f() -> Result<Vec<(u8, u8)>, String> {}"),
        ["Result<Vec<(u8, u8)>, String>"]
    );
    assert!(string_errors("fn f() -> Result<Vec<String>, LogError> {}").is_empty());
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut stringly = Vec::new();
    for file in &files {
        let module = module_of(&src, file);
        if module.first().is_some_and(|m| m == "cli") || module.is_empty() {
            continue;
        }
        let text = std::fs::read_to_string(file).unwrap();
        for e in string_errors(&code(&text)) {
            stringly.push(format!("{}: {e}", file.display()));
        }
    }
    assert!(
        stringly.is_empty(),
        "Result<_, String> below the command line (give the error a type):\n{}",
        stringly.join("\n")
    );
}
