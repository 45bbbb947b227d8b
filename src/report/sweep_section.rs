//! A sweep's section of the page: its facts, its rows (the Pareto front of GPU ms against error
//! and the default, where there are many), its plot, and where the default stands among the
//! rows, computed from the sweep's JSON alone. What each sweep shows is in `sweeps.rs`.

use std::cmp::Ordering;
use std::fmt::Write as _;
use std::path::Path;

use serde_json::Value;

use super::markdown::{finite, link, load, num, table, took};

/// A sweep on the page: which columns, which is its cost and which its error, what its default
/// is (matched on the keys a row has), and why the default is what it is.
pub(crate) struct Sweep {
    /// The sweep's file name in the data directory (without `.json`), also its section's key.
    pub(crate) file: &'static str,
    pub(crate) title: &'static str,
    pub(crate) command: &'static str,
    /// Top-level keys worth a line (the sweep's size, its reference).
    pub(crate) facts: &'static [(&'static str, &'static str)],
    pub(crate) columns: &'static [(&'static str, &'static str)],
    pub(crate) cost: &'static str,
    pub(crate) error: (&'static str, &'static str),
    pub(crate) defaults: Value,
    /// More rows than this: the table shows the Pareto front and the default only.
    pub(crate) max_rows: usize,
    pub(crate) why: &'static str,
}

/// A sweep's rows (with the extra default row where there is one), which of them is the
/// default, and which are on the Pareto front.
struct Ranked {
    rows: Vec<Value>,
    default_index: Option<usize>,
    front: Vec<usize>,
}

impl Ranked {
    /// The rows of the sweep's JSON; `extra_default` is the default measured apart (added
    /// last), else the default is the first row matching [`Sweep::defaults`].
    fn new(json: &Value, s: &Sweep, extra_default: Option<&Value>) -> Ranked {
        let mut rows: Vec<Value> = json["rows"].as_array().cloned().unwrap_or_default();
        let default_index = match extra_default {
            Some(d) => {
                rows.push(d.clone());
                Some(rows.len() - 1)
            }
            None => rows.iter().position(|r| matches(r, &s.defaults)),
        };
        let front = pareto(&rows, s.cost, s.error.0);
        Ranked {
            rows,
            default_index,
            front,
        }
    }
}

/// Indices of the rows no other row beats on both cost and error (rows without both skipped).
fn pareto(rows: &[Value], cost: &str, error: &str) -> Vec<usize> {
    let points: Vec<Option<(f64, f64)>> = rows
        .iter()
        .map(|r| Some((finite(&r[cost])?, finite(&r[error])?)))
        .collect();
    (0..rows.len())
        .filter(|&i| {
            let Some((c, e)) = points[i] else {
                return false;
            };
            !points.iter().enumerate().any(|(j, p)| {
                j != i && p.is_some_and(|(cj, ej)| cj <= c && ej <= e && (cj < c || ej < e))
            })
        })
        .collect()
}

/// Whether `row` has every value of `defaults` that it has a key for (and at least one).
pub(crate) fn matches(row: &Value, defaults: &Value) -> bool {
    let Some(d) = defaults.as_object() else {
        return false;
    };
    let mut any = false;
    for (k, v) in d {
        if let Some(r) = row.get(k) {
            any = true;
            let same = match (finite(r), finite(v)) {
                (Some(a), Some(b)) => (a - b).abs() <= 1e-6 * b.abs().max(1.0),
                _ => r == v,
            };
            if !same {
                return false;
            }
        }
    }
    any
}

/// A row's settings in words: the columns before its cost, each with its header.
fn settings_of(row: &Value, columns: &[(&str, &str)], cost: &str) -> String {
    let parts: Vec<String> = columns
        .iter()
        .take_while(|(k, _)| *k != cost)
        .map(|(k, h)| format!("{h} {}", num(&row[*k])))
        .collect();
    parts.join(", ")
}

/// The section under the sweep's heading, from `FILE.json` (and `FILE.png`) in `data`; links
/// relative to `out`'s folder.
pub(crate) fn section(
    md: &mut String,
    data: &Path,
    out: &Path,
    s: &Sweep,
    extra_default: Option<&Value>,
) {
    let Some(json) = load(&data.join(format!("{}.json", s.file))) else {
        let _ = writeln!(
            md,
            "Not measured: `{}` is not in the data directory (run `avance report --only {}`).\n",
            format_args!("{}.json", s.file),
            s.file
        );
        return;
    };
    facts(md, data, s, &json);
    let ranked = Ranked::new(&json, s, extra_default);
    let shown = shown(md, s, &ranked);
    rows_table(md, s, &ranked, &shown);
    let plot = data.join(format!("{}.png", s.file));
    if plot.is_file() {
        let _ = writeln!(
            md,
            "![{} — GPU ms against error]({}/{}.png)\n",
            s.title,
            link(data, out),
            s.file
        );
    }
    default_and_why(md, s, &ranked);
}

/// The sweep's command, its facts (size, reference) and how long it took.
fn facts(md: &mut String, data: &Path, s: &Sweep, json: &Value) {
    let _ = write!(md, "`{}`", s.command);
    let facts: Vec<String> = s
        .facts
        .iter()
        .filter(|(k, _)| !json[*k].is_null())
        .map(|(k, label)| format!("{label} {}", num(&json[*k])))
        .collect();
    if !facts.is_empty() {
        let _ = write!(md, ": {}", facts.join(", "));
    }
    let _ = writeln!(md, ". {}\n", took(data, s.file));
}

/// The rows the table shows: every row, or past [`Sweep::max_rows`] the front and the default
/// in order of cost, with a line that says so.
fn shown(md: &mut String, s: &Sweep, ranked: &Ranked) -> Vec<usize> {
    let error_name = s.error.1;
    if ranked.rows.len() > s.max_rows {
        let mut v = ranked.front.clone();
        if let Some(d) = ranked.default_index.filter(|d| !v.contains(d)) {
            v.push(d);
        }
        v.sort_by(|&a, &b| {
            finite(&ranked.rows[a][s.cost])
                .partial_cmp(&finite(&ranked.rows[b][s.cost]))
                .unwrap_or(Ordering::Equal)
        });
        let _ = writeln!(
            md,
            "{} rows; shown: the Pareto front of GPU ms against {error_name} ({} rows) and the \
             default. Every row is in `{}.json`.\n",
            ranked.rows.len(),
            ranked.front.len(),
            s.file
        );
        v
    } else {
        (0..ranked.rows.len()).collect()
    }
}

/// The table of the `shown` rows, each marked `default` and/or `front`.
fn rows_table(md: &mut String, s: &Sweep, ranked: &Ranked, shown: &[usize]) {
    let mut headers: Vec<&str> = s.columns.iter().map(|(_, h)| *h).collect();
    headers.push("");
    let table_rows: Vec<Vec<String>> = shown
        .iter()
        .map(|&i| {
            let r = &ranked.rows[i];
            let mut cells: Vec<String> = s.columns.iter().map(|(k, _)| num(&r[*k])).collect();
            let mut marks = Vec::new();
            if Some(i) == ranked.default_index {
                marks.push("default");
            }
            if ranked.front.contains(&i) {
                marks.push("front");
            }
            cells.push(marks.join(", "));
            cells
        })
        .collect();
    let right = s
        .columns
        .iter()
        .position(|(k, _)| *k == s.cost)
        .unwrap_or(0);
    table(md, &headers, &table_rows, right);
}

/// Why the default is what it is, and where it stands, computed from the rows: its cost and
/// error, whether it is on the front, the rows that beat it, the sweep's lowest error.
fn default_and_why(md: &mut String, s: &Sweep, ranked: &Ranked) {
    let _ = write!(md, "**Default and why.** {}", s.why);
    match ranked.default_index.map(|d| &ranked.rows[d]) {
        None => {
            let _ = writeln!(
                md,
                "The default ({}) is not among the rows of this sweep.\n",
                s.defaults
            );
        }
        Some(d) => {
            let (error, error_name) = s.error;
            let (cost, err) = (finite(&d[s.cost]), finite(&d[error]));
            let _ = write!(
                md,
                " Measured: {} — {} ms, {error_name} {}",
                settings_of(d, s.columns, s.cost),
                num(&d[s.cost]),
                num(&d[error])
            );
            let on_front = ranked
                .default_index
                .is_some_and(|i| ranked.front.contains(&i));
            let _ = write!(
                md,
                "; {} the Pareto front",
                if on_front { "on" } else { "not on" }
            );
            if let (Some(c), Some(e)) = (cost, err) {
                better_than_default(md, s, &ranked.rows, c, e);
                lowest_error(md, s, &ranked.rows, c, e);
            }
            let _ = writeln!(md, ".\n");
        }
    }
}

/// The rows that cost no more than the default (`c` ms) and err less (than `e`), and the best
/// of them.
fn better_than_default(md: &mut String, s: &Sweep, rows: &[Value], c: f64, e: f64) {
    let (error, error_name) = s.error;
    let better: Vec<&Value> = rows
        .iter()
        .filter(|r| {
            finite(&r[s.cost]).is_some_and(|rc| rc <= c)
                && finite(&r[error]).is_some_and(|re| re < e)
        })
        .collect();
    if let Some(best) = better.iter().min_by(|a, b| {
        finite(&a[error])
            .partial_cmp(&finite(&b[error]))
            .unwrap_or(Ordering::Equal)
    }) {
        let _ = write!(
            md,
            ". {} row(s) cost no more and err less; the best of them: {} — {} ms, {error_name} {}",
            better.len(),
            settings_of(best, s.columns, s.cost),
            num(&best[s.cost]),
            num(&best[error])
        );
    }
}

/// The sweep's lowest error, where it is below the default's (`e`), and its cost as a multiple
/// of the default's (`c` ms).
fn lowest_error(md: &mut String, s: &Sweep, rows: &[Value], c: f64, e: f64) {
    let (error, error_name) = s.error;
    if let Some(lowest) = rows
        .iter()
        .filter(|r| finite(&r[s.cost]).is_some() && finite(&r[error]).is_some())
        .min_by(|a, b| {
            finite(&a[error])
                .partial_cmp(&finite(&b[error]))
                .unwrap_or(Ordering::Equal)
        })
    {
        if let (Some(lc), Some(le)) = (finite(&lowest[s.cost]), finite(&lowest[error])) {
            if le < e {
                let _ = write!(
                    md,
                    ". The lowest {error_name} of the sweep, {}, costs {:.2}× the default's GPU ms ({})",
                    num(&lowest[error]),
                    lc / c,
                    settings_of(lowest, s.columns, s.cost)
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn the_front_keeps_only_rows_nothing_beats_on_both() {
        let rows = vec![
            json!({"ms": 1.0, "e": 0.5}),
            json!({"ms": 2.0, "e": 0.4}),
            json!({"ms": 2.0, "e": 0.6}),  // beaten by the first
            json!({"ms": null, "e": 0.1}), // no cost: off the front
            json!({"ms": 3.0, "e": 0.4}),  // ties the second on error, costs more
            json!({"ms": 4.0, "e": 0.1}),
        ];
        assert_eq!(pareto(&rows, "ms", "e"), vec![0, 1, 5]);
    }

    #[test]
    fn a_default_matches_on_the_keys_a_row_has() {
        let defaults = json!({"samples": 32, "max_radius": 16.0, "resolution": "full"});
        assert!(matches(
            &json!({"samples": 32, "resolution": "full", "rmse": 1}),
            &defaults
        ));
        assert!(!matches(
            &json!({"samples": 32, "resolution": "half"}),
            &defaults
        ));
        assert!(!matches(
            &json!({"samples": null, "resolution": null}),
            &defaults
        ));
        assert!(
            !matches(&json!({"rmse": 1}), &defaults),
            "no shared key is no match"
        );
        assert!(matches(
            &json!({"sigma": 2.0000001}),
            &json!({"sigma": 2.0})
        ));
    }
}
