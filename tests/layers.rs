//! The crate's layers: every module of `src/` belongs to one, and imports only from its own layer
//! and the layers below it.
//!
//! 0. core: genomes, arenas, fuzzy inference, evolvers, learners, the executor with its state,
//!    observers and checkpoints, pictures, statistics (knows no experiment file, no run folder);
//! 1. systems: one module per system (configuration -> evolver);
//! 2. driver: experiment files, the registry, run folders and the commands on them;
//! 3. the command line (`src/main.rs`), which may use everything.
//!
//! The test reads every `.rs` file under `src/`, finds each `crate::` path outside comments
//! (grouped `use crate::{a, b::c}` included) and fails on one that names a module of a higher
//! layer, or a top-level module missing from the map below (a new module must be placed).

use std::path::{Path, PathBuf};

/// Each top-level module of `src/` (and the crate root's re-exports that code names as
/// `crate::X`) and its layer.
const LAYERS: &[(&str, usize)] = &[
    // core
    ("arenas", 0),
    ("genomes", 0),
    ("checkpoint", 0),
    ("config", 0),
    ("error", 0),
    ("Error", 0),
    ("Result", 0),
    ("evolve", 0),
    ("executor", 0),
    ("fcs", 0),
    ("fuzzy", 0),
    ("learn", 0),
    ("limits", 0),
    ("observe", 0),
    ("plot", 0),
    ("prelude", 0),
    ("rng", 0),
    ("stats", 0),
    ("tsk", 0),
    // systems
    ("system", 1),
    // driver
    ("driver", 2),
];

const NAMES: [&str; 4] = ["core", "systems", "driver", "command line"];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().find(|(m, _)| *m == module).map(|(_, l)| *l)
}

/// The text without `//` and `/* */` comments (string literals are kept: code does not write
/// `crate::` paths in strings).
fn strip_comments(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let b = text.as_bytes();
    let mut i = 0;
    let mut in_str = false;
    while i < b.len() {
        if in_str {
            if b[i] == b'\\' && i + 1 < b.len() {
                out.push(b[i] as char);
                out.push(b[i + 1] as char);
                i += 2;
                continue;
            }
            if b[i] == b'"' {
                in_str = false;
            }
            out.push(b[i] as char);
            i += 1;
        } else if b[i] == b'"' {
            in_str = true;
            out.push('"');
            i += 1;
        } else if text[i..].starts_with("//") {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
        } else if text[i..].starts_with("/*") {
            let end = text[i + 2..].find("*/").map_or(b.len(), |e| i + 2 + e + 2);
            i = end;
        } else {
            out.push(b[i] as char);
            i += 1;
        }
    }
    out
}

/// The first path segment of every item of a `{...}` group starting at `s` (just after `{`).
fn group_heads(s: &str) -> Vec<String> {
    let mut heads = Vec::new();
    let mut depth = 0;
    let mut item = String::new();
    for c in s.chars() {
        match c {
            '{' => {
                depth += 1;
                item.push(c);
            }
            '}' if depth == 0 => {
                heads.push(item.clone());
                break;
            }
            '}' => {
                depth -= 1;
                item.push(c);
            }
            ',' if depth == 0 => heads.push(std::mem::take(&mut item)),
            _ => item.push(c),
        }
    }
    heads
        .into_iter()
        .filter_map(|i| {
            let head: String = i
                .trim()
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            (!head.is_empty() && head != "self").then_some(head)
        })
        .collect()
}

/// Every top-level module named by a `crate::` path in `code`, with its line.
fn crate_paths(code: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (n, line_start) in line_starts(code).into_iter().enumerate() {
        let end = code[line_start..]
            .find('\n')
            .map_or(code.len(), |e| line_start + e);
        let line = &code[line_start..end];
        let mut from = 0;
        while let Some(k) = line[from..].find("crate::") {
            let at = from + k;
            let before = line[..at].chars().last();
            from = at + "crate::".len();
            // `animat_crate::x` or `$crate::x` are not this crate's paths.
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '$') {
                continue;
            }
            let rest = &line[from..];
            if rest.starts_with('{') {
                // A group may span lines: read on from here in the whole text.
                let abs = line_start + from + 1;
                for h in group_heads(&code[abs..]) {
                    found.push((n + 1, h));
                }
            } else {
                let head: String = rest
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !head.is_empty() {
                    found.push((n + 1, head));
                }
            }
        }
    }
    found
}

fn line_starts(code: &str) -> Vec<usize> {
    std::iter::once(0)
        .chain(code.match_indices('\n').map(|(i, _)| i + 1))
        .filter(|&i| i < code.len())
        .collect()
}

/// The layer of the file `rel` (relative to `src/`), or `None` for the crate root and the
/// command line.
fn file_layer(rel: &Path) -> Result<Option<usize>, String> {
    let first = rel
        .components()
        .next()
        .and_then(|c| c.as_os_str().to_str())
        .ok_or("empty path")?;
    if first == "lib.rs" || first == "main.rs" {
        return Ok(None);
    }
    let module = first.trim_end_matches(".rs");
    layer_of(module)
        .map(Some)
        .ok_or_else(|| format!("src/{}: module `{module}` is in no layer", rel.display()))
}

/// The upward imports (and unplaced modules) of the file `rel` with the text `text`.
fn violations(rel: &Path, text: &str) -> Vec<String> {
    let layer = match file_layer(rel) {
        Ok(Some(l)) => l,
        Ok(None) => return Vec::new(),
        Err(e) => return vec![e],
    };
    let mut out = Vec::new();
    for (line, head) in crate_paths(&strip_comments(text)) {
        match layer_of(&head) {
            None => out.push(format!(
                "src/{}:{line}: `crate::{head}` is in no layer (place it in tests/layers.rs)",
                rel.display()
            )),
            Some(l) if l > layer => out.push(format!(
                "src/{}:{line}: `crate::{head}` ({}) is imported from the {} layer",
                rel.display(),
                NAMES[l],
                NAMES[layer]
            )),
            _ => {}
        }
    }
    out
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).expect("src/ is readable") {
        let p = e.expect("entry").path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn no_module_imports_from_a_higher_layer() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    assert!(files.len() > 50, "src/ has its files: {}", files.len());
    let mut bad = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).expect("readable");
        bad.extend(violations(f.strip_prefix(&src).unwrap(), &text));
    }
    assert!(bad.is_empty(), "upward imports:\n{}", bad.join("\n"));
}

#[test]
fn an_upward_import_is_found_in_every_form() {
    let sys = Path::new("system/hip.rs");
    for text in [
        "use crate::driver::run::start;\n",
        "fn f() { crate::driver::bench::run(); }\n",
        "use crate::{Error, driver::Registry};\n",
        "use crate::{\n    config::Src,\n    driver::{self, Registry},\n};\n",
    ] {
        let v = violations(sys, text);
        assert_eq!(v.len(), 1, "{text:?}: {v:?}");
        assert!(
            v[0].contains("crate::driver") && v[0].contains("systems"),
            "{v:?}"
        );
    }
    // Core may not name the systems either; the command line and the root may name anything.
    assert_eq!(
        violations(Path::new("tsk/mod.rs"), "use crate::system::tsk;").len(),
        1
    );
    assert!(violations(Path::new("main.rs"), "use crate::driver::run;").is_empty());
    // Downward and sideways imports, comments, strings and other crates' paths are fine.
    for text in [
        "use crate::evolve::Evolver;\nuse crate::{Error, Result, rng};\n",
        "// see crate::driver::run\n/* crate::driver */\n",
        "use animat_genomes::crate_like;\nmacro_rules! m { () => { $crate::driver }; }\n",
    ] {
        assert!(violations(sys, text).is_empty(), "{text:?}");
    }
    // A module that is in no layer is refused until it is placed.
    assert_eq!(violations(Path::new("newthing.rs"), "").len(), 1);
    assert_eq!(violations(sys, "use crate::newthing::X;").len(), 1);
}

#[test]
fn the_small_circles_stay_broken() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let read = |p: &str| strip_comments(&std::fs::read_to_string(src.join(p)).unwrap());
    // The executor does not know its observers' module (observers know the executor).
    assert!(!read("executor.rs").contains("crate::observe"));
    // The transports' trait does not know the MPI transport (which implements it).
    let transport = read("driver/islands/transport.rs");
    assert!(!transport.contains("mpi::") && !transport.contains("super::launch"));
}
