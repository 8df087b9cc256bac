//! The documentation's own checks: every relative link in README.md and docs/ resolves (to a file
//! and, with `#anchor`, to a heading of it), docs/SUMMARY.md lists every page, the README stays
//! short, and no page names the project's internal bookkeeping.
//!
//! Only the standard library: this file builds without the crate, so it can also be checked with
//! `CARGO_MANIFEST_DIR=$PWD rustc --edition 2024 --test tests/docs.rs -o /tmp/docs_test`.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Component, Path, PathBuf};

/// The repository's root.
fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every `.md` file under `dir`, sorted.
fn markdown_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "md") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// The Markdown pages the checks cover: README.md and every page of docs/.
fn pages() -> Vec<PathBuf> {
    let mut v = vec![root().join("README.md")];
    v.extend(markdown_under(&root().join("docs")));
    v
}

fn read(path: &Path) -> String {
    fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The lines of `text` outside fenced code blocks, with inline code spans blanked, each with its
/// 1-based line number.
fn prose_lines(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut fence: Option<String> = None;
    for (i, line) in text.lines().enumerate() {
        let t = line.trim_start();
        if let Some(f) = &fence {
            if t.starts_with(f.as_str()) {
                fence = None;
            }
            continue;
        }
        if t.starts_with("```") || t.starts_with("~~~") {
            let marker: String = t.chars().take_while(|&c| c == '`' || c == '~').collect();
            fence = Some(marker);
            continue;
        }
        out.push((i + 1, blank_code_spans(line)));
    }
    out
}

/// `line` with the contents of inline code spans (between runs of backticks of equal length)
/// replaced by spaces.
fn blank_code_spans(line: &str) -> String {
    let chars: Vec<char> = line.chars().collect();
    let mut out = String::with_capacity(line.len());
    let mut i = 0;
    while i < chars.len() {
        if chars[i] == '`' {
            let run = chars[i..].iter().take_while(|&&c| c == '`').count();
            // Find the closing run of the same length.
            let mut j = i + run;
            let mut close = None;
            while j < chars.len() {
                if chars[j] == '`' {
                    let r = chars[j..].iter().take_while(|&&c| c == '`').count();
                    if r == run {
                        close = Some(j);
                        break;
                    }
                    j += r;
                } else {
                    j += 1;
                }
            }
            match close {
                Some(j) => {
                    out.extend(std::iter::repeat_n(' ', j + run - i));
                    i = j + run;
                }
                None => {
                    out.extend(&chars[i..i + run]);
                    i += run;
                }
            }
        } else {
            out.push(chars[i]);
            i += 1;
        }
    }
    out
}

/// The destinations of the inline links `[text](dest)` and images `![alt](dest)` of `text`
/// (outside code), with their line numbers.
fn links(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (n, line) in prose_lines(text) {
        let mut rest = line.as_str();
        while let Some(k) = rest.find("](") {
            let after = &rest[k + 2..];
            let Some(end) = after.find(')') else {
                break;
            };
            let dest = after[..end].trim();
            let dest = dest.trim_start_matches('<');
            let dest = dest
                .split_whitespace()
                .next()
                .unwrap_or("")
                .trim_end_matches('>');
            out.push((n, dest.to_string()));
            rest = &after[end..];
        }
    }
    out
}

/// GitHub's anchor of a heading's text: lowercase, punctuation other than `-` and `_` dropped,
/// spaces to `-`.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            '-' | '_' => Some(c),
            c if c.is_alphanumeric() => Some(c),
            _ => None,
        })
        .collect()
}

/// The anchors of the headings of a Markdown text (repeated headings get `-1`, `-2`, ...).
fn anchors(text: &str) -> BTreeSet<String> {
    let mut seen = BTreeSet::new();
    let mut fence = false;
    for line in text.lines() {
        let t = line.trim_start();
        if t.starts_with("```") || t.starts_with("~~~") {
            fence = !fence;
            continue;
        }
        if fence || !t.starts_with('#') {
            continue;
        }
        let level = t.chars().take_while(|&c| c == '#').count();
        let body = &t[level..];
        if level > 6 || !(body.is_empty() || body.starts_with(' ')) {
            continue;
        }
        let body = body.trim().trim_end_matches('#').trim();
        let base = slug(body);
        let mut s = base.clone();
        let mut k = 1;
        while seen.contains(&s) {
            s = format!("{base}-{k}");
            k += 1;
        }
        seen.insert(s);
    }
    seen
}

/// `path` with `.` and `..` resolved lexically.
fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                out.pop();
            }
            c => out.push(c),
        }
    }
    out
}

/// What is wrong with the relative links of the page `file` (text `text`) of the repository at
/// `repo`: one message per link whose file does not exist or whose anchor is not a heading of
/// it. External links (`http:`, `https:`, `mailto:`) are not checked.
fn broken_links(repo: &Path, file: &Path, text: &str) -> Vec<String> {
    let mut bad = Vec::new();
    let dir = file.parent().unwrap_or(repo);
    for (line, dest) in links(text) {
        let lower = dest.to_lowercase();
        if dest.is_empty()
            || lower.starts_with("http://")
            || lower.starts_with("https://")
            || lower.starts_with("mailto:")
        {
            continue;
        }
        let (path, anchor) = match dest.split_once('#') {
            Some((p, a)) => (p, Some(a)),
            None => (dest.as_str(), None),
        };
        let at = format!("{}:{line}: `{dest}`", file.display());
        if path.is_empty() {
            // An anchor into this page itself.
            if let Some(a) = anchor
                && !anchors(text).contains(&a.to_lowercase())
            {
                bad.push(format!("{at}: no heading `#{a}` in this page"));
            }
            continue;
        }
        let target = if let Some(abs) = path.strip_prefix('/') {
            normalize(&repo.join(abs))
        } else {
            normalize(&dir.join(path))
        };
        if !target.exists() {
            bad.push(format!("{at}: no such file {}", target.display()));
            continue;
        }
        if let Some(a) = anchor {
            if target.is_dir() {
                bad.push(format!("{at}: an anchor into a folder"));
                continue;
            }
            let Ok(t) = fs::read_to_string(&target) else {
                bad.push(format!("{at}: cannot read {}", target.display()));
                continue;
            };
            if !anchors(&t).contains(&a.to_lowercase()) {
                bad.push(format!("{at}: no heading `#{a}` in {}", target.display()));
            }
        }
    }
    bad
}

#[test]
fn every_relative_link_resolves() {
    let repo = root();
    let mut bad = Vec::new();
    let all = pages();
    assert!(all.len() > 1, "no pages found under {}", repo.display());
    for page in all {
        bad.extend(broken_links(&repo, &page, &read(&page)));
    }
    assert!(bad.is_empty(), "broken links:\n{}", bad.join("\n"));
}

#[test]
fn the_link_check_catches_a_broken_link() {
    let repo = root();
    let page = repo.join("docs").join("example.md");
    let text = "# Title\n\n[ok](../README.md) [gone](no-such-page.md) [bad anchor](#nowhere) \
                [fine anchor](#title) `[in code](no-such.md)`\n\n```text\n[fenced](none.md)\n```\n";
    let bad = broken_links(&repo, &page, text);
    assert_eq!(bad.len(), 2, "{bad:?}");
    assert!(bad[0].contains("no-such-page.md"), "{bad:?}");
    assert!(bad[1].contains("#nowhere"), "{bad:?}");
}

#[test]
fn heading_slugs_follow_github() {
    assert_eq!(slug("The `[ga]` table"), "the-ga-table");
    assert_eq!(
        slug("The obstacle course: `[fql]`, `[course]`, `[robot]`"),
        "the-obstacle-course-fql-course-robot"
    );
    assert_eq!(
        slug("Runs, checkpoints and reproducibility"),
        "runs-checkpoints-and-reproducibility"
    );
    assert_eq!(slug("snake_case and dash-es"), "snake_case-and-dash-es");
    let a = anchors("# A\n## A\n```\n# not a heading\n```\n### B!\n");
    assert_eq!(a, ["a", "a-1", "b"].iter().map(|s| s.to_string()).collect());
}

#[test]
fn the_readme_is_short() {
    let lines = read(&root().join("README.md")).lines().count();
    assert!(
        lines <= 300,
        "README.md has {lines} lines; at most 300 (the rest belongs in docs/)"
    );
}

#[test]
fn the_summary_lists_every_page() {
    let docs = root().join("docs");
    let summary = docs.join("SUMMARY.md");
    let listed: BTreeSet<PathBuf> = links(&read(&summary))
        .into_iter()
        .map(|(_, d)| d.split('#').next().unwrap_or("").to_string())
        .filter(|d| !d.is_empty() && !d.contains("://"))
        .map(|d| normalize(&docs.join(d)))
        .collect();
    let missing: Vec<String> = markdown_under(&docs)
        .into_iter()
        .filter(|p| *p != summary && !listed.contains(&normalize(p)))
        .map(|p| p.display().to_string())
        .collect();
    assert!(
        missing.is_empty(),
        "docs/SUMMARY.md does not link:\n{}",
        missing.join("\n")
    );
}

/// The first forbidden pattern in `text`: a work-item, working-period or review-stop number
/// (the words issue, session or stop followed by a number, in any case), or a path into the
/// project's shared folder.
fn forbidden(text: &str) -> Option<String> {
    let lower = text.to_lowercase();
    for word in ["issue ", "session ", "stop "] {
        let mut from = 0;
        while let Some(k) = lower[from..].find(word) {
            let at = from + k + word.len();
            if lower[at..].starts_with(|c: char| c.is_ascii_digit()) {
                let end = lower[at..]
                    .find(|c: char| !c.is_ascii_digit())
                    .map_or(lower.len(), |e| at + e);
                return Some(lower[from + k..end].to_string());
            }
            from = at;
        }
    }
    [concat!("..", "/shared"), concat!("/wo", "rk/")]
        .iter()
        .find(|p| lower.contains(*p))
        .map(|p| p.to_string())
}

#[test]
fn no_page_names_internal_bookkeeping() {
    let mut files = pages();
    files.push(root().join("CHANGELOG.md"));
    let mut bad = Vec::new();
    for f in files {
        if !f.exists() {
            continue;
        }
        for (n, line) in read(&f).lines().enumerate() {
            if let Some(what) = forbidden(line) {
                bad.push(format!("{}:{}: `{what}`", f.display(), n + 1));
            }
        }
    }
    assert!(bad.is_empty(), "internal references:\n{}", bad.join("\n"));
}

#[test]
fn the_bookkeeping_check_catches_them() {
    assert_eq!(
        forbidden(&format!("as in {} 13 said", "issue")).as_deref(),
        Some(format!("{} 13", "issue").as_str())
    );
    assert_eq!(
        forbidden(&format!("{} 6 measured", "Session")).as_deref(),
        Some(format!("{} 6", "session").as_str())
    );
    assert_eq!(
        forbidden(concat!("see ..", "/shared/peers")).as_deref(),
        Some(concat!("..", "/shared"))
    );
    assert_eq!(forbidden("the run stops at generation 5"), None);
    assert_eq!(
        forbidden(&format!("a {} 18 review", "stop")),
        Some(format!("{} 18", "stop"))
    );
    assert_eq!(forbidden("an issue to fix; a session of work"), None);
}

#[test]
fn every_page_with_rust_code_is_compiled_as_a_doctest() {
    let repo = root();
    let lib = read(&repo.join("src/lib.rs"));
    let mut missing = Vec::new();
    for page in pages() {
        let text = read(&page);
        let rust = text
            .lines()
            .any(|l| l.trim_start().starts_with("```rust") || l.trim() == "```rs");
        let rel = page.strip_prefix(&repo).unwrap().display().to_string();
        if rust && !lib.contains(&format!("\"{rel}\"")) {
            missing.push(rel);
        }
    }
    assert!(
        missing.is_empty(),
        "pages with Rust code that src/lib.rs does not include as doctests: {missing:?}"
    );
}

/// The text files of the product outside the documentation: code, tests, examples, experiment
/// and arena files, scripts.
fn product_files() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, out);
            } else if p
                .extension()
                .and_then(|x| x.to_str())
                .is_some_and(|x| ["rs", "toml", "md", "py", "sh", "fll", "fis", "fcl"].contains(&x))
            {
                out.push(p);
            }
        }
    }
    let repo = root();
    let mut v = Vec::new();
    for d in [
        "src",
        "tests",
        "examples",
        "experiments",
        "scripts",
        "arenas",
        "genomes",
        "benches",
    ] {
        walk(&repo.join(d), &mut v);
    }
    v
}

#[test]
fn no_file_of_the_product_names_internal_bookkeeping() {
    let mut bad = Vec::new();
    for f in product_files() {
        let text = read(&f);
        for (n, line) in text.lines().enumerate() {
            if let Some(w) = forbidden(line) {
                bad.push(format!("{}:{}: {w}", f.display(), n + 1));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "work items or private paths named:\n{}",
        bad.join("\n")
    );
}
