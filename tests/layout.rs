//! The source tree's layout: no two files of `src/` import each other,
//! directly or through others. `crate::` and `super::` paths count, and a
//! use of what a module re-exports (`crate::world::Pitch`) counts as a use
//! of the file that defines it (`world/pitch.rs`); a module's `pub use` of
//! its own children is its facade, not an import. Test modules do not count.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Every `.rs` file under `dir`.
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

/// A file's module path: `src/world/pitch.rs` is `world::pitch`,
/// `src/world/mod.rs` is `world`, `src/lib.rs` the root.
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    if parts == ["lib"] || parts == ["main"] {
        parts.clear();
    }
    parts
}

/// The module paths that follow `prefix` in `text` (`crate::world::Pitch`
/// gives `["world", "Pitch"]`).
fn paths_after<'a>(text: &'a str, prefix: &'a str) -> impl Iterator<Item = Vec<String>> + 'a {
    text.match_indices(prefix).filter_map(move |(at, _)| {
        let before = text[..at].chars().last();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            return None;
        }
        let rest = &text[at + prefix.len()..];
        let end = rest
            .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
            .unwrap_or(rest.len());
        let parts: Vec<String> = rest[..end]
            .split("::")
            .filter(|p| !p.is_empty())
            .map(str::to_string)
            .collect();
        (!parts.is_empty()).then_some(parts)
    })
}

#[test]
fn no_file_of_src_imports_itself_through_others() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let modules: BTreeMap<Vec<String>, PathBuf> = files
        .iter()
        .map(|f| (module_of(&src, f), f.clone()))
        .collect();
    // (module, item) -> the child module a module file re-exports it from.
    let mut reexports: BTreeMap<(Vec<String>, String), Vec<String>> = BTreeMap::new();
    for file in files
        .iter()
        .filter(|f| f.ends_with("mod.rs") || f.ends_with("lib.rs"))
    {
        let me = module_of(&src, file);
        let text = std::fs::read_to_string(file).unwrap();
        for stmt in text.split(';') {
            let Some(rest) = stmt.trim_start().strip_prefix("pub use ") else {
                continue;
            };
            let Some((first, items)) = rest.split_once("::") else {
                continue;
            };
            let child = [me.clone(), vec![first.to_string()]].concat();
            if !modules.contains_key(&child) {
                continue;
            }
            let items = items.trim().trim_start_matches('{').trim_end_matches('}');
            for item in items.split(',') {
                let name = item.split(" as ").last().unwrap_or_default().trim();
                let name = name.rsplit("::").next().unwrap_or_default();
                if !name.is_empty() {
                    reexports.insert((me.clone(), name.to_string()), child.clone());
                }
            }
        }
    }
    let mut edges: BTreeMap<PathBuf, BTreeSet<PathBuf>> = BTreeMap::new();
    for file in &files {
        let text = std::fs::read_to_string(file).unwrap();
        let text = text.split("#[cfg(test)]").next().unwrap_or_default();
        let me = module_of(&src, file);
        let is_mod = file.ends_with("mod.rs") || file.ends_with("lib.rs");
        let parent = if me.is_empty() {
            vec![]
        } else {
            me[..me.len() - 1].to_vec()
        };
        let mut targets: Vec<Vec<String>> = paths_after(text, "crate::").collect();
        targets.extend(paths_after(text, "super::").map(|p| [parent.clone(), p].concat()));
        // Its own `use child::...` (not `pub use`): a real import.
        for line in text.lines() {
            let Some(rest) = line.trim_start().strip_prefix("use ") else {
                continue;
            };
            let first = rest.split("::").next().unwrap_or_default();
            let base = if is_mod { me.clone() } else { parent.clone() };
            let child = [base, vec![first.to_string()]].concat();
            if modules.contains_key(&child) {
                targets.push(child);
            }
        }
        let out = edges.entry(file.clone()).or_default();
        for t in targets {
            // The longest prefix that is a module file, then through that
            // module's re-exports to the child that defines the item.
            let Some(k) = (1..=t.len()).rev().find(|&k| modules.contains_key(&t[..k])) else {
                continue;
            };
            let mut target = &modules[&t[..k]];
            if let Some(item) = t.get(k)
                && let Some(child) = reexports.get(&(t[..k].to_vec(), item.clone()))
            {
                target = &modules[child];
            }
            if target != file {
                out.insert(target.clone());
            }
        }
    }
    // A file that reaches itself is in a cycle; name one path.
    for start in &files {
        let mut stack = vec![(start.clone(), vec![start.clone()])];
        let mut seen = BTreeSet::new();
        while let Some((at, path)) = stack.pop() {
            for next in edges.get(&at).into_iter().flatten() {
                if next == start {
                    let names: Vec<String> = path
                        .iter()
                        .chain([start])
                        .map(|p| p.strip_prefix(&src).unwrap().display().to_string())
                        .collect();
                    panic!("an import cycle: {}", names.join(" -> "));
                }
                if seen.insert(next.clone()) {
                    let mut p = path.clone();
                    p.push(next.clone());
                    stack.push((next.clone(), p));
                }
            }
        }
    }
}
