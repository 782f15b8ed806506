//! Every number the README quotes from the published laptop studies equals the studies'
//! reports (`docs/results/paper-laptop*/`) to the digits
//! printed: the epochs tables' IQM cells with their intervals and reached counts, and the
//! sentences' probabilities of improvement, mean, IQM and wall time.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).to_path_buf()
}

fn published() -> PathBuf {
    root().join("docs/results/paper-laptop")
}

/// The MuJoCo study's report (its study directory is published whole).
fn published_mujoco() -> PathBuf {
    root().join("docs/results/paper-laptop-mujoco/report")
}

fn published_push() -> PathBuf {
    root().join("docs/results/paper-laptop-push/report")
}

/// The laptop study's tuned rows run again with the tuners' defaults (published whole).
fn published_tuned() -> PathBuf {
    root().join("docs/results/paper-laptop-tuned/report")
}

fn read_csv(path: &Path) -> Vec<BTreeMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            // The published CSVs quote no field that holds a comma in the columns read here.
            header
                .iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect()
}

/// A printed number: `∞` is infinity.
fn parse(text: &str) -> f64 {
    let t = text.trim();
    if t == "∞" {
        f64::INFINITY
    } else {
        t.parse()
            .unwrap_or_else(|e| panic!("`{t}` is not a number: {e}"))
    }
}

/// Whether `printed` is `actual` to the digits printed: within half a unit of its last digit.
fn agrees(printed: &str, actual: f64) -> bool {
    let p = parse(printed);
    if p.is_infinite() || actual.is_infinite() {
        return p == actual;
    }
    let decimals = printed
        .trim()
        .split_once('.')
        .map_or(0, |(_, d)| d.len() as i32);
    (p - actual).abs() <= 0.5 * 10f64.powi(-decimals) + 1e-12
}

fn csv_number(row: &BTreeMap<String, String>, key: &str) -> f64 {
    match row[key].as_str() {
        "inf" => f64::INFINITY,
        v => v.parse().unwrap(),
    }
}

/// `x [lo, hi]` at the start of `text`: the three printed numbers.
fn interval(text: &str) -> (String, String, String) {
    let (x, rest) = text.split_once(" [").expect("`x [lo, hi]`");
    let (lo, rest) = rest.split_once(", ").expect("`x [lo, hi]`");
    let (hi, _) = rest.split_once(']').expect("`x [lo, hi]`");
    (x.trim().into(), lo.trim().into(), hi.trim().into())
}

/// Asserts that the `x [lo, hi]` at the start of `text` is `row`'s `keys` (estimate, low,
/// high) to the digits printed; `what` names the sentence in the failure.
fn assert_interval(text: &str, row: &BTreeMap<String, String>, keys: [&str; 3], what: &str) {
    let (x, lo, hi) = interval(text);
    for (printed, key) in [(&x, keys[0]), (&lo, keys[1]), (&hi, keys[2])] {
        assert!(
            agrees(printed, csv_number(row, key)),
            "README {what}: {printed} against {key} {}",
            row[key]
        );
    }
}

/// The README's text with its line breaks joined, so a sentence reads as one line.
fn readme() -> String {
    std::fs::read_to_string(root().join("README.md"))
        .unwrap()
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

/// Checks the README's table whose header starts `start` (`| method | FetchReach |`) against
/// the epochs table published in `dir`: every cell's IQM, interval ends and reached counts.
/// Returns the number of cells checked.
fn check_table(start: &str, dir: &Path) -> usize {
    let text = std::fs::read_to_string(root().join("README.md")).unwrap();
    let rows = read_csv(&dir.join("measure-epochs.csv"));
    let mut lines = text.lines().skip_while(|l| !l.starts_with(start));
    let header: Vec<&str> = lines
        .next()
        .unwrap_or_else(|| panic!("the README has no table `{start}`"))
        .split('|')
        .map(str::trim)
        .collect();
    let tasks: Vec<&str> = header[2..header.len() - 1]
        .iter()
        .map(|column| match *column {
            "FetchReach" => "rapier.fetch_reach",
            "door" => "rapier.door_reach",
            "AuboReach fixed" => "aubo_reach",
            "AuboReach random" => "aubo_reach_random",
            "FetchReach (MuJoCo)" => "mujoco.fetch_reach",
            "door (MuJoCo)" => "mujoco.door_reach",
            "FetchPush (4 workers)" => "rapier.fetch_push",
            other => panic!("README column `{other}` names no published task"),
        })
        .collect();
    let mut cells = 0;
    for line in lines.skip(1).take_while(|l| l.starts_with('|')) {
        let fields: Vec<&str> = line.split('|').map(str::trim).collect();
        let method = fields[1]
            .trim_end_matches(" (defaults)")
            .trim_end_matches(" (equal budget)");
        for (task, cell) in tasks.iter().zip(&fields[2..fields.len() - 1]) {
            let row = rows
                .iter()
                .find(|r| r["task"] == *task && r["method"] == method)
                .unwrap_or_else(|| panic!("no published row for {method} on {task}"));
            let (x, lo, hi) = interval(cell);
            let what = format!("README {method} on {task}: `{cell}`");
            assert!(
                agrees(&x, csv_number(row, "iqm")),
                "{what}: IQM {}",
                row["iqm"]
            );
            assert!(
                agrees(&lo, csv_number(row, "iqm_lo")),
                "{what}: lo {}",
                row["iqm_lo"]
            );
            assert!(
                agrees(&hi, csv_number(row, "iqm_hi")),
                "{what}: hi {}",
                row["iqm_hi"]
            );
            let counts = format!("({}/{})", row["reached"], row["runs"]);
            assert!(cell.ends_with(&counts), "{what}: reached {counts}");
            cells += 1;
        }
    }
    cells
}

#[test]
fn the_readme_table_is_the_published_epochs_table() {
    assert_eq!(
        check_table("| method | FetchReach |", &published()),
        9 * 4,
        "the README's table has 9 methods × 4 tasks"
    );
    assert_eq!(
        check_table("| method | FetchReach (MuJoCo) |", &published_mujoco()),
        3 * 2,
        "the README's MuJoCo table has 3 methods × 2 tasks"
    );
    assert_eq!(
        check_table("| method | FetchPush (4 workers) |", &published_push()),
        2,
        "the README's FetchPush table has 2 methods × 1 task"
    );
    assert_eq!(
        check_table("| method, tuned again | FetchReach |", &published_tuned()),
        6 * 4,
        "the README's tuned-again table has 6 methods × 4 tasks"
    );
}

#[test]
fn the_readme_sentences_quote_the_published_numbers() {
    let text = readme();
    let improvement = read_csv(&published().join("improvement.csv"));
    let epochs = read_csv(&published().join("measure-epochs.csv"));
    let pair = |y: &str| {
        improvement
            .iter()
            .find(|r| r["x"] == "GA+DDPG+HER" && r["y"] == y)
            .unwrap()
            .clone()
    };
    let after = |anchor: &str| -> String {
        let at = text
            .find(anchor)
            .unwrap_or_else(|| panic!("the README no longer says `{anchor}`"));
        text[at + anchor.len()..].to_string()
    };
    // The probabilities of improvement with their intervals.
    for (anchor, y) in [
        ("beats a random-search run is ", "RS+DDPG+HER"),
        ("against TPE (", "TPE+DDPG+HER"),
        ("and CMA-ES (", "CMA-ES+DDPG+HER"),
    ] {
        let row = pair(y);
        assert_interval(&after(anchor), &row, ["p", "p_lo", "p_hi"], anchor);
    }
    // The tuned rows run again: their probabilities of improvement, and the GA's claim 1 on
    // AuboReach-random.
    let again = read_csv(&published_tuned().join("improvement.csv"));
    for (anchor, y) in [
        ("beats a random-search run with probability ", "RS+DDPG+HER"),
        ("TPE is ahead of the GA (", "TPE+DDPG+HER"),
        ("the GA ahead of CMA-ES (", "CMA-ES+DDPG+HER"),
    ] {
        let row = again
            .iter()
            .find(|r| r["x"] == "GA+DDPG+HER" && r["y"] == y)
            .unwrap();
        assert_interval(&after(anchor), row, ["p", "p_lo", "p_hi"], anchor);
    }
    let claims_again = read_csv(&published_tuned().join("claims.csv"));
    let claim = claims_again
        .iter()
        .find(|r| {
            r["number"] == "1" && r["task"] == "aubo_reach_random" && r["method"] == "GA+DDPG+HER"
        })
        .unwrap();
    assert_interval(
        &after("than a default run) = "),
        claim,
        ["estimate", "lo", "hi"],
        "the GA against the defaults on AuboReach-random",
    );
    // The paper's AuboReach-random set: its IQM, and its mean (never = cap) with interval.
    let set = epochs
        .iter()
        .find(|r| r["task"] == "aubo_reach_random" && r["method"] == "DDPG+HER (paper's set)")
        .unwrap();
    let iqm = after("set reaches it in ");
    let iqm = iqm.split_whitespace().next().unwrap();
    assert!(agrees(iqm, csv_number(set, "iqm")), "IQM {iqm}");
    let (mean, lo, hi) = interval(&after("its mean "));
    assert!(agrees(&mean, csv_number(set, "capped_mean")), "mean {mean}");
    assert!(agrees(&lo, csv_number(set, "capped_lo")), "mean lo {lo}");
    assert!(agrees(&hi, csv_number(set, "capped_hi")), "mean hi {hi}");
    // The FetchPush study: its two probabilities (claims 1 and 3) and its two means.
    let claims = read_csv(&published_push().join("claims.csv"));
    for (anchor, number) in [
        ("P(a paper's-set run needs fewer epochs) = ", "1"),
        ("P(a paper's-set run is faster) = ", "3"),
    ] {
        let row = claims
            .iter()
            .find(|r| r["number"] == number && r["task"] == "rapier.fetch_push")
            .unwrap();
        assert_interval(&after(anchor), row, ["estimate", "lo", "hi"], anchor);
    }
    let push = read_csv(&published_push().join("measure-epochs.csv"));
    let means = after("our means are ");
    let mut means = means.split_whitespace();
    for method in ["DDPG+HER (paper's set)", "DDPG+HER"] {
        let row = push.iter().find(|r| r["method"] == method).unwrap();
        let printed = means.next().unwrap();
        let printed = if printed == "and" {
            means.next().unwrap()
        } else {
            printed
        };
        assert!(
            agrees(printed, csv_number(row, "mean")),
            "Push mean of {method}: {printed}"
        );
    }
    // The wall time: the sessions' hours in the report, in minutes.
    let report = std::fs::read_to_string(published().join("report.md")).unwrap();
    let hours: f64 = report
        .split_once("sessions (")
        .and_then(|(_, r)| r.split_once(" h of wall time"))
        .map(|(h, _)| parse(h))
        .expect("the report's wall time");
    let minutes = after("(the paper MuJoCo). ");
    let minutes = minutes.split_whitespace().next().unwrap();
    // The report prints hours to 3 digits (2.69 h): minutes agree to that precision.
    assert!(
        (parse(minutes) - hours * 60.0).abs() <= 0.005 * 60.0 + 0.5,
        "README {minutes} minutes against the report's {hours} h"
    );
}
