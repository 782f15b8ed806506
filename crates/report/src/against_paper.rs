//! "Against the paper": each (task, method) in the paper's units and statistic beside the
//! number the paper's Tables 5–8 print for it, their ratio, and whether the paper's value
//! lies inside our 95 % interval; running time only as ratios within one study.

use crate::format::{csv_opt, csv_text, markdown_table, sig3};
use crate::measures::{Measure, PaperUnits};
use crate::stats::Interval;
use crate::study::Study;
use crate::table_text::{value_fine, TableText};
use crate::tables::{PaperCell, Tables};
use gadrl_study::paper::{PaperData, PaperMethod, PaperTable, PaperTask};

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
    /// The paper's number (running time: not compared, see [`TimeRatioRow`]).
    pub paper: Option<f64>,
    /// Ours ÷ the paper's.
    pub ratio: Option<f64>,
    /// Whether the paper's number lies inside our interval.
    pub inside: Option<bool>,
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
    let value = task
        .zip(method)
        .map(|(t, m)| paper.value(table_of(measure), m, t));
    // DDPG+HER's epochs are ours (from 1); where the paper printed the 0-based
    // index, ours are counted so too. The SB3 conversions already log as SB3 did.
    let offset = match (task, method) {
        (Some(t), Some(m))
            if measure == Measure::Epochs && matches!(c.units, PaperUnits::PerWorker { .. }) =>
        {
            paper.value(PaperTable::Epochs, m, t) - paper.epoch_count(m, t)
        }
        _ => 0.0,
    };
    let ours = c.capped.map(|i| Interval {
        estimate: i.estimate + offset,
        lo: i.lo + offset,
        hi: i.hi + offset,
    });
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
        ratio: ours
            .zip(value)
            .filter(|(_, p)| *p != 0.0)
            .map(|(o, p)| o.estimate / p),
        inside: ours.zip(value).map(|(o, p)| o.lo <= p && p <= o.hi),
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
            let ours = reference
                .and_then(estimate)
                .zip(estimate(c))
                .filter(|(r, _)| *r > 0.0)
                .map(|(r, o)| o / r);
            TimeRatioRow {
                task: c.task.clone(),
                method: c.method.clone(),
                reference: reference.map(|r| r.method.clone()),
                ours,
                paper: paper_time_ratio(study, paper, c),
            }
        })
        .collect()
}

/// The paper's running time of `c`'s method ÷ its DDPG+HER's on `c`'s task.
fn paper_time_ratio(study: &Study, paper: &PaperData, c: &PaperCell) -> Option<f64> {
    let task = paper_task_of(study, paper, &c.task);
    match (task, paper_method_of(study, paper, &c.method)) {
        (Some(t), Some(m)) if m != PaperMethod::DdpgHer => {
            let v = paper.value(PaperTable::RunningTime, m, t);
            let r = paper.value(PaperTable::RunningTime, PaperMethod::DdpgHer, t);
            (r > 0.0).then(|| v / r)
        }
        _ => None,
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
                "ratio",
                "inside",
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
        r.paper.map_or("—".into(), |p| value_fine(measure, p)),
        r.ratio.map_or("—".into(), sig3),
        r.inside
            .map_or("—".into(), |i| if i { "yes" } else { "no" }.into()),
    ]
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
        csv_opt(r.ratio),
        r.inside.map_or(String::new(), |i| i.to_string()),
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
            ],
            &md,
        ),
        csv: csv_text(&["task", "method", "reference", "ours", "paper"], &csv),
    }
}
