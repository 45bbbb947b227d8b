//! The house rules of issue 25, checked on the sources: no file over about 800 lines, no function
//! over about 60 (the bound is 70: "about"), and no two modules that import each other.
//!
//! A module is a file; it imports another when its code (not its comments) names a path into it:
//! `use crate::a::b`, `super::b::c`, `avance::a` from the binary, in a `use` or inline. A parent
//! declaring and re-exporting its children (`mod x; pub use x::Y;`, paths relative to itself) is
//! not an import; a child naming its parent through `super::` is.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Issue 25: "no file over about 800 lines".
const MAX_FILE_LINES: usize = 800;
/// Issue 25: "no function over about 60": 60 and a sixth for "about".
const MAX_FUNCTION_LINES: usize = 70;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

fn all_sources() -> Vec<PathBuf> {
    let mut files = Vec::new();
    sources(&root(), &mut files);
    files.sort();
    files
}

/// The file's code with comments, string literals and char literals blanked (line structure
/// kept), so that braces and paths are only the code's.
fn code_of(text: &str) -> String {
    let bytes: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        let next = bytes.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < bytes.len() && bytes[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            i += 2;
            while i + 1 < bytes.len() && !(bytes[i] == '*' && bytes[i + 1] == '/') {
                if bytes[i] == '\n' {
                    out.push('\n');
                }
                i += 1;
            }
            i += 2;
        } else if c == 'r' && (next == Some('"') || next == Some('#')) && raw_string_at(&bytes, i) {
            let mut j = i + 1;
            let mut hashes = 0;
            while bytes[j] == '#' {
                hashes += 1;
                j += 1;
            }
            j += 1;
            loop {
                if j >= bytes.len() {
                    break;
                }
                if bytes[j] == '"' && (0..hashes).all(|h| bytes.get(j + 1 + h) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                if bytes[j] == '\n' {
                    out.push('\n');
                }
                j += 1;
            }
            out.push_str("\"\"");
            i = j;
        } else if c == '"' {
            i += 1;
            while i < bytes.len() && bytes[i] != '"' {
                if bytes[i] == '\\' {
                    i += 1;
                }
                if bytes.get(i) == Some(&'\n') {
                    out.push('\n');
                }
                i += 1;
            }
            out.push_str("\"\"");
            i += 1;
        } else if c == '\'' && char_literal_len(&bytes, i) > 0 {
            out.push_str("' '");
            i += char_literal_len(&bytes, i);
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

fn raw_string_at(bytes: &[char], i: usize) -> bool {
    let before = i.checked_sub(1).map(|j| bytes[j]);
    if before.is_some_and(|b| b.is_alphanumeric() || b == '_') {
        return false;
    }
    let mut j = i + 1;
    while bytes.get(j) == Some(&'#') {
        j += 1;
    }
    bytes.get(j) == Some(&'"')
}

/// The length of a char literal starting at `i` ('a', '\n', '\u{..}'), or 0 for a lifetime.
fn char_literal_len(bytes: &[char], i: usize) -> usize {
    match (bytes.get(i + 1), bytes.get(i + 2)) {
        (Some('\\'), _) => (i + 2..bytes.len().min(i + 12))
            .find(|&j| bytes[j] == '\'')
            .map_or(0, |j| j - i + 1),
        (Some(_), Some('\'')) => 3,
        _ => 0,
    }
}

/// Every function's name and length in lines, from its `fn` line to its closing brace.
fn functions(code: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = code.lines().collect();
    let mut found = Vec::new();
    for (start, line) in lines.iter().enumerate() {
        let Some(name) = fn_name(line) else { continue };
        let (mut depth, mut opened) = (0i32, false);
        for (offset, body) in lines[start..].iter().enumerate() {
            for c in body.chars() {
                match c {
                    '{' => (depth, opened) = (depth + 1, true),
                    '}' => depth -= 1,
                    _ => {}
                }
            }
            if !opened && body.trim_end().ends_with(';') {
                break;
            }
            if opened && depth <= 0 {
                found.push((name.clone(), start + 1, offset + 1));
                break;
            }
        }
    }
    found
}

fn fn_name(line: &str) -> Option<String> {
    let words: Vec<&str> = line.split_whitespace().collect();
    let at = words.iter().position(|w| *w == "fn")?;
    let before_ok = words[..at].iter().all(|w| {
        matches!(*w, "pub" | "const" | "unsafe" | "async" | "extern" | "\"\"")
            || w.starts_with("pub(")
    });
    let name = words.get(at + 1)?;
    let name: String = name
        .chars()
        .take_while(|c| c.is_alphanumeric() || *c == '_')
        .collect();
    (before_ok && !name.is_empty()).then_some(name)
}

#[test]
fn no_file_is_over_about_800_lines() {
    let long: Vec<String> = all_sources()
        .iter()
        .filter_map(|path| {
            let lines = std::fs::read_to_string(path).unwrap().lines().count();
            (lines > MAX_FILE_LINES).then(|| format!("{}: {lines} lines", path.display()))
        })
        .collect();
    assert!(
        long.is_empty(),
        "files over {MAX_FILE_LINES} lines:\n{}",
        long.join("\n")
    );
}

#[test]
fn no_function_is_over_about_60_lines() {
    let mut long = Vec::new();
    for path in all_sources() {
        let code = code_of(&std::fs::read_to_string(&path).unwrap());
        for (name, line, length) in functions(&code) {
            if length > MAX_FUNCTION_LINES {
                long.push(format!("{}:{line} {name}: {length} lines", path.display()));
            }
        }
    }
    assert!(
        long.is_empty(),
        "functions over {MAX_FUNCTION_LINES} lines:\n{}",
        long.join("\n")
    );
}

#[test]
fn the_function_counter_counts_a_function_and_skips_strings_and_comments() {
    let code = code_of("fn a() {\n    let s = \"{\"; // }\n    let c = '{';\n}\nfn b();\n");
    assert_eq!(functions(&code), vec![("a".to_string(), 1, 4)]);
}

/// A module's path from its file: src/a/b.rs and src/a/b/mod.rs are `a::b`; src/lib.rs is the
/// library's root `crate`, src/main.rs the binary's root `bin`, src/cli/.. `bin::cli::..`.
fn module_of(path: &Path) -> Vec<String> {
    let relative = path.strip_prefix(root()).unwrap();
    let mut parts: Vec<String> = relative
        .iter()
        .map(|p| p.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    if parts
        .last()
        .is_some_and(|p| p == "mod" || p == "lib" || p == "main")
    {
        let last = parts.pop().unwrap();
        if last == "main" {
            parts.insert(0, "bin".into());
            return parts;
        }
    }
    match parts.first().map(String::as_str) {
        Some("cli") => parts.insert(0, "bin".into()),
        _ => parts.insert(0, "crate".into()),
    }
    parts
}

/// Expands `a::{b, c::{d, e}}` into its paths.
fn expand(tree: &str) -> Vec<String> {
    let tree = tree.trim();
    let Some(open) = tree.find('{') else {
        return vec![tree.to_string()];
    };
    let prefix = &tree[..open];
    let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
    let (mut items, mut depth, mut start) = (Vec::new(), 0, 0);
    for (i, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                items.push(&inner[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    items.push(&inner[start..]);
    items
        .into_iter()
        .filter(|i| !i.trim().is_empty())
        .flat_map(|i| expand(i).into_iter().map(|p| format!("{prefix}{p}")))
        .collect()
}

/// Every path the code names that starts at `crate`, `super`, `self` or `avance`, resolved to
/// an absolute module path (its segments, items included).
fn named_paths(code: &str, module: &[String]) -> Vec<Vec<String>> {
    let mut paths = Vec::new();
    let mut uses = String::new();
    let mut rest = code;
    while let Some(at) = rest.find("use ") {
        let head_ok = rest[..at].chars().last().map_or(true, |c| {
            c.is_whitespace() || c == ';' || c == '{' || c == '}'
        });
        let tail = &rest[at + 4..];
        let end = tail.find(';').unwrap_or(tail.len());
        if head_ok {
            for p in expand(&tail[..end]) {
                uses.push_str(&p);
                uses.push(' ');
            }
        }
        rest = &tail[end..];
    }
    let text = format!("{code} {uses}");
    let is_path_char = |c: char| c.is_alphanumeric() || c == '_' || c == ':';
    for token in text.split(|c: char| !is_path_char(c)) {
        let segments: Vec<&str> = token.split("::").filter(|s| !s.is_empty()).collect();
        let Some(first) = segments.first() else {
            continue;
        };
        // The module `super` and `self` start from: a mod.rs is its folder's module.
        let mut base: Vec<String> = module.to_vec();
        let mut segments = &segments[..];
        match *first {
            "crate" | "avance" => {
                base = vec!["crate".into()];
                segments = &segments[1..];
            }
            "super" | "self" => {
                while let Some(&s) = segments.first() {
                    match s {
                        "super" => {
                            base.pop();
                        }
                        "self" => {}
                        _ => break,
                    }
                    segments = &segments[1..];
                }
            }
            _ => continue,
        }
        if base.first().is_some_and(|b| b == "bin") && *first == "crate" {
            base = vec!["bin".into()];
        }
        let mut path = base;
        path.extend(segments.iter().map(|s| s.to_string()));
        paths.push(path);
    }
    paths
}

#[test]
fn no_two_modules_import_each_other() {
    let files = all_sources();
    let modules: BTreeMap<Vec<String>, PathBuf> =
        files.iter().map(|f| (module_of(f), f.clone())).collect();
    // The module a path lands in: its longest prefix that is a file's module.
    let target = |path: &[String]| -> Option<Vec<String>> {
        (1..=path.len())
            .rev()
            .map(|n| path[..n].to_vec())
            .find(|p| modules.contains_key(p))
    };
    let mut imports: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for file in &files {
        let module = module_of(file);
        let code = code_of(&std::fs::read_to_string(file).unwrap());
        for path in named_paths(&code, &module) {
            if let Some(to) = target(&path).filter(|t| *t != module) {
                imports.entry(module.clone()).or_default().insert(to);
            }
        }
    }
    let mut cycles = Vec::new();
    for (from, tos) in &imports {
        for to in tos {
            if from < to && imports.get(to).is_some_and(|back| back.contains(from)) {
                cycles.push(format!("{} ↔ {}", from.join("::"), to.join("::")));
            }
        }
    }
    assert!(
        cycles.is_empty(),
        "modules that import each other:\n{}",
        cycles.join("\n")
    );
}

#[test]
fn a_path_through_super_and_braces_is_resolved() {
    let module: Vec<String> = ["crate", "a"].map(String::from).to_vec();
    let paths = named_paths("use super::b::{Thing, other::More};", &module);
    for wanted in [
        ["crate", "b", "Thing"].as_slice(),
        &["crate", "b", "other", "More"],
    ] {
        let wanted: Vec<String> = wanted.iter().map(|s| s.to_string()).collect();
        assert!(paths.contains(&wanted), "{wanted:?} not in {paths:?}");
    }
}
