//! The manual's measured tables. A page of `docs/effects/` holds blocks
//!
//! ```text
//! <!-- report:KEY -->
//! …
//! <!-- /report:KEY -->
//! ```
//!
//! whose text is what the report page puts under KEY's heading ([`page::section`]), written from
//! the same files in `docs/report/`: `avance report` rewrites them after the page, and a test
//! checks that every block is what those files give. A page's numbers cannot drift from the
//! report's, and no one types them.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

use super::page;

const OPEN: &str = "<!-- report:";
const CLOSE: &str = "<!-- /report:";
const END: &str = " -->";

/// What a block says when the report's files do not hold its section yet.
fn not_measured(key: &str) -> String {
    format!("_Not measured yet: `avance report --only {key}` writes this table._\n")
}

/// `text` (the page at `page_path`) with every block's body replaced by the report's section,
/// its links relative to the page. An unknown key or a block without its end is an error naming
/// the page.
pub fn fill(text: &str, page_path: &Path, data: &Path) -> Result<String> {
    let error = |message: String| Error::Input {
        path: page_path.to_path_buf(),
        message,
    };
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(at) = rest.find(OPEN) {
        let after = &rest[at + OPEN.len()..];
        let key_end = after
            .find(END)
            .ok_or_else(|| error(format!("a '{OPEN}' without its '{END}'")))?;
        let key = &after[..key_end];
        if page::title(key).is_none() {
            return Err(error(format!(
                "'{OPEN}{key}{END}': no such report section (one of {})",
                page::SECTIONS.join(", ")
            )));
        }
        let close = format!("{CLOSE}{key}{END}");
        let body_start = at + OPEN.len() + key_end + END.len();
        let close_at = rest[body_start..]
            .find(&close)
            .ok_or_else(|| error(format!("'{OPEN}{key}{END}' is not closed by '{close}'")))?;
        out.push_str(&rest[..body_start]);
        out.push('\n');
        let body = page::section(data, page_path, key).unwrap_or_else(|| not_measured(key));
        out.push_str(body.trim_end());
        out.push('\n');
        out.push_str(&close);
        rest = &rest[body_start + close_at + close.len()..];
    }
    out.push_str(rest);
    Ok(out)
}

/// The Markdown pages under `dir` (not recursive), sorted.
fn pages(dir: &Path) -> Result<Vec<PathBuf>> {
    let entries = std::fs::read_dir(dir).map_err(|source| Error::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut found: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    found.sort();
    Ok(found)
}

fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// The pages under `dir` whose blocks are not what the report's files in `data` give.
pub fn stale(dir: &Path, data: &Path) -> Result<Vec<PathBuf>> {
    let mut stale = Vec::new();
    for path in pages(dir)? {
        let text = read(&path)?;
        if fill(&text, &path, data)? != text {
            stale.push(path);
        }
    }
    Ok(stale)
}

/// Rewrites the blocks of every page under `dir` from `data`; returns the pages it changed.
pub fn fill_pages(dir: &Path, data: &Path) -> Result<Vec<PathBuf>> {
    let mut changed = Vec::new();
    for path in pages(dir)? {
        let text = read(&path)?;
        let filled = fill(&text, &path, data)?;
        if filled != text {
            std::fs::write(&path, filled).map_err(|source| Error::Io {
                path: path.clone(),
                source,
            })?;
            changed.push(path);
        }
    }
    Ok(changed)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn empty_data() -> PathBuf {
        std::env::temp_dir().join("avance-pages-test-no-data")
    }

    #[test]
    fn a_block_is_rewritten_and_the_text_around_it_kept() {
        let page = Path::new("docs/effects/dof.md");
        let text =
            "# DOF\n\nbefore\n<!-- report:dof -->\nstale 0.123\n<!-- /report:dof -->\nafter\n";
        let filled = fill(text, page, &empty_data()).unwrap();
        assert!(!filled.contains("stale 0.123"), "{filled}");
        assert!(
            filled.starts_with("# DOF\n\nbefore\n<!-- report:dof -->\n"),
            "{filled}"
        );
        assert!(
            filled.ends_with("<!-- /report:dof -->\nafter\n"),
            "{filled}"
        );
        assert!(filled.contains("avance report --only dof"), "{filled}");
        // Filling is idempotent: a filled page is current.
        assert_eq!(fill(&filled, page, &empty_data()).unwrap(), filled);
    }

    #[test]
    fn an_unknown_key_or_an_open_block_is_an_error_naming_the_page() {
        let page = Path::new("docs/effects/x.md");
        let unknown = fill(
            "<!-- report:nope -->\n<!-- /report:nope -->\n",
            page,
            &empty_data(),
        );
        let message = unknown.unwrap_err().to_string();
        assert!(
            message.contains("x.md") && message.contains("nope"),
            "{message}"
        );
        let open = fill("<!-- report:dof -->\nno end\n", page, &empty_data());
        assert!(open.unwrap_err().to_string().contains("not closed"));
    }
}
