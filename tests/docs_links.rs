//! Checks that every relative link in the README and `docs/` leads to a file that exists and, with a `#fragment`, to a heading in it.
//!
//! The docs cross-reference each other by section (play.md's figures link
//! to the pass in play-history.md that explains them), and a heading
//! renamed or moved would otherwise leave a link that silently goes
//! nowhere. Fragments are GitHub's heading slugs. Code, plans and assets
//! name pages too (`docs/play-history.md`, the seventh pass): each page
//! named must exist.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// GitHub's anchor for a heading: lower case, anything but letters,
/// digits, spaces, `-` and `_` dropped, spaces made `-`.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || matches!(c, ' ' | '-' | '_'))
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The text outside fenced code blocks, line by line.
fn prose(text: &str) -> Vec<&str> {
    let mut fenced = false;
    text.lines()
        .filter(|line| {
            if line.trim_start().starts_with("```") {
                fenced = !fenced;
                return false;
            }
            !fenced
        })
        .collect()
}

fn anchors(text: &str) -> BTreeSet<String> {
    prose(text)
        .into_iter()
        .filter_map(|line| {
            let rest = line.trim_start_matches('#');
            (rest.len() < line.len() && rest.starts_with(' ')).then(|| slug(rest))
        })
        .collect()
}

/// Every `](target)` of a markdown link in the prose.
fn links(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for line in prose(text) {
        let mut rest = line;
        while let Some(at) = rest.find("](") {
            rest = &rest[at + 2..];
            let Some(end) = rest.find(')') else { break };
            out.push(rest[..end].to_string());
            rest = &rest[end..];
        }
    }
    out
}

fn pages() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut pages = vec![root.join("README.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(root.join("docs"))
        .expect("docs/ is there")
        .map(|e| e.expect("a docs/ entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    pages.extend(docs);
    pages
}

/// What is wrong with each link of `page` (empty when nothing is).
fn broken(page: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(page).expect("a page reads");
    let mut out = Vec::new();
    // Each target's headings, read once however many links lead to it.
    let mut headings: BTreeMap<PathBuf, BTreeSet<String>> = BTreeMap::new();
    for link in links(&text) {
        if link.contains("://") || link.starts_with("mailto:") || link.contains(' ') {
            continue;
        }
        let (path, fragment) = link.split_once('#').unwrap_or((&link, ""));
        let target = if path.is_empty() {
            page.to_path_buf()
        } else {
            page.parent().expect("a page's folder").join(path)
        };
        if !target.exists() {
            out.push(format!("{}: {link}: no such file", page.display()));
            continue;
        }
        if fragment.is_empty() || target.extension().is_none_or(|e| e != "md") {
            continue;
        }
        let heads = headings
            .entry(target.clone())
            .or_insert_with(|| anchors(&std::fs::read_to_string(&target).expect("a target reads")));
        if !heads.contains(fragment) {
            out.push(format!("{}: {link}: no such heading", page.display()));
        }
    }
    out
}

#[test]
fn every_relative_link_in_the_docs_leads_somewhere() {
    let pages = pages();
    assert!(pages.len() > 10, "the README and the docs pages are found");
    let bad: Vec<String> = pages.iter().flat_map(|p| broken(p)).collect();
    assert!(bad.is_empty(), "broken links:\n{}", bad.join("\n"));
}

#[test]
fn the_check_finds_a_missing_file_and_a_missing_heading() {
    let dir = std::env::temp_dir().join(format!("crab-links-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let page = dir.join("a.md");
    std::fs::write(
        dir.join("b.md"),
        "# B's page\n## `crab sim`'s report\n```\n## not a heading\n```\n",
    )
    .unwrap();
    std::fs::write(
        &page,
        "[ok](b.md#crab-sims-report) [top](b.md#bs-page) [self](#here)\n# Here\n\
         [gone](c.md) [no head](b.md#nowhere) [fenced](b.md#not-a-heading)\n",
    )
    .unwrap();
    let bad = broken(&page);
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(bad.len(), 3, "{bad:?}");
    assert!(bad[0].ends_with("c.md: no such file"), "{bad:?}");
    assert!(bad[1].ends_with("b.md#nowhere: no such heading"), "{bad:?}");
    assert!(
        bad[2].ends_with("b.md#not-a-heading: no such heading"),
        "{bad:?}"
    );
}

#[test]
fn slugs_are_githubs() {
    assert_eq!(
        slug("Tuning a threshold: `--sweep`"),
        "tuning-a-threshold---sweep"
    );
    assert_eq!(
        slug("The grab's floor (issue 15's eighteenth pass)"),
        "the-grabs-floor-issue-15s-eighteenth-pass"
    );
}

/// Every page under `docs` (a name ending `.md` or `.png`) written in `text`.
fn pages_named(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(at) = rest.find("docs/") {
        rest = &rest[at + 5..];
        let name: String = rest
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
            .collect();
        let name = name.trim_end_matches('.');
        if name.ends_with(".md") || name.ends_with(".png") {
            out.push(format!("docs/{name}"));
        }
    }
    out
}

/// The text files below `dir`, build output and git's own left out.
fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        let name = e.file_name();
        if p.is_dir() {
            if name != "target" && name != ".git" && name != "data" {
                sources(&p, out);
            }
        } else if p.extension().is_some_and(|x| {
            ["rs", "ron", "toml", "py", "sh", "json"]
                .iter()
                .any(|k| x == *k)
        }) {
            out.push(p);
        }
    }
}

#[test]
fn every_docs_page_the_code_plans_and_assets_name_exists() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("Makefile")];
    for dir in [
        "src", "plans", "assets", "tests", "benches", "crates", ".ci",
    ] {
        sources(&root.join(dir), &mut files);
    }
    assert!(files.len() > 100, "the sources are found: {}", files.len());
    let mut named = 0;
    let mut missing = Vec::new();
    for f in &files {
        let Ok(text) = std::fs::read_to_string(f) else {
            continue;
        };
        for page in pages_named(&text) {
            named += 1;
            if !root.join(&page).exists() {
                missing.push(format!("{}: {page}", f.display()));
            }
        }
    }
    assert!(named > 20, "pages are named in the sources: {named}");
    assert!(
        missing.is_empty(),
        "pages that do not exist:\n{}",
        missing.join("\n")
    );
}

#[test]
fn page_names_are_found_in_comments_and_strings() {
    assert_eq!(
        pages_named("// (docs/play-history.md, the seventh pass). See docs/console.png."),
        ["docs/play-history.md", "docs/console.png"]
    );
    assert!(pages_named("read docs/ and docs/plans").is_empty());
}
