//! What each URL answers. Everything is read from the served directory at request time;
//! nothing is written. Units are named by their position in `/api/study`'s lists, never by a
//! path, and report files only by a plain name found in `report/`: no request reaches a file
//! outside the directory.
//!
//! | URL | answer |
//! |---|---|
//! | `/` | the page (HTML, its few lines of script inline) |
//! | `/api/study` | the units, their states, the time spent and left ([`crate::Snapshot`]) |
//! | `/api/tune/<id>` | a tune's evaluations, best so far, chosen set and importances |
//! | `/api/finals/<id>` | a method's final runs on a task: each run's test success by env steps |
//! | `/svg/tune/<id>`, `/svg/slice/<id>`, `/svg/parallel/<id>` | a tune's charts |
//! | `/svg/finals/<id>` | a final-run group's curves |
//! | `/report/<file>` | a file of `report/` (`report.md`, its CSVs and figures) |

use gadrl_report::{
    evaluation_chart, parallel_chart, run_curves_chart, slice_grid, RunCurve, TuneData, TunePoints,
};
use serde_json::json;

use crate::cache::FileCache;
use crate::snapshot::{run_now, snapshot, tune_now};
use crate::source::Source;

/// The page.
const PAGE: &str = include_str!("page.html");

/// An answer: status, content type, body.
pub struct Reply {
    /// HTTP status.
    pub status: u16,
    /// Content type.
    pub content_type: &'static str,
    /// Body.
    pub body: Vec<u8>,
}

impl Reply {
    fn ok(content_type: &'static str, body: impl Into<Vec<u8>>) -> Self {
        Self {
            status: 200,
            content_type,
            body: body.into(),
        }
    }

    fn json(value: &impl serde::Serialize) -> Self {
        match serde_json::to_vec(value) {
            Ok(body) => Self::ok("application/json", body),
            Err(e) => Self::error(500, &format!("encoding the answer: {e}")),
        }
    }

    fn error(status: u16, message: &str) -> Self {
        Self {
            status,
            content_type: "text/plain; charset=utf-8",
            body: format!("{message}\n").into_bytes(),
        }
    }

    fn svg(chart: Result<String, String>) -> Self {
        match chart {
            Ok(svg) => Self::ok("image/svg+xml", svg),
            Err(e) => Self::error(500, &format!("drawing the chart: {e}")),
        }
    }
}

/// Whether `name` is a plain file name: letters, digits, `.`, `_`, `-`, `+`, not starting
/// with a dot.
pub fn plain_name(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-' | '+'))
}

/// Percent-decodes a URL path (a malformed escape stays as it is).
fn decode(path: &str) -> String {
    percent_encoding::percent_decode_str(path)
        .decode_utf8_lossy()
        .into_owned()
}

/// A tune's files read into the report's form.
fn tune_data(source: &Source, id: usize, cache: &FileCache) -> Option<TuneData> {
    let t = source.tunes.get(id)?;
    let now = tune_now(t, true, cache);
    Some(TuneData {
        method: t.method.clone(),
        task: t.task.clone(),
        evaluations: now.evaluations.as_ref().clone(),
        best: now.best,
        chosen: now.chosen,
    })
}

fn id_of(tail: &str) -> Option<usize> {
    tail.parse().ok()
}

/// Answers a GET of `url` (path and query).
pub fn answer(source: &Source, cache: &FileCache, url: &str) -> Reply {
    let path = decode(url.split(['?', '#']).next().unwrap_or(""));
    if let Some(name) = path.strip_prefix("/report/") {
        return report_file(source, name);
    }
    let parts: Vec<&str> = path.trim_start_matches('/').splitn(3, '/').collect();
    match parts.as_slice() {
        [""] | ["index.html"] => Reply::ok("text/html; charset=utf-8", PAGE),
        ["api", "study"] => Reply::json(&snapshot(source, cache)),
        ["api", "tune", id] => match id_of(id).and_then(|i| tune_data(source, i, cache)) {
            Some(tune) => tune_json(&tune),
            None => Reply::error(404, "no such tune"),
        },
        ["api", "finals", id] => match id_of(id).and_then(|i| run_curves(source, i, cache)) {
            Some((_, runs)) => Reply::json(&json!({
                "runs": runs.iter().map(|r| json!({
                    "seed": r.seed,
                    "finished": r.finished,
                    "env_steps": r.rows.iter().map(|x| x.env_steps).collect::<Vec<_>>(),
                    "test_success_rate":
                        r.rows.iter().map(|x| x.test_success_rate).collect::<Vec<_>>(),
                })).collect::<Vec<_>>()
            })),
            None => Reply::error(404, "no such final-run group"),
        },
        ["svg", kind, id] => svg(source, cache, kind, id),
        _ => Reply::error(404, "not found"),
    }
}

fn tune_json(tune: &TuneData) -> Reply {
    let mut best: Option<f64> = None;
    let evaluations: Vec<_> = tune
        .evaluations
        .iter()
        .map(|e| {
            if e.has_measured_fitness() {
                best = Some(best.map_or(e.fitness, |b| b.max(e.fitness)));
            }
            json!({
                "index": e.index,
                "fitness": e.fitness.is_finite().then_some(e.fitness),
                "measured": e.has_measured_fitness(),
                "epochs_trained": e.epochs_trained,
                "best_so_far": best,
                "hyperparams": e.hyperparams.iter().map(|(k, v)| (k.to_string(), v.clone()))
                    .collect::<serde_json::Map<_, _>>(),
            })
        })
        .collect();
    let points = TunePoints::of(tune);
    let importances = if points.fitness.len() < 2 {
        json!({ "error": "fewer than two measured evaluations" })
    } else {
        match points.importances() {
            Ok(imp) => json!(imp
                .iter()
                .map(|i| json!({ "key": i.key, "importance": i.importance, "std": i.std }))
                .collect::<Vec<_>>()),
            Err(e) => json!({ "error": e.to_string() }),
        }
    };
    Reply::json(&json!({
        "method": tune.method,
        "task": tune.task,
        "evaluations": evaluations,
        "chosen": tune.chosen.as_ref().map(|c| c.index),
        "importances": importances,
    }))
}

/// A final-run group's curves now.
fn run_curves<'a>(
    source: &'a Source,
    id: usize,
    cache: &FileCache,
) -> Option<(&'a crate::source::FinalGroup, Vec<RunCurve>)> {
    let g = source.finals.get(id)?;
    let runs = g
        .runs
        .iter()
        .map(|(seed, dir)| {
            let (state, rows, _) = run_now(dir, true, cache);
            RunCurve {
                seed: *seed,
                rows: rows.as_ref().clone(),
                finished: state == "done",
            }
        })
        .collect();
    Some((g, runs))
}

/// An empty chart's placeholder: a small SVG that says why.
fn placeholder(text: &str) -> Reply {
    Reply::ok(
        "image/svg+xml",
        format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"420\" height=\"40\"><text x=\"8\" \
             y=\"24\" font-family=\"sans-serif\" font-size=\"14\" fill=\"#666\">{text}</text></svg>"
        ),
    )
}

fn svg(source: &Source, cache: &FileCache, kind: &str, id: &str) -> Reply {
    let Some(id) = id_of(id) else {
        return Reply::error(404, "no such chart");
    };
    if kind == "finals" {
        return match run_curves(source, id, cache) {
            Some((g, runs)) => match run_curves_chart(&g.method, &g.task, &g.stop, &runs) {
                Some(chart) => Reply::svg(chart.svg()),
                None => placeholder("no epoch recorded yet"),
            },
            None => Reply::error(404, "no such final-run group"),
        };
    }
    let Some(tune) = tune_data(source, id, cache) else {
        return Reply::error(404, "no such tune");
    };
    let colour = source.tunes[id].method_index;
    match kind {
        "tune" => evaluation_chart(&tune, colour).map_or_else(
            || placeholder("no evaluation recorded yet"),
            |c| Reply::svg(c.svg()),
        ),
        "slice" => slice_grid(&tune).map_or_else(
            || placeholder("slice plots: fewer than two measured evaluations"),
            |c| Reply::svg(c.svg()),
        ),
        "parallel" => parallel_chart(&tune).map_or_else(
            || placeholder("parallel coordinates: fewer than two measured evaluations"),
            |c| Reply::svg(c.svg()),
        ),
        _ => Reply::error(404, "no such chart"),
    }
}

fn report_file(source: &Source, name: &str) -> Reply {
    if !plain_name(name) {
        return Reply::error(
            403,
            "refused: not a plain file name inside the study's report/",
        );
    }
    let dir = source.dir.join("report");
    let path = dir.join(name);
    // A link inside report/ pointing elsewhere is refused as well.
    let inside = match (dir.canonicalize(), path.canonicalize()) {
        (Ok(d), Ok(p)) => p.starts_with(&d) && p.is_file(),
        _ => false,
    };
    if !inside {
        return Reply::error(404, "no such report file");
    }
    let content_type = match name.rsplit('.').next() {
        Some("svg") => "image/svg+xml",
        Some("png") => "image/png",
        Some("csv") => "text/csv; charset=utf-8",
        Some("md") => "text/markdown; charset=utf-8",
        Some("json") => "application/json",
        _ => "application/octet-stream",
    };
    match std::fs::read(&path) {
        Ok(body) => Reply::ok(content_type, body),
        Err(e) => Reply::error(404, &format!("reading {name}: {e}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plain_names_exclude_every_way_out_of_the_directory() {
        assert!(plain_name("report.md"));
        assert!(plain_name("success-rapier.door_reach.svg"));
        for bad in ["", "..", "../x", "a/b", ".hidden", "a\\b", "x%2F"] {
            assert!(!plain_name(bad), "{bad:?}");
        }
    }

    #[test]
    fn decoding_turns_escapes_into_their_bytes() {
        assert_eq!(
            decode("/report/..%2Fexperiment.json"),
            "/report/../experiment.json"
        );
        assert_eq!(decode("/a%2"), "/a%2");
        assert_eq!(decode("/a%zz"), "/a%zz");
    }
}
