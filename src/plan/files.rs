//! A plan's files: reading with a size limit, following `extends`, and where each entry is written.
//!
//! A plan file may extend another (relative to itself), which may extend
//! another; [`read_chain`] returns them base first. A file that extends
//! itself through others, one not found, or one over [`MAX_PLAN_BYTES`] is
//! an error at the `extends` that names it. [`Spans`] records where each
//! param, rule, goal, step and interrupt is written, found in one pass, so
//! that errors in an extended file point into that file.

use std::path::{Path, PathBuf};

use indexmap::IndexMap;

use super::source::Source;
use super::spec::PlanSpec;
use crate::assets::AssetError;

/// The longest plan file read, bytes.
pub const MAX_PLAN_BYTES: u64 = 1 << 20;

/// The most files one `extends` chain may have.
const MAX_DEPTH: usize = 16;

/// One file of a plan.
#[derive(Debug, Clone)]
pub struct PlanFile {
    /// Its text.
    pub source: Source,
    /// What it says.
    pub spec: PlanSpec,
    /// Where it is, when it is a file.
    pub path: Option<PathBuf>,
    /// Where its entries are.
    pub spans: Spans,
}

/// Where a file's entries are written (byte offsets).
#[derive(Debug, Clone, Default)]
pub struct Spans {
    /// The top-level keys (`params`, `roles`, ...).
    pub sections: IndexMap<String, usize>,
    /// Each param's name.
    pub params: IndexMap<String, usize>,
    /// Each role's name, and each of its rules' `when`.
    pub roles: IndexMap<String, (usize, Vec<usize>)>,
    /// Each goal's name, and each of its steps' `when` and `action`.
    pub goals: IndexMap<String, (usize, Vec<(usize, usize)>)>,
    /// Each interrupt's `when`.
    pub interrupts: Vec<usize>,
    /// Keys written twice: where the repeat is, and what to say of it.
    pub repeats: Vec<(usize, String)>,
}

impl Spans {
    /// Where a top-level section starts (the file's start when it has none).
    pub fn section(&self, name: &str) -> usize {
        self.sections.get(name).copied().unwrap_or(0)
    }

    fn of(src: &Source, spec: &PlanSpec) -> Spans {
        let sections = top_level_keys(&src.text);
        let at = |name: &str| sections.get(name).copied().unwrap_or(0);
        let mut cursor = at("params");
        let mut params = IndexMap::new();
        for name in spec.params.keys() {
            cursor = src.find(&format!("\"{name}\""), cursor);
            params.insert(name.clone(), cursor);
        }
        let mut cursor = at("roles");
        let mut roles = IndexMap::new();
        for (name, rules) in &spec.roles {
            cursor = src.find(&format!("\"{name}\""), cursor);
            let start = cursor;
            let whens = rules
                .iter()
                .map(|_| {
                    cursor = src.find("when", cursor + 1);
                    cursor
                })
                .collect();
            roles.insert(name.clone(), (start, whens));
        }
        let mut cursor = at("goals");
        let mut goals = IndexMap::new();
        for (name, steps) in &spec.goals {
            cursor = src.find(&format!("\"{name}\""), cursor);
            let start = cursor;
            let steps = steps
                .iter()
                .map(|_| {
                    cursor = src.find("when", cursor + 1);
                    let when = cursor;
                    cursor = src.find("action", cursor);
                    (when, cursor)
                })
                .collect();
            goals.insert(name.clone(), (start, steps));
        }
        let mut cursor = at("interrupts");
        let interrupts = spec
            .interrupts
            .iter()
            .flatten()
            .map(|_| {
                cursor = src.find("when", cursor + 1);
                cursor
            })
            .collect();
        let mut spans = Spans {
            repeats: Vec::new(),
            sections,
            params,
            roles,
            goals,
            interrupts,
        };
        spans.repeats = repeats(src, spec, &spans);
        spans
    }
}

/// The keys of the outermost `( ... )`, with their offsets: one pass that
/// skips strings and comments.
fn top_level_keys(text: &str) -> IndexMap<String, usize> {
    let bytes = text.as_bytes();
    let mut keys = IndexMap::new();
    let (mut i, mut depth) = (0, 0usize);
    while i < bytes.len() {
        match bytes[i] {
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
            }
            b'/' if bytes.get(i + 1) == Some(&b'*') => {
                i += 2;
                while i + 1 < bytes.len() && !(bytes[i] == b'*' && bytes[i + 1] == b'/') {
                    i += 1;
                }
                i += 1;
            }
            b'"' => {
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
            }
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' => depth = depth.saturating_sub(1),
            c if depth == 1 && (c.is_ascii_alphabetic() || c == b'_') => {
                let start = i;
                while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                    i += 1;
                }
                let mut j = i;
                while j < bytes.len() && bytes[j].is_ascii_whitespace() {
                    j += 1;
                }
                if bytes.get(j) == Some(&b':') {
                    keys.entry(text[start..i].to_string()).or_insert(start);
                }
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    keys
}

/// A path with `a/../` taken out, as people write it.
fn tidy(path: &Path) -> PathBuf {
    use std::path::Component;
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::ParentDir
                if matches!(out.components().next_back(), Some(Component::Normal(_))) =>
            {
                out.pop();
            }
            Component::CurDir => {}
            other => out.push(other),
        }
    }
    out
}

/// Where each key written twice is written the second time, with its
/// warning: RON keeps the last value and says nothing.
fn repeats(src: &Source, spec: &PlanSpec, spans: &Spans) -> Vec<(usize, String)> {
    let Spans {
        sections,
        params,
        roles,
        goals,
        ..
    } = spans;
    let again = |key: &str, first: usize| {
        src.try_find(&format!("\"{key}\""), first + 1)
            .unwrap_or(first)
    };
    let twice = "is written twice; the last one counts";
    let mut out = Vec::new();
    for k in spec.params.repeated() {
        let first = params.get(k).copied().unwrap_or(0);
        out.push((again(k, first), format!("params: `{k}` {twice}")));
    }
    for k in spec.roles.repeated() {
        let first = roles.get(k).map_or(0, |r| r.0);
        out.push((again(k, first), format!("roles: `{k}` {twice}")));
    }
    for k in spec.goals.repeated() {
        let first = goals.get(k).map_or(0, |g| g.0);
        out.push((again(k, first), format!("goals: `{k}` {twice}")));
    }
    for k in spec.robots.repeated() {
        let at = sections.get("robots").copied().unwrap_or(0);
        out.push((at, format!("robots: robot {k}'s role {twice}")));
    }
    for (name, steps) in &spec.goals {
        for (i, step) in steps.iter().enumerate() {
            for a in step.action.args.repeated() {
                let at = goals.get(name).and_then(|g| g.1.get(i)).map_or(0, |s| s.1);
                let action = &step.action.name;
                out.push((
                    at,
                    format!(
                        "goal `{name}` step {}: {action}'s argument `{a}` {twice}",
                        i + 1
                    ),
                ));
            }
        }
    }
    out
}

/// Parse one file's text.
pub fn parse(text: String, origin: String, path: Option<PathBuf>) -> Result<PlanFile, AssetError> {
    let spec: PlanSpec = crate::assets::parse_ron(&text, &origin)?;
    let source = Source::new(origin, text);
    let spans = Spans::of(&source, &spec);
    Ok(PlanFile {
        source,
        spec,
        path,
        spans,
    })
}

/// Read a plan file, refusing one over [`MAX_PLAN_BYTES`].
pub fn read(path: &Path) -> Result<String, AssetError> {
    crate::assets::read_limited(path, MAX_PLAN_BYTES)
}

/// A plan's files, base first, from the text of the last one (`origin`
/// names it; its `extends` is relative to `dir`).
pub fn chain(text: String, origin: &str, dir: Option<&Path>) -> Result<Vec<PlanFile>, AssetError> {
    let path = dir.map(|_| PathBuf::from(origin));
    let mut files = vec![parse(text, origin.to_string(), path)?];
    let mut seen: Vec<PathBuf> = files[0]
        .path
        .iter()
        .map(|p| p.canonicalize().unwrap_or_else(|_| p.clone()))
        .collect();
    while let Some(name) = files.last().and_then(|f| f.spec.extends.clone()) {
        let last = files.last().expect("one file at least");
        let at = last.spans.section("extends");
        let base = last
            .path
            .as_deref()
            .and_then(Path::parent)
            .or(dir)
            .unwrap_or(Path::new("."));
        let next = tidy(&base.join(&name));
        let canonical = next.canonicalize().unwrap_or_else(|_| next.clone());
        if seen.contains(&canonical) {
            let mut names: Vec<String> = files.iter().map(|f| f.source.origin.clone()).collect();
            names.push(next.display().to_string());
            return Err(last.source.error(
                at,
                format!("`extends` makes a cycle: {}", names.join(" extends ")),
            ));
        }
        if files.len() >= MAX_DEPTH {
            return Err(last.source.error(
                at,
                format!("`extends` goes more than {MAX_DEPTH} files deep"),
            ));
        }
        let text = match read(&next) {
            Ok(t) => t,
            Err(AssetError::Io { source, .. }) => {
                return Err(last.source.error(
                    at,
                    format!("extends `{name}`: cannot read {}: {source}", next.display()),
                ));
            }
            Err(e) => return Err(last.source.error(at, format!("extends `{name}`: {e}"))),
        };
        seen.push(canonical);
        files.push(parse(text, next.display().to_string(), Some(next))?);
    }
    files.reverse();
    Ok(files)
}

/// A plan's files, base first, from the path of the last one.
pub fn read_chain(path: &Path) -> Result<Vec<PlanFile>, AssetError> {
    let text = read(path)?;
    chain(
        text,
        &path.display().to_string(),
        Some(path.parent().unwrap_or(Path::new("."))),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn top_level_keys_skip_nesting_strings_and_comments() {
        let text = "// roles: no\n(\n  interrupts: [(roles: [\"a\"], when: X)],\n  roles: { \"x\": \"params:\" },\n /* goals: */ goals: {},\n)";
        let keys = top_level_keys(text);
        let names: Vec<&str> = keys.keys().map(String::as_str).collect();
        assert_eq!(names, ["interrupts", "roles", "goals"]);
        assert_eq!(&text[keys["roles"]..keys["roles"] + 6], "roles:");
        assert_eq!(&text[keys["goals"]..keys["goals"] + 6], "goals:");
    }
}
