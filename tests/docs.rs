//! The manual's links (issue 25): every Markdown link and image of README.md and docs/**/*.md,
//! and every HTML `src`/`href`, names a file that exists (relative to its page), and every
//! `#fragment` into a Markdown page names one of its headings' GitHub anchors. Code (fenced
//! blocks and inline spans) and HTML comments are not links. Also: the README stays short, and
//! the manual's index links every effect page.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

/// The README is the front page: a gallery, the quickstart, the commands, links (issue 25 §2).
const README_MAX_LINES: usize = 300;

/// The repository's root.
fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// README.md and every `*.md` under `docs/` (recursively), sorted.
fn pages(root: &Path) -> Vec<PathBuf> {
    let mut pages = vec![root.join("README.md")];
    markdown_under(&root.join("docs"), &mut pages);
    pages.sort();
    pages
}

/// Every `*.md` file under `dir`, recursively.
fn markdown_under(dir: &Path, out: &mut Vec<PathBuf>) {
    let entries = std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    for entry in entries {
        let path = entry.unwrap().path();
        if path.is_dir() {
            markdown_under(&path, out);
        } else if path.extension().is_some_and(|e| e == "md") {
            out.push(path);
        }
    }
}

/// The opening of a fenced code block (three or more backticks or tildes), as (char, length).
fn fence_of(line: &str) -> Option<(char, usize)> {
    let trimmed = line.trim_start();
    let first = trimmed.chars().next()?;
    if first != '`' && first != '~' {
        return None;
    }
    let length = trimmed.chars().take_while(|&c| c == first).count();
    (length >= 3).then_some((first, length))
}

/// `text` with the lines of fenced code blocks (fences included) blanked, so that line numbers
/// and headings outside them are kept.
fn without_fences(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut open: Option<(char, usize)> = None;
    for line in text.lines() {
        match open {
            None => match fence_of(line) {
                Some(fence) => open = Some(fence),
                None => out.push_str(line),
            },
            Some((c, length)) => {
                let trimmed = line.trim();
                let run = trimmed.chars().take_while(|&x| x == c).count();
                if run >= length && run == trimmed.chars().count() {
                    open = None;
                }
            }
        }
        out.push('\n');
    }
    out
}

/// `line` without its inline code spans: a run of n backticks up to the next run of exactly n.
/// A run with no closing run is kept as text.
fn without_code_spans(line: &str) -> String {
    let chars: Vec<char> = line.chars().collect();
    let mut out = String::with_capacity(line.len());
    let mut i = 0;
    while i < chars.len() {
        if chars[i] != '`' {
            out.push(chars[i]);
            i += 1;
            continue;
        }
        let run_end = (i..chars.len())
            .find(|&k| chars[k] != '`')
            .unwrap_or(chars.len());
        let run = run_end - i;
        let mut j = run_end;
        let mut close = None;
        while j < chars.len() {
            if chars[j] == '`' {
                let end = (j..chars.len())
                    .find(|&k| chars[k] != '`')
                    .unwrap_or(chars.len());
                if end - j == run {
                    close = Some(end);
                    break;
                }
                j = end;
            } else {
                j += 1;
            }
        }
        match close {
            Some(end) => i = end,
            None => {
                out.extend(&chars[i..run_end]);
                i = run_end;
            }
        }
    }
    out
}

/// `text` without its HTML comments (`<!-- … -->`, across lines).
fn without_comments(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(start) = rest.find("<!--") {
        out.push_str(&rest[..start]);
        match rest[start + 4..].find("-->") {
            Some(end) => rest = &rest[start + 4 + end + 3..],
            None => {
                rest = "";
            }
        }
    }
    out.push_str(rest);
    out
}

/// What a reader sees as prose: no fenced blocks, no HTML comments, no inline code.
fn prose(text: &str) -> String {
    without_comments(&without_fences(text))
        .lines()
        .map(without_code_spans)
        .collect::<Vec<_>>()
        .join("\n")
}

/// The target of an inline link or image whose `](` ends just before `rest`.
fn inline_target(rest: &str) -> String {
    let rest = rest.trim_start_matches([' ', '\t']);
    if let Some(angled) = rest.strip_prefix('<') {
        return angled.split('>').next().unwrap_or("").to_string();
    }
    let mut depth = 0usize;
    let mut target = String::new();
    for c in rest.chars() {
        match c {
            ' ' | '\t' | '\n' => break,
            '(' => depth += 1,
            ')' if depth == 0 => break,
            ')' => depth -= 1,
            _ => {}
        }
        target.push(c);
    }
    target
}

/// A reference definition's target: `[label]: target` at the start of a line.
fn definition_target(line: &str) -> Option<String> {
    let indent = line.len() - line.trim_start_matches(' ').len();
    let rest = line[indent..].strip_prefix('[').filter(|_| indent <= 3)?;
    let close = rest.find("]:")?;
    if close == 0 || rest[..close].contains(']') {
        return None;
    }
    let target = rest[close + 2..].split_whitespace().next()?;
    Some(
        target
            .trim_start_matches('<')
            .trim_end_matches('>')
            .to_string(),
    )
}

/// The values of HTML `src="…"` and `href="…"` attributes (either quote).
fn html_targets(prose: &str, out: &mut Vec<String>) {
    for attribute in ["src=", "href="] {
        let mut from = 0;
        while let Some(found) = prose[from..].find(attribute) {
            let at = from + found;
            from = at + attribute.len();
            let boundary = prose[..at]
                .chars()
                .next_back()
                .is_none_or(char::is_whitespace);
            let quote = prose[from..].chars().next();
            if let (true, Some(q @ ('"' | '\''))) = (boundary, quote) {
                let value = &prose[from + 1..];
                if let Some(end) = value.find(q) {
                    out.push(value[..end].to_string());
                }
            }
        }
    }
}

/// Every link target of a page's prose: inline links and images, reference definitions, HTML.
fn targets(prose: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(found) = prose[from..].find("](") {
        let at = from + found + 2;
        out.push(inline_target(&prose[at..]));
        from = at;
    }
    out.extend(prose.lines().filter_map(definition_target));
    html_targets(prose, &mut out);
    out
}

/// The anchor GitHub gives a heading: its text lowercased, link targets dropped, each space a
/// '-', every other character that is not a letter, a digit, '-' or '_' removed.
fn anchor(heading: &str) -> String {
    let mut text = String::new();
    let mut rest = heading.trim();
    while let Some(open) = rest.find("](") {
        text.push_str(&rest[..open]);
        rest = &rest[open + 2..];
        match rest.find(')') {
            Some(close) => rest = &rest[close + 1..],
            None => rest = "",
        }
    }
    text.push_str(rest);
    let mut anchor = String::with_capacity(text.len());
    for c in text.chars() {
        if c == ' ' {
            anchor.push('-');
        } else if c.is_alphanumeric() || c == '-' || c == '_' {
            anchor.extend(c.to_lowercase());
        }
    }
    anchor
}

/// The text of an ATX heading (`#` to `######`), without its closing `#`s.
fn heading_text(line: &str) -> Option<&str> {
    let indent = line.len() - line.trim_start_matches(' ').len();
    if indent > 3 {
        return None;
    }
    let rest = &line[indent..];
    let level = rest.chars().take_while(|&c| c == '#').count();
    let text = &rest[level..];
    if !(1..=6).contains(&level) || !(text.is_empty() || text.starts_with([' ', '\t'])) {
        return None;
    }
    let text = text.trim();
    let unclosed = text.trim_end_matches('#');
    Some(if unclosed.ends_with(' ') || unclosed.is_empty() {
        unclosed.trim_end()
    } else {
        text
    })
}

/// The anchors of a page's headings, repeated ones numbered `-1`, `-2`… as GitHub does.
fn anchors(text: &str) -> HashSet<String> {
    let mut seen: HashMap<String, usize> = HashMap::new();
    let mut out = HashSet::new();
    for line in without_fences(text).lines() {
        let Some(heading) = heading_text(line) else {
            continue;
        };
        let base = anchor(heading);
        let count = seen.entry(base.clone()).or_insert(0);
        out.insert(if *count == 0 {
            base.clone()
        } else {
            format!("{base}-{count}")
        });
        *count += 1;
    }
    out
}

/// `%XX` escapes decoded (a path with a space is written `%20`).
fn percent_decoded(path: &str) -> String {
    let bytes = path.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = bytes
            .get(i + 1..i + 3)
            .and_then(|h| std::str::from_utf8(h).ok());
        match hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
            Some(byte) if bytes[i] == b'%' => {
                out.push(byte);
                i += 3;
            }
            _ => {
                out.push(bytes[i]);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Whether a link leaves the repository (a web page, a mail address): not checked.
fn is_external(target: &str) -> bool {
    ["http://", "https://", "mailto:"]
        .iter()
        .any(|scheme| target.starts_with(scheme))
}

/// The file a link target names, from the page it is on (`/…` from the repository's root).
fn resolve(root: &Path, page: &Path, path: &str) -> PathBuf {
    let path = percent_decoded(path);
    match path.strip_prefix('/') {
        _ if path.is_empty() => page.to_path_buf(),
        Some(from_root) => root.join(from_root),
        None => page.parent().unwrap().join(&path),
    }
}

/// Whether `target`, a link on `page`, names an existing file and (for a `#fragment` into a
/// Markdown file) one of its headings.
fn resolves(root: &Path, page: &Path, target: &str) -> bool {
    let (path, fragment) = match target.split_once('#') {
        Some((path, fragment)) => (path, Some(fragment)),
        None => (target, None),
    };
    let file = resolve(root, page, path);
    if !file.exists() {
        return false;
    }
    match fragment {
        Some(fragment) if !fragment.is_empty() && file.is_file() => {
            if file.extension().is_none_or(|e| e != "md") {
                return true;
            }
            let text = std::fs::read_to_string(&file).unwrap();
            anchors(&text).contains(fragment)
        }
        _ => true,
    }
}

/// The dead links of `page`, each as `page: target` (the page relative to `root`).
fn dead_links(root: &Path, page: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(page).unwrap_or_else(|e| panic!("{}: {e}", page.display()));
    let name = page
        .strip_prefix(root)
        .unwrap_or(page)
        .display()
        .to_string();
    targets(&prose(&text))
        .into_iter()
        .filter(|target| !is_external(target) && !resolves(root, page, target))
        .map(|target| format!("{name}: {target}"))
        .collect()
}

#[test]
fn every_link_and_image_of_the_manual_resolves() {
    let root = root();
    let pages = pages(&root);
    assert!(
        pages.len() > 10,
        "the manual's pages were not found: {pages:?}"
    );
    let dead: Vec<String> = pages.iter().flat_map(|p| dead_links(&root, p)).collect();
    assert!(
        dead.is_empty(),
        "{} dead links:\n{}",
        dead.len(),
        dead.join("\n")
    );
}

/// The manual's measured tables are the report's (`avance report` writes them from
/// docs/report/): a number typed into a block, or a block left behind by a new measurement,
/// fails here.
#[test]
fn the_manual_tables_are_what_the_reports_files_give() {
    let docs = root().join("docs");
    let data = docs.join("report");
    let mut stale = Vec::new();
    for dir in [docs.clone(), docs.join("effects"), root()] {
        stale.extend(avance::report::pages::stale(&dir, &data).unwrap());
    }
    assert!(
        stale.is_empty(),
        "pages whose <!-- report:KEY --> blocks differ from docs/report/ (run `avance report \
         --resume` to rewrite them): {stale:?}"
    );
    // Every section of the report is shown in some page.
    let mut text = String::new();
    for page in pages(&root()) {
        text.push_str(&std::fs::read_to_string(page).unwrap());
    }
    for key in avance::report::page::SECTIONS {
        assert!(
            text.contains(&format!("<!-- report:{key} -->")),
            "no page shows '{key}'"
        );
    }
}

/// docs/REPORT.md is the page its files give, byte for byte.
#[test]
fn the_report_page_is_what_its_files_give() {
    let docs = root().join("docs");
    let page = avance::report::page::page(&docs.join("report"), &docs.join("REPORT.md")).unwrap();
    let written = std::fs::read_to_string(docs.join("REPORT.md")).unwrap();
    assert!(
        page == written,
        "docs/REPORT.md differs from what docs/report/ gives"
    );
}

#[test]
fn the_readme_is_short() {
    let text = std::fs::read_to_string(root().join("README.md")).unwrap();
    let lines = text.lines().count();
    assert!(
        lines <= README_MAX_LINES,
        "README.md has {lines} lines, more than {README_MAX_LINES}: move detail into docs/"
    );
}

#[test]
fn the_index_links_every_effect_page() {
    let root = root();
    let index = root.join("docs").join("README.md");
    let text = std::fs::read_to_string(&index).unwrap();
    let linked: HashSet<PathBuf> = targets(&prose(&text))
        .iter()
        .filter(|t| !is_external(t))
        .filter_map(|t| {
            let path = t.split('#').next().unwrap_or("");
            resolve(&root, &index, path).canonicalize().ok()
        })
        .collect();
    let effects = root.join("docs").join("effects");
    let mut missing = Vec::new();
    for entry in std::fs::read_dir(&effects).unwrap() {
        let path = entry.unwrap().path().canonicalize().unwrap();
        if !linked.contains(&path) {
            missing.push(path.display().to_string());
        }
    }
    assert!(
        missing.is_empty(),
        "docs/README.md does not link: {missing:?}"
    );
}

#[test]
fn anchors_are_githubs() {
    assert_eq!(
        anchor("The frame at the classic cost"),
        "the-frame-at-the-classic-cost"
    );
    assert_eq!(anchor("`avance render`"), "avance-render");
    assert_eq!(
        anchor("Bloom (`--bloom mip|course|off`, default `mip`)"),
        "bloom---bloom-mipcourseoff-default-mip"
    );
    assert_eq!(
        anchor("The point lamp's cube map (2026-12-15)"),
        "the-point-lamps-cube-map-2026-12-15"
    );
    assert_eq!(anchor("Speed: [a link](x.md) é_"), "speed-a-link-é_");
    let page = "# Title\n## Same\n```\n## Not a heading\n```\n## Same\n### Closed ###\n";
    let found = anchors(page);
    for expected in ["title", "same", "same-1", "closed"] {
        assert!(found.contains(expected), "{expected} not in {found:?}");
    }
    assert!(!found.contains("not-a-heading"), "{found:?}");
}

/// The checker itself finds what it looks for: a page with dead links, dead anchors and links
/// that must be skipped (code, comments, the web).
#[test]
fn the_checker_finds_dead_links() {
    let dir = std::env::temp_dir().join(format!("avance-docs-test-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    std::fs::write(
        dir.join("sub").join("other.md"),
        "# Other\n## Real heading\n",
    )
    .unwrap();
    std::fs::write(dir.join("picture.png"), b"png").unwrap();
    let page = dir.join("page.md");
    let text = "\
# Top heading

[ok](sub/other.md) [ok anchor](sub/other.md#real-heading) ![ok](picture.png)
[gone](missing.md) ![gone](nope.png) [bad anchor](sub/other.md#no-such-heading)
[self](#top-heading) [bad self](#nowhere) [web](https://example.com/x.md)
`[code](ignored.md)` and ``[code](ignored-too.md)``
<!-- [comment](hidden.md) -->
<img src=\"gone.png\" alt=\"x\"> <a href=\"sub/other.md\">ok</a>

[defined]: undefined.md

```
[fenced](fenced.md)
```
";
    std::fs::write(&page, text).unwrap();
    let mut dead = dead_links(&dir, &page);
    std::fs::remove_dir_all(&dir).unwrap();
    dead.sort();
    let mut expected: Vec<String> = [
        "missing.md",
        "nope.png",
        "sub/other.md#no-such-heading",
        "#nowhere",
        "undefined.md",
        "gone.png",
    ]
    .iter()
    .map(|t| format!("page.md: {t}"))
    .collect();
    expected.sort();
    assert_eq!(dead, expected);
}
