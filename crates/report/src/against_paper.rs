//! "Against the paper": each (task, method) in the paper's units and statistic beside the
//! number the paper's Tables 5–8 print for it, their ratio, and whether the paper's value
//! lies inside our 95 % interval; running time only as ratios within one study.
//!
//! Where both are results, our runs are also compared as a sample with the paper's 10 runs
//! (the authors' per-run values, `gadrl_study::paper_runs`, in the same units: epochs as
//! counts where ours are): the ratio of means ours ÷ theirs with a bootstrap interval that
//! resamples each sample independently ([`ratio_of_means_interval`]), and the probability
//! that one of our runs, drawn at random, needs fewer than one of theirs (ties half) with
//! its bootstrap interval ([`improvement_interval`] on the one task). A corrected cell whose
//! runs do not average to the value compared (the runs hold the error) gets neither.
//!
//! Only results are divided. A paper cell where every run sat at its cap is the row's
//! budget, and a cell the data file lists as inconsistent is doubted: neither gets a ratio
//! or an "inside" verdict (an inconsistent cell with a corrected value is compared against
//! that value), and the row says in words what the two sides are. Ours where no run
//! reached is our budget, likewise. DDPG+HER-family epochs are compared as counts from 1
//! (the paper's 0-based door column is converted, not ours); the SB3 baselines' as SB3
//! logged them, as the paper printed them.

use crate::format::{csv_opt, csv_text, markdown_table, sig3};
use crate::improvement::improvement_interval;
use crate::measures::{Measure, PaperUnits};
use crate::stats::{mean, ratio_of_means_interval, Interval};
use crate::study::Study;
use crate::table_text::{value_fine, TableText};
use crate::tables::{PaperCell, Tables};
use gadrl_study::paper::{PaperData, PaperMethod, PaperTable, PaperTask};
use gadrl_study::paper_runs;

/// One (task, method) set beside the paper.
#[derive(Debug, Clone, PartialEq)]
pub struct AgainstRow {
    /// The measure.
    pub measure: Measure,
    /// Our task name.
    pub task: String,
    /// Our method name.
    pub method: String,
    /// The paper's column, if the task has one.
    pub paper_task: Option<PaperTask>,
    /// The paper's row, if the method has one.
    pub paper_method: Option<PaperMethod>,
    /// That row's label in the paper (`GA+DDPG+HER`).
    pub paper_label: Option<String>,
    /// How our runs are counted to match the paper's.
    pub units: PaperUnits,
    /// Finished runs.
    pub finished: usize,
    /// Runs that reached the target on the paper's success signal.
    pub reached: usize,
    /// Ours: the mean over all finished runs, never = cap, in the paper's units, with its
    /// 95 % bootstrap interval (running time: seconds on our machine).
    pub ours: Option<Interval>,
    /// The paper's number as compared (running time: not compared, see [`TimeRatioRow`]):
    /// epochs as a count from 1, an inconsistent cell's corrected value.
    pub paper: Option<f64>,
    /// What the paper printed, where it differs from [`AgainstRow::paper`].
    pub paper_printed: Option<f64>,
    /// What the paper's cell is: a result, partly or wholly its cap, doubted.
    pub paper_cell: PaperCellKind,
    /// Ours ÷ the paper's, where both are results.
    pub ratio: Option<f64>,
    /// Whether the paper's number lies inside our interval, where both are results.
    pub inside: Option<bool>,
    /// Ours ÷ the paper's as two samples, where both are results and the paper's runs
    /// average to [`AgainstRow::paper`]: the ratio of the means with its 95 % bootstrap
    /// interval (each sample resampled on its own).
    pub ratio_of_means: Option<Interval>,
    /// Where [`AgainstRow::ratio_of_means`] is: the probability that one of our runs needs
    /// less than one of the paper's (ties half), with its 95 % bootstrap interval.
    pub ours_fewer: Option<Interval>,
    /// The comparison in words, where there is something to say (a cap, a doubted cell).
    pub reading: String,
}

/// What one of the paper's cells is, for a comparison.
#[derive(Debug, Clone, PartialEq)]
pub enum PaperCellKind {
    /// No method of ours sets beside it (or the paper has no such cell).
    Absent,
    /// The mean of runs that all reached the target.
    Result,
    /// The mean with `runs_at_cap` of the paper's runs entered at its cap.
    PartlyCapped {
        /// The paper's runs at the cap.
        runs_at_cap: u32,
    },
    /// Every paper run at the cap: the cell is the row's budget, not a result.
    Cap,
    /// Listed as inconsistent in the data file.
    Inconsistent {
        /// The data file's note.
        note: String,
        /// The consistent value, where known (then compared against).
        corrected: Option<f64>,
    },
}

impl PaperCellKind {
    /// The CSV's key.
    pub fn key(&self) -> &'static str {
        match self {
            PaperCellKind::Absent => "",
            PaperCellKind::Result => "result",
            PaperCellKind::PartlyCapped { .. } => "partly_capped",
            PaperCellKind::Cap => "cap",
            PaperCellKind::Inconsistent { .. } => "inconsistent",
        }
    }
}

/// Running time of a method ÷ default DDPG+HER's on the same task, ours and the paper's.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeRatioRow {
    /// Our task name.
    pub task: String,
    /// Our method name.
    pub method: String,
    /// Our method whose time divides (the one set beside the paper's DDPG+HER).
    pub reference: Option<String>,
    /// Ours: mean seconds (never = cap) ÷ the reference's.
    pub ours: Option<f64>,
    /// The paper's: its seconds ÷ its DDPG+HER's.
    pub paper: Option<f64>,
    /// Why a ratio is not given, where one is not.
    pub note: String,
}

/// The section's content.
#[derive(Debug, Clone, PartialEq)]
pub struct AgainstPaper {
    /// Episodes, env steps and epochs (in that order), tasks then methods.
    pub rows: Vec<AgainstRow>,
    /// Running time ratios, tasks then methods.
    pub time: Vec<TimeRatioRow>,
}

/// The measures compared in the paper's units (running time is compared as ratios).
pub const COMPARED: [Measure; 3] = [Measure::Episodes, Measure::EnvSteps, Measure::Epochs];

fn estimate(c: &PaperCell) -> Option<f64> {
    c.capped.map(|i| i.estimate)
}

fn table_of(measure: Measure) -> PaperTable {
    match measure {
        Measure::Episodes => PaperTable::Episodes,
        Measure::WallS => PaperTable::RunningTime,
        Measure::EnvSteps => PaperTable::Steps,
        Measure::Epochs => PaperTable::Epochs,
    }
}

/// The paper's row a method of ours is set beside: the one its `paper_row` names, else
/// the row whose label is its name (`DDPG+HER`, `GA+DDPG+HER`, `PPO`, `A2C`, `DDPG`).
pub fn paper_method_of(study: &Study, paper: &PaperData, method: &str) -> Option<PaperMethod> {
    let entry = study.manifest.methods.iter().find(|m| m.name == method)?;
    let wanted = entry.paper_row.as_deref().unwrap_or(method);
    PaperMethod::ALL
        .into_iter()
        .find(|&m| paper.method(m).label == wanted || m.key() == wanted)
}

/// Sets `tables`' paper-unit cells of `study` beside `paper`'s numbers.
pub fn against_paper(study: &Study, tables: &Tables, paper: &PaperData) -> AgainstPaper {
    let mut rows = Vec::new();
    for measure in COMPARED {
        let Some(table) = tables.paper.iter().find(|t| t.measure == measure) else {
            continue;
        };
        rows.extend(
            table
                .cells
                .iter()
                .map(|c| against_row(study, paper, measure, c)),
        );
    }
    let time = tables
        .paper
        .iter()
        .find(|t| t.measure == Measure::WallS)
        .map_or_else(Vec::new, |t| time_ratio_rows(study, paper, &t.cells));
    AgainstPaper { rows, time }
}

/// The paper's column of our task `name`, if the paper has one.
fn paper_task_of(study: &Study, paper: &PaperData, name: &str) -> Option<PaperTask> {
    study
        .manifest
        .tasks
        .iter()
        .find(|t| t.name == name)
        .and_then(|t| paper.paper_task_of(&t.task_type))
}

/// One cell of `measure` beside the paper's number for its task and method.
fn against_row(study: &Study, paper: &PaperData, measure: Measure, c: &PaperCell) -> AgainstRow {
    let task = paper_task_of(study, paper, &c.task);
    let method = paper_method_of(study, paper, &c.method);
    // Our DDPG+HER-family epochs are counts from 1; the SB3 baselines' are as SB3 logged
    // them, which is what the paper printed for those rows.
    let counts = matches!(c.units, PaperUnits::PerWorker { .. });
    let (kind, value, printed) = match task.zip(method) {
        Some((t, m)) => paper_side(paper, table_of(measure), m, t, counts),
        None => (PaperCellKind::Absent, None, None),
    };
    let ours = c.capped;
    let ours_reached = c.reached > 0;
    let compared = ours_reached
        && matches!(
            kind,
            PaperCellKind::Result
                | PaperCellKind::PartlyCapped { .. }
                | PaperCellKind::Inconsistent {
                    corrected: Some(_),
                    ..
                }
        );
    let both = ours.zip(value).filter(|_| compared);
    // The paper's runs, where both sides are results and they average to the value compared.
    let theirs = task
        .zip(method)
        .zip(value)
        .filter(|_| compared)
        .and_then(|((t, m), v)| paper_sample(paper, table_of(measure), m, t, counts, v));
    let (ratio_of_means, ours_fewer) = theirs
        .as_ref()
        .map_or((None, None), |p| two_sample(&c.values, p));
    let mut reading = reading(c, &kind, paper.statistic.runs);
    if compared && theirs.is_none() {
        let words =
            "the paper's runs do not average to the value compared: no two-sample comparison";
        reading = if reading.is_empty() {
            words.to_string()
        } else {
            format!("{}; {words}", reading.trim_end_matches('.'))
        };
    }
    AgainstRow {
        measure,
        task: c.task.clone(),
        method: c.method.clone(),
        paper_task: task,
        paper_method: method,
        paper_label: method.map(|m| paper.method(m).label.clone()),
        units: c.units,
        finished: c.finished,
        reached: c.reached,
        ours,
        paper: value,
        paper_printed: printed,
        reading,
        paper_cell: kind,
        ratio: both.filter(|(_, p)| *p != 0.0).map(|(o, p)| o.estimate / p),
        inside: both.map(|(o, p)| o.lo <= p && p <= o.hi),
        ratio_of_means,
        ours_fewer,
    }
}

/// Our runs against the paper's as two samples (fewer is better): the ratio of means ours ÷
/// theirs, and the probability that one of ours, drawn at random, needs less than one of
/// theirs (ties half), each with its 95 % bootstrap interval (each sample resampled on its
/// own, from the report's seed).
pub fn two_sample(ours: &[f64], theirs: &[f64]) -> (Option<Interval>, Option<Interval>) {
    (
        ratio_of_means_interval(ours, theirs),
        improvement_interval(&[(ours, theirs)]),
    )
}

/// The paper's runs of the cell (`table`, `method`, `task`) in the units compared (epochs
/// as counts from 1 where ours are `counts`, as [`paper_side`] converts the cell), where
/// their mean is `value`, the number compared, to the digits it is written with; `None`
/// where the data holds no runs or they average something else (a corrected cell whose runs
/// hold the error).
fn paper_sample(
    paper: &PaperData,
    table: PaperTable,
    method: PaperMethod,
    task: PaperTask,
    counts: bool,
    value: f64,
) -> Option<Vec<f64>> {
    let runs = paper_runs::runs(table, method, task)?;
    let shift = if table == PaperTable::Epochs && counts {
        paper.epoch_count(method, task) - paper.value(table, method, task)
    } else {
        0.0
    };
    let sample: Vec<f64> = runs.iter().map(|r| r + shift).collect();
    let m = mean(&sample)?;
    let decimals = format!("{value}")
        .split_once('.')
        .map_or(0, |(_, f)| f.len() as i32);
    let tolerance = 0.5 * 10f64.powi(-decimals) + 1e-9 * value.abs().max(1.0);
    ((m - value).abs() <= tolerance).then_some(sample)
}

/// The paper's side of one cell: what it is, the value compared (epochs as a count from 1
/// where ours are `counts`, a doubted cell's corrected value) and the printed value where
/// that differs.
fn paper_side(
    paper: &PaperData,
    table: PaperTable,
    method: PaperMethod,
    task: PaperTask,
    counts: bool,
) -> (PaperCellKind, Option<f64>, Option<f64>) {
    let printed = paper.value(table, method, task);
    let mut value = if table == PaperTable::Epochs && counts {
        paper.epoch_count(method, task)
    } else {
        printed
    };
    let at_cap = paper.runs_at_cap(method, task);
    let kind = if let Some(x) = paper.inconsistency_of(table, method, task) {
        if let Some(c) = x.corrected {
            value = c;
        }
        PaperCellKind::Inconsistent {
            note: x.note.clone(),
            corrected: x.corrected,
        }
    } else if at_cap >= paper.statistic.runs {
        PaperCellKind::Cap
    } else if at_cap > 0 {
        PaperCellKind::PartlyCapped {
            runs_at_cap: at_cap,
        }
    } else {
        PaperCellKind::Result
    };
    (kind, Some(value), (value != printed).then_some(printed))
}

/// The comparison in words where it is no plain ratio of two results.
fn reading(c: &PaperCell, kind: &PaperCellKind, paper_runs: u32) -> String {
    let (r, n) = (c.reached, c.finished);
    let ours = if n == 0 {
        "no finished run of ours".to_string()
    } else if r == 0 {
        format!("ours never reached (0/{n}: the mean is our cap)")
    } else if r < n {
        format!("ours reached {r}/{n} (the rest at our cap)")
    } else {
        format!("ours reached {r}/{n}")
    };
    match kind {
        PaperCellKind::Absent => String::new(),
        PaperCellKind::Cap if r == 0 => {
            "not compared: cap against cap (neither side's runs reached the target)".to_string()
        }
        PaperCellKind::Cap => format!(
            "not compared: {ours} where none of the paper's {paper_runs} runs did (its cell is its cap)"
        ),
        PaperCellKind::Inconsistent {
            note,
            corrected: Some(v),
        } => format!("against the consistent value {}: {note}", sig3(*v)),
        PaperCellKind::Inconsistent { note, .. } => format!("not compared: {note}"),
        _ if r == 0 => format!("not compared: {ours}"),
        PaperCellKind::PartlyCapped { runs_at_cap } => format!(
            "{ours}; {runs_at_cap} of the paper's {paper_runs} runs at its cap (both means count them there)"
        ),
        PaperCellKind::Result if r < n => ours,
        PaperCellKind::Result => String::new(),
    }
}

/// Each running-time cell ÷ the one of its task set beside the paper's DDPG+HER, and the
/// paper's ratio of the same.
fn time_ratio_rows(study: &Study, paper: &PaperData, cells: &[PaperCell]) -> Vec<TimeRatioRow> {
    cells
        .iter()
        .map(|c| {
            let reference = cells
                .iter()
                .find(|r| {
                    r.task == c.task
                        && paper_method_of(study, paper, &r.method) == Some(PaperMethod::DdpgHer)
                })
                .filter(|r| r.method != c.method);
            // A mean with never-reached runs entered at the cap is a budget's share, not a
            // time to the target: only all-reached cells are divided.
            let all_reached = |p: &PaperCell| p.finished > 0 && p.reached == p.finished;
            let ours = reference
                .filter(|r| all_reached(r) && all_reached(c))
                .and_then(estimate)
                .zip(estimate(c))
                .filter(|(r, _)| *r > 0.0)
                .map(|(r, o)| o / r);
            let (paper_ratio, paper_note) = paper_time_ratio(study, paper, c);
            let mut note = Vec::new();
            if reference.is_some() && ours.is_none() {
                note.push("ours: not every run of both reached the target".to_string());
            }
            note.extend(paper_note);
            TimeRatioRow {
                task: c.task.clone(),
                method: c.method.clone(),
                reference: reference.map(|r| r.method.clone()),
                ours,
                paper: paper_ratio,
                note: note.join("; "),
            }
        })
        .collect()
}

/// The paper's running time of `c`'s method ÷ its DDPG+HER's on `c`'s task, where both are
/// times of runs that all reached (a doubted cell by its corrected value); else why not.
fn paper_time_ratio(
    study: &Study,
    paper: &PaperData,
    c: &PaperCell,
) -> (Option<f64>, Option<String>) {
    let task = paper_task_of(study, paper, &c.task);
    let (Some(t), Some(m)) = (task, paper_method_of(study, paper, &c.method)) else {
        return (None, None);
    };
    if m == PaperMethod::DdpgHer {
        return (None, None);
    }
    let capped: Vec<&str> = [m, PaperMethod::DdpgHer]
        .into_iter()
        .filter(|&x| paper.runs_at_cap(x, t) > 0)
        .map(|x| paper.method(x).label.as_str())
        .collect();
    if !capped.is_empty() {
        return (
            None,
            Some(format!(
                "paper: {} ran to its cap on some runs",
                capped.join(" and ")
            )),
        );
    }
    let time = |x: PaperMethod| {
        let printed = paper.value(PaperTable::RunningTime, x, t);
        paper
            .inconsistency_of(PaperTable::RunningTime, x, t)
            .map_or(Some(printed), |i| i.corrected)
    };
    match (time(m), time(PaperMethod::DdpgHer)) {
        (Some(v), Some(r)) if r > 0.0 => (Some(v / r), None),
        _ => (None, Some("paper: a time cell is inconsistent".to_string())),
    }
}

/// One table per compared measure, then the running-time ratios.
pub fn against_paper_text(a: &AgainstPaper) -> Vec<TableText> {
    let mut out: Vec<TableText> = COMPARED
        .iter()
        .map(|&measure| compared_table(a, measure))
        .collect();
    out.push(time_ratio_table(&a.time));
    out
}

/// The table of one compared measure: `paper-<measure>`.
fn compared_table(a: &AgainstPaper, measure: Measure) -> TableText {
    let rows: Vec<&AgainstRow> = a.rows.iter().filter(|r| r.measure == measure).collect();
    let md: Vec<Vec<String>> = rows.iter().map(|r| compared_markdown_row(r)).collect();
    let csv: Vec<Vec<String>> = rows.iter().map(|r| compared_csv_row(r)).collect();
    TableText {
        stem: format!("paper-{}", measure.key()),
        markdown: markdown_table(
            &[
                "task",
                "method",
                "paper's row",
                "our runs counted as",
                "success on",
                "reached / runs",
                "ours: mean, never = cap [95 % CI]",
                "paper",
                "ours ÷ paper",
                "paper inside our CI",
                "ratio of means [95 % CI]",
                "P(ours < theirs) [95 % CI]",
                "reading",
            ],
            &md,
        ),
        csv: csv_text(
            &[
                "task",
                "method",
                "paper_task",
                "paper_method",
                "units",
                "success_on",
                "runs",
                "reached",
                "mean",
                "lo",
                "hi",
                "paper",
                "paper_printed",
                "paper_cell",
                "ratio",
                "inside",
                "ratio_of_means",
                "ratio_of_means_lo",
                "ratio_of_means_hi",
                "p_ours_fewer",
                "p_ours_fewer_lo",
                "p_ours_fewer_hi",
                "reading",
            ],
            &csv,
        ),
    }
}

/// A row beside the paper as `report.md` shows it.
fn compared_markdown_row(r: &AgainstRow) -> Vec<String> {
    let measure = r.measure;
    vec![
        r.task.clone(),
        r.method.clone(),
        r.paper_label.clone().unwrap_or_else(|| "—".into()),
        r.units.describe(),
        r.units.success().describe().into(),
        format!("{} / {}", r.reached, r.finished),
        r.ours.map_or("—".into(), |i| {
            format!(
                "{} [{}, {}]",
                value_fine(measure, i.estimate),
                value_fine(measure, i.lo),
                value_fine(measure, i.hi)
            )
        }),
        paper_text(r),
        r.ratio.map_or("—".into(), sig3),
        r.inside
            .map_or("—".into(), |i| if i { "yes" } else { "no" }.into()),
        r.ratio_of_means.map_or("—".into(), |i| {
            format!("{} [{}, {}]", sig3(i.estimate), sig3(i.lo), sig3(i.hi))
        }),
        r.ours_fewer.map_or("—".into(), |i| {
            format!("{:.3} [{:.3}, {:.3}]", i.estimate, i.lo, i.hi)
        }),
        r.reading.clone(),
    ]
}

/// The paper's number as compared; the printed one beside it where they differ, and a cap
/// named as such.
fn paper_text(r: &AgainstRow) -> String {
    let Some(p) = r.paper else {
        return "—".into();
    };
    let mut text = value_fine(r.measure, p);
    if let Some(printed) = r.paper_printed {
        let why = if r.measure == Measure::Epochs {
            "a 0-based index"
        } else {
            "inconsistent"
        };
        text = format!("{text} (printed {}, {why})", value_fine(r.measure, printed));
    }
    if r.paper_cell == PaperCellKind::Cap {
        text = format!("{text} (cap)");
    }
    text
}

/// A row beside the paper as its CSV file holds it (full precision, keys for names).
fn compared_csv_row(r: &AgainstRow) -> Vec<String> {
    vec![
        r.task.clone(),
        r.method.clone(),
        r.paper_task
            .map(|t| t.key().to_string())
            .unwrap_or_default(),
        r.paper_method
            .map(|m| m.key().to_string())
            .unwrap_or_default(),
        r.units.describe(),
        r.units.success().describe().into(),
        r.finished.to_string(),
        r.reached.to_string(),
        csv_opt(r.ours.map(|i| i.estimate)),
        csv_opt(r.ours.map(|i| i.lo)),
        csv_opt(r.ours.map(|i| i.hi)),
        csv_opt(r.paper),
        csv_opt(r.paper_printed),
        r.paper_cell.key().to_string(),
        csv_opt(r.ratio),
        r.inside.map_or(String::new(), |i| i.to_string()),
        csv_opt(r.ratio_of_means.map(|i| i.estimate)),
        csv_opt(r.ratio_of_means.map(|i| i.lo)),
        csv_opt(r.ratio_of_means.map(|i| i.hi)),
        csv_opt(r.ours_fewer.map(|i| i.estimate)),
        csv_opt(r.ours_fewer.map(|i| i.lo)),
        csv_opt(r.ours_fewer.map(|i| i.hi)),
        r.reading.clone(),
    ]
}

/// The running-time ratios: `paper-time-ratio`.
fn time_ratio_table(time: &[TimeRatioRow]) -> TableText {
    let md: Vec<Vec<String>> = time
        .iter()
        .map(|r| {
            vec![
                r.task.clone(),
                r.method.clone(),
                r.reference.clone().unwrap_or_else(|| "—".into()),
                r.ours.map_or("—".into(), sig3),
                r.paper.map_or("—".into(), sig3),
                r.note.clone(),
            ]
        })
        .collect();
    let csv: Vec<Vec<String>> = time
        .iter()
        .map(|r| {
            vec![
                r.task.clone(),
                r.method.clone(),
                r.reference.clone().unwrap_or_default(),
                csv_opt(r.ours),
                csv_opt(r.paper),
                r.note.clone(),
            ]
        })
        .collect();
    TableText {
        stem: "paper-time-ratio".into(),
        markdown: markdown_table(
            &[
                "task",
                "method",
                "divided by",
                "ours: time ÷ DDPG+HER's",
                "paper: time ÷ DDPG+HER's",
                "why no ratio",
            ],
            &md,
        ),
        csv: csv_text(
            &["task", "method", "reference", "ours", "paper", "note"],
            &csv,
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use gadrl_study::paper::sehgal2022;

    #[test]
    fn identical_samples_tie_and_disjoint_ones_are_certain() {
        let x = [3.0, 5.0, 4.0, 9.0];
        let (ratio, fewer) = two_sample(&x, &x);
        let (ratio, fewer) = (ratio.unwrap(), fewer.unwrap());
        assert_eq!(ratio.estimate, 1.0);
        assert!(ratio.lo < 1.0 && 1.0 < ratio.hi);
        assert_eq!(fewer.estimate, 0.5);
        assert!(fewer.lo < 0.5 && 0.5 < fewer.hi);
        // Every one of ours below every one of theirs: P = 1 in every resample.
        let (ratio, fewer) = two_sample(&[1.0, 2.0, 3.0], &[10.0, 20.0]);
        assert_eq!(
            fewer.map(|i| (i.estimate, i.lo, i.hi)),
            Some((1.0, 1.0, 1.0))
        );
        assert_eq!(ratio.unwrap().estimate, 2.0 / 15.0);
        let (_, fewer) = two_sample(&[10.0, 20.0], &[1.0, 2.0, 3.0]);
        assert_eq!(
            fewer.map(|i| (i.estimate, i.lo, i.hi)),
            Some((0.0, 0.0, 0.0))
        );
        // Ours [1, 3] against a constant 2: P = ½ (one win, one loss); resampled, ours are
        // {1, 1} (¼: P 1), {1, 3} (½: P ½), {3, 3} (¼: P 0) and the ratio 0.5, 1, 1.5.
        let (ratio, fewer) = two_sample(&[1.0, 3.0], &[2.0, 2.0]);
        let (ratio, fewer) = (ratio.unwrap(), fewer.unwrap());
        assert_eq!((ratio.estimate, ratio.lo, ratio.hi), (1.0, 0.5, 1.5));
        assert_eq!((fewer.estimate, fewer.lo, fewer.hi), (0.5, 0.0, 1.0));
        // Ties count half: ours [2, 2] against [2, 4]: (½ + 1) / 2.
        let (_, fewer) = two_sample(&[2.0, 2.0], &[2.0, 4.0]);
        assert_eq!(fewer.unwrap().estimate, 0.75);
        assert_eq!(two_sample(&[], &[1.0]), (None, None));
    }

    #[test]
    fn the_papers_runs_in_the_units_compared() {
        let paper = sehgal2022().unwrap();
        use PaperMethod::*;
        use PaperTable::*;
        use PaperTask::*;
        // The door's 0-based epochs, as counts: every DDPG+HER run 47 → 48, as the cell.
        let door = paper_sample(&paper, Epochs, DdpgHer, DoorOpening, true, 48.0).unwrap();
        assert_eq!(door, vec![48.0; 10]);
        // Counted from 1 already: GA+DDPG+HER Push, 13, 12, 13, 13, 12, 13, 12, 12, 13, 13.
        let push = paper_sample(&paper, Epochs, GaDdpgHer, FetchPush, true, 12.6).unwrap();
        assert_eq!(
            push,
            [13.0, 12.0, 13.0, 13.0, 12.0, 13.0, 12.0, 12.0, 13.0, 13.0]
        );
        // SB3's epochs are not converted.
        let ppo = paper_sample(&paper, Epochs, Ppo, FetchReach, false, 171.1).unwrap();
        assert_eq!(ppo[1], 290.0);
        // PPO FetchReach steps: the runs average the printed 324,961 (324,960.8, to the
        // printed digits), not the corrected 352,460.8, against which no sample is given.
        assert!(paper_sample(&paper, Steps, Ppo, FetchReach, false, 324_961.0).is_some());
        assert!(paper_sample(&paper, Steps, Ppo, FetchReach, false, 352_460.8).is_none());
        // GA PickAndPlace episodes: the runs average the printed 2,270, not 2,260.
        assert!(paper_sample(
            &paper,
            Episodes,
            GaDdpgHer,
            FetchPickAndPlace,
            false,
            2_260.0
        )
        .is_none());
    }
}
