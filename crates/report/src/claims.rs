//! "The paper's claims": each claim of `data/sehgal2022.toml` (`[[claims]]`) with a verdict
//! from the study's final runs and the interval it rests on.
//!
//! A claim is about the paper's rows and columns; it is judged on the methods of ours set
//! beside its rows (`paper_row`, else the name, as in "Against the paper") and the tasks set
//! beside its columns ([`PaperData::paper_task_of`]), each run counted in the paper's units
//! and judged on the paper's success signal (its baselines on their training success), a run
//! that never reached the target counting as +∞. The rules, by the claim's kind:
//!
//! - **fewer** (X needs less of a measure than Y on T): the probability of improvement
//!   P(X beats Y) — the chance that a run of X, drawn at random, needs less than one of Y,
//!   ties half — with its 95 % bootstrap interval ([`improvement_interval`]): *supported*
//!   if the interval lies above 0.5, *contradicted* if below, *not separated* if it holds
//!   0.5;
//! - **at most** (X needs less than f × Y's on T): the IQMs with their 95 % bootstrap
//!   intervals ([`iqm_interval`]): *supported* if X's upper end is below f × Y's lower end,
//!   *contradicted* if X's lower end is at or above f × Y's upper end, else *not separated*;
//! - **majority at most**: the rule above on each task; *supported* if it is supported on
//!   more than half the tasks tested, *contradicted* if contradicted on at least half, else
//!   *not separated*;
//! - **never reaches** (M does not reach the target on T): *contradicted* if k > 0 of our
//!   runs reached it within the paper's cap (its steps, the row's budget), *supported* if none
//!   did and every run was given at least that cap, else *not tested* (the scale);
//!
//! and *not tested*, saying what is missing, where the study has no task for a column, no
//! method for a row, no finished run, or (fewer, at most) no run of either method reached
//! the target within our caps.

use gadrl_study::paper::{Claim, ClaimKind, InconsistencyKind, PaperData, PaperTable, PaperTask};

use crate::against_paper::paper_method_of;
use crate::format::{csv_opt, csv_text, markdown_table, sig3};
use crate::improvement::improvement_interval;
use crate::measures::Measure;
use crate::stats::{iqm_interval, Interval};
use crate::study::Study;
use crate::table_text::TableText;
use crate::tables::Tables;

/// A claim's verdict.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ClaimVerdict {
    /// The interval excludes no difference in the claim's favour.
    Supported,
    /// The interval excludes it against the claim.
    Contradicted,
    /// The interval holds no difference.
    NotSeparated,
    /// The study cannot judge it.
    NotTested {
        /// What is missing: the task, the method, a finished run, or the scale.
        missing: String,
    },
}

impl ClaimVerdict {
    /// Its words in the report.
    pub fn text(&self) -> String {
        match self {
            ClaimVerdict::Supported => "supported".into(),
            ClaimVerdict::Contradicted => "contradicted".into(),
            ClaimVerdict::NotSeparated => "not separated".into(),
            ClaimVerdict::NotTested { missing } => format!("not tested: {missing}"),
        }
    }

    /// Its key in `claims.csv`.
    pub fn key(&self) -> &'static str {
        match self {
            ClaimVerdict::Supported => "supported",
            ClaimVerdict::Contradicted => "contradicted",
            ClaimVerdict::NotSeparated => "not_separated",
            ClaimVerdict::NotTested { .. } => "not_tested",
        }
    }
}

/// One verdict: a claim on one of our tasks for one pair of our methods, or the claim on the
/// columns the study cannot test.
#[derive(Debug, Clone, PartialEq)]
pub struct ClaimRow {
    /// The claim's id in the data file.
    pub claim: String,
    /// Its number in the report (the data file's order, from 1).
    pub number: usize,
    /// Its kind.
    pub kind: ClaimKind,
    /// The paper's columns this row judges the claim on.
    pub paper_tasks: Vec<PaperTask>,
    /// Our task, where the row is on one.
    pub task: Option<String>,
    /// Our method set beside the claim's row.
    pub method: Option<String>,
    /// Our method set beside the row it is compared with.
    pub than: Option<String>,
    /// The numbers the verdict rests on, in words.
    pub evidence: String,
    /// The interval the verdict rests on: P(X beats Y) for "fewer", X's IQM for "at most".
    pub interval: Option<Interval>,
    /// For "never reaches": our runs that reached within the paper's cap, and our runs.
    pub reached: Option<(usize, usize)>,
    /// What the paper's own tables give for the claim on these columns.
    pub paper_own: String,
    /// The verdict.
    pub verdict: ClaimVerdict,
}

/// Our measure of a paper table.
fn measure_of(table: PaperTable) -> Measure {
    match table {
        PaperTable::Episodes => Measure::Episodes,
        PaperTable::RunningTime => Measure::WallS,
        PaperTable::Steps => Measure::EnvSteps,
        PaperTable::Epochs => Measure::Epochs,
    }
}

/// The finished runs of (`method`, `task`) in the paper's units of `measure`, a run that
/// never reached the target on the paper's signal as +∞.
fn sample(tables: &Tables, method: &str, task: &str, measure: Measure) -> Vec<f64> {
    let k = Measure::ALL.iter().position(|&m| m == measure).unwrap_or(0);
    tables
        .runs
        .iter()
        .filter(|r| r.method == method && r.task == task)
        .filter_map(|r| r.paper)
        .map(|p| {
            if p.reached {
                p.values[k]
            } else {
                f64::INFINITY
            }
        })
        .collect()
}

/// A paper value as the claims column prints it.
fn num(v: f64) -> String {
    if v.is_infinite() {
        return "∞ (all at the cap)".into();
    }
    let text = format!("{v:.3}");
    text.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// What the paper's own tables give for `claim` on `task`.
fn paper_own(paper: &PaperData, claim: &Claim, task: PaperTask) -> String {
    let holds = if paper.claim_holds_in_tables(claim, task) {
        "yes"
    } else {
        "no"
    };
    let Some((than, table)) = claim.than.zip(claim.table) else {
        let cap = paper.method(claim.method).cap.get(task);
        return match cap {
            Some(c) => format!(
                "{holds}: {} of {} runs at the cap",
                c.runs_at_cap, paper.statistic.runs
            ),
            None => format!("{holds}: no run at a cap"),
        };
    };
    let x = paper.claim_value(table, claim.method, task);
    let y = paper.claim_value(table, than, task);
    if x.is_infinite() && y.is_infinite() {
        return format!("{holds}: neither reached (both all at the cap)");
    }
    match claim.factor {
        Some(f) => format!(
            "{holds}: {} against {f} × {} = {}",
            num(x),
            num(y),
            num(f * y)
        ),
        None => format!("{holds}: {} against {}", num(x), num(y)),
    }
}

/// The paper's own tables on several columns, in a few words.
fn paper_own_on(paper: &PaperData, claim: &Claim, tasks: &[PaperTask]) -> String {
    if let [task] = tasks {
        return paper_own(paper, claim, *task);
    }
    let no: Vec<&str> = tasks
        .iter()
        .filter(|&&t| !paper.claim_holds_in_tables(claim, t))
        .map(|&t| t.key())
        .collect();
    match no.len() {
        0 => format!("yes on all {}", tasks.len()),
        n => format!(
            "yes on {} of {}; no on {}",
            tasks.len() - n,
            tasks.len(),
            no.join(", ")
        ),
    }
}

/// What the verdicts are computed from.
#[derive(Clone, Copy)]
struct Ctx<'a> {
    study: &'a Study,
    tables: &'a Tables,
    paper: &'a PaperData,
}

/// Every claim's verdicts, claims in the data file's order (pure).
pub fn claims(study: &Study, tables: &Tables, paper: &PaperData) -> Vec<ClaimRow> {
    let ctx = Ctx {
        study,
        tables,
        paper,
    };
    paper
        .claims
        .iter()
        .enumerate()
        .flat_map(|(i, c)| claim_rows(ctx, i + 1, c))
        .collect()
}

/// Our methods set beside the paper's row `row`, in manifest order.
fn ours_of(study: &Study, paper: &PaperData, row: gadrl_study::paper::PaperMethod) -> Vec<String> {
    study
        .manifest
        .methods
        .iter()
        .filter(|m| paper_method_of(study, paper, &m.name) == Some(row))
        .map(|m| m.name.clone())
        .collect()
}

/// A row that judges nothing: `missing` says why.
fn untested(
    number: usize,
    c: &Claim,
    tasks: Vec<PaperTask>,
    missing: String,
    own: String,
) -> ClaimRow {
    ClaimRow {
        claim: c.id.clone(),
        number,
        kind: c.kind,
        paper_tasks: tasks,
        task: None,
        method: None,
        than: None,
        evidence: "—".into(),
        interval: None,
        reached: None,
        paper_own: own,
        verdict: ClaimVerdict::NotTested { missing },
    }
}

/// Our tasks set beside the claim's columns (with the column), and the columns none is.
fn tasks_of<'a>(
    study: &'a Study,
    paper: &PaperData,
    c: &Claim,
) -> (Vec<(PaperTask, &'a str)>, Vec<PaperTask>) {
    let ours: Vec<(PaperTask, &str)> = c
        .tasks
        .iter()
        .flat_map(|&pt| {
            study
                .manifest
                .tasks
                .iter()
                .filter(move |t| paper.paper_task_of(&t.task_type) == Some(pt))
                .map(move |t| (pt, t.name.as_str()))
        })
        .collect();
    let absent = c
        .tasks
        .iter()
        .copied()
        .filter(|pt| ours.iter().all(|(t, _)| t != pt))
        .collect();
    (ours, absent)
}

/// One claim's rows: what cannot be tested first, then per our task and pair of methods.
fn claim_rows(ctx: Ctx, number: usize, c: &Claim) -> Vec<ClaimRow> {
    let (study, paper) = (ctx.study, ctx.paper);
    let xs = ours_of(study, paper, c.method);
    let ys = c.than.map(|t| ours_of(study, paper, t));
    let absent = [Some(c.method), c.than]
        .into_iter()
        .flatten()
        .zip([Some(&xs), ys.as_ref()].into_iter().flatten())
        .find(|(_, ours)| ours.is_empty());
    if let Some((row, _)) = absent {
        let missing = format!(
            "no method of ours is set beside the paper's {}",
            paper.method(row).label
        );
        return vec![untested(
            number,
            c,
            c.tasks.clone(),
            missing,
            paper_own_on(paper, c, &c.tasks),
        )];
    }
    let (ours_tasks, absent) = tasks_of(study, paper, c);
    let mut rows = Vec::new();
    if !absent.is_empty() {
        let labels: Vec<&str> = absent
            .iter()
            .map(|&t| paper.task(t).label.as_str())
            .collect();
        let missing = format!("no task of ours is the paper's {}", labels.join(", "));
        rows.push(untested(
            number,
            c,
            absent.clone(),
            missing,
            paper_own_on(paper, c, &absent),
        ));
    }
    let ys = ys.unwrap_or_else(|| vec![String::new()]);
    for x in &xs {
        for y in &ys {
            let judged: Vec<ClaimRow> = ours_tasks
                .iter()
                .map(|&(pt, task)| {
                    let mut row = judge(ctx, c, (pt, task), (x, y));
                    row.number = number;
                    row
                })
                .collect();
            if c.kind == ClaimKind::MajorityAtMost && !judged.is_empty() {
                let summary = majority(paper, number, c, &judged, (x, y));
                rows.extend(judged);
                rows.push(summary);
            } else {
                rows.extend(judged);
            }
        }
    }
    rows
}

/// The claim on one of our tasks (with its paper column) for our methods `x` and `y` (empty
/// for "never reaches").
fn judge(ctx: Ctx, c: &Claim, (pt, task): (PaperTask, &str), (x, y): (&str, &str)) -> ClaimRow {
    let mut row = ClaimRow {
        claim: c.id.clone(),
        number: 0,
        kind: c.kind,
        paper_tasks: vec![pt],
        task: Some(task.to_string()),
        method: Some(x.to_string()),
        than: (!y.is_empty()).then(|| y.to_string()),
        evidence: "—".into(),
        interval: None,
        reached: None,
        paper_own: paper_own(ctx.paper, c, pt),
        verdict: ClaimVerdict::NotSeparated,
    };
    match (c.kind, c.table) {
        (ClaimKind::NeverReaches, _) => never_reaches(ctx, c, pt, &mut row),
        (ClaimKind::Fewer, Some(table)) => fewer(ctx.tables, table, &mut row),
        (_, Some(table)) => at_most(ctx.tables, table, c.factor.unwrap_or(1.0), &mut row),
        _ => {}
    }
    row
}

/// The two samples of a comparison; where they cannot be judged, the row says why and
/// `None` is returned.
fn pair(tables: &Tables, table: PaperTable, row: &mut ClaimRow) -> Option<(Vec<f64>, Vec<f64>)> {
    let (task, x, y) = (row.task.clone()?, row.method.clone()?, row.than.clone()?);
    let measure = measure_of(table);
    let xs = sample(tables, &x, &task, measure);
    let ys = sample(tables, &y, &task, measure);
    let missing = if let Some(m) = [(&x, &xs), (&y, &ys)].iter().find(|(_, s)| s.is_empty()) {
        format!("no finished run of {} on {task}", m.0)
    } else if xs.iter().chain(&ys).all(|v| v.is_infinite()) {
        row.evidence = format!("reached {} and {}", reached_of(&xs), reached_of(&ys));
        format!("the scale: no run of {x} or {y} reached the target on {task} within our caps")
    } else {
        return Some((xs, ys));
    };
    row.verdict = ClaimVerdict::NotTested { missing };
    None
}

fn reached_of(s: &[f64]) -> String {
    format!("{}/{}", s.iter().filter(|v| v.is_finite()).count(), s.len())
}

/// "fewer": P(X beats Y) and its interval against 0.5.
fn fewer(tables: &Tables, table: PaperTable, row: &mut ClaimRow) {
    let Some((xs, ys)) = pair(tables, table, row) else {
        return;
    };
    let Some(p) = improvement_interval(&[(&xs, &ys)]) else {
        return;
    };
    let (x, y) = (
        row.method.clone().unwrap_or_default(),
        row.than.clone().unwrap_or_default(),
    );
    row.evidence = format!(
        "P({x} beats {y}) on {} = {:.3} [{:.3}, {:.3}]; reached {} and {}",
        table.key(),
        p.estimate,
        p.lo,
        p.hi,
        reached_of(&xs),
        reached_of(&ys)
    );
    row.verdict = if p.lo > 0.5 {
        ClaimVerdict::Supported
    } else if p.hi < 0.5 {
        ClaimVerdict::Contradicted
    } else {
        ClaimVerdict::NotSeparated
    };
    row.interval = Some(p);
}

fn interval_text(i: &Interval, scale: f64) -> String {
    format!(
        "{} [{}, {}]",
        sig3(scale * i.estimate),
        sig3(scale * i.lo),
        sig3(scale * i.hi)
    )
}

/// "at most": X's IQM interval against f × Y's.
fn at_most(tables: &Tables, table: PaperTable, f: f64, row: &mut ClaimRow) {
    let Some((xs, ys)) = pair(tables, table, row) else {
        return;
    };
    let (Some(a), Some(b)) = (iqm_interval(&xs), iqm_interval(&ys)) else {
        return;
    };
    let (x, y) = (
        row.method.clone().unwrap_or_default(),
        row.than.clone().unwrap_or_default(),
    );
    row.evidence = format!(
        "IQM {} of {x}: {}; {f} × IQM of {y}: {}",
        table.key(),
        interval_text(&a, 1.0),
        interval_text(&b, f)
    );
    row.verdict = if a.hi < f * b.lo {
        ClaimVerdict::Supported
    } else if a.lo >= f * b.hi {
        ClaimVerdict::Contradicted
    } else {
        ClaimVerdict::NotSeparated
    };
    row.interval = Some(a);
}

/// "majority at most": the per-task verdicts counted over the tasks tested.
fn majority(
    paper: &PaperData,
    number: usize,
    c: &Claim,
    judged: &[ClaimRow],
    (x, y): (&str, &str),
) -> ClaimRow {
    let tested: Vec<&ClaimRow> = judged
        .iter()
        .filter(|r| !matches!(r.verdict, ClaimVerdict::NotTested { .. }))
        .collect();
    let count = |v: ClaimVerdict| tested.iter().filter(|r| r.verdict == v).count();
    let (yes, no, n) = (
        count(ClaimVerdict::Supported),
        count(ClaimVerdict::Contradicted),
        tested.len(),
    );
    let verdict = if n == 0 {
        ClaimVerdict::NotTested {
            missing: "no task of ours has a verdict on it (the rows above)".into(),
        }
    } else if 2 * yes > n {
        ClaimVerdict::Supported
    } else if 2 * no >= n {
        ClaimVerdict::Contradicted
    } else {
        ClaimVerdict::NotSeparated
    };
    let mut tasks: Vec<PaperTask> = judged.iter().flat_map(|r| r.paper_tasks.clone()).collect();
    tasks.dedup();
    let own = c
        .tasks
        .iter()
        .filter(|&&t| paper.claim_holds_in_tables(c, t))
        .count();
    ClaimRow {
        claim: c.id.clone(),
        number,
        kind: c.kind,
        paper_tasks: tasks,
        task: None,
        method: Some(x.to_string()),
        than: Some(y.to_string()),
        evidence: format!(
            "of the paper's {} tasks ours test {}; of the {n} with a verdict, supported on \
             {yes}, contradicted on {no}",
            c.tasks.len(),
            judged.len()
        ),
        interval: None,
        reached: None,
        paper_own: format!(
            "{}: on {own} of its {}",
            if 2 * own > c.tasks.len() { "yes" } else { "no" },
            c.tasks.len()
        ),
        verdict,
    }
}

/// "never reaches": our runs that reached within the paper's cap, and our budget against it.
fn never_reaches(ctx: Ctx, c: &Claim, pt: PaperTask, row: &mut ClaimRow) {
    let (study, tables, paper) = (ctx.study, ctx.tables, ctx.paper);
    let (Some(task), Some(x)) = (row.task.clone(), row.method.clone()) else {
        return;
    };
    let Some(cap) = *paper.method(c.method).cap.get(pt) else {
        return;
    };
    let units = study.units_of(&x);
    let runs: Vec<_> = tables
        .runs
        .iter()
        .filter(|r| r.method == x && r.task == task)
        .filter_map(|r| Some((r.paper?, units.convert(&r.cap?)[2])))
        .collect();
    let n = runs.len();
    if n == 0 {
        row.verdict = ClaimVerdict::NotTested {
            missing: format!("no finished run of {x} on {task}"),
        };
        return;
    }
    let steps = |p: &crate::tables::PaperRun| p.values[2];
    let reached = runs.iter().filter(|(p, _)| p.reached).count();
    let within = runs
        .iter()
        .filter(|(p, _)| p.reached && steps(p) <= cap.steps)
        .count();
    let budget = runs.iter().map(|(_, b)| *b).fold(f64::INFINITY, f64::min);
    row.reached = Some((within, n));
    row.evidence = format!(
        "{within}/{n} of {x}'s runs reached the target within the paper's cap of {} steps \
         ({reached}/{n} within ours, the least {} steps)",
        num(cap.steps),
        num(budget)
    );
    row.verdict = if within > 0 {
        ClaimVerdict::Contradicted
    } else if budget >= cap.steps {
        ClaimVerdict::Supported
    } else {
        ClaimVerdict::NotTested {
            missing: format!(
                "the scale: our budget ({} steps) is below the paper's cap ({} steps)",
                num(budget),
                num(cap.steps)
            ),
        }
    };
}

/// The claims table (`claims.csv`), the numbered claims with their quotes, and the paper's
/// text against its tables (the data file's "text" inconsistencies), as Markdown.
pub fn claims_text(paper: &PaperData, rows: &[ClaimRow]) -> (TableText, String) {
    let md: Vec<Vec<String>> = rows
        .iter()
        .map(|r| {
            let claim = &paper.claims[r.number - 1];
            vec![
                r.number.to_string(),
                claim.statement.clone(),
                r.task.clone().unwrap_or_else(|| {
                    let tasks: Vec<&str> = r.paper_tasks.iter().map(|t| t.key()).collect();
                    match r.method {
                        Some(_) => format!("the majority of: {}", tasks.join(", ")),
                        None => tasks.join(", "),
                    }
                }),
                match (&r.method, &r.than) {
                    (Some(x), Some(y)) => format!("{x} vs {y}"),
                    (Some(x), None) => x.clone(),
                    _ => "—".into(),
                },
                r.evidence.clone(),
                r.paper_own.clone(),
                r.verdict.text(),
            ]
        })
        .collect();
    let csv: Vec<Vec<String>> = rows.iter().map(csv_row).collect();
    let table = TableText {
        stem: "claims".into(),
        markdown: markdown_table(
            &[
                "#",
                "the paper's claim",
                "task",
                "ours",
                "what it rests on [95 % CI]",
                "the paper's own tables",
                "verdict",
            ],
            &md,
        ),
        csv: csv_text(
            &[
                "number",
                "claim",
                "kind",
                "paper_tasks",
                "task",
                "method",
                "than",
                "estimate",
                "lo",
                "hi",
                "reached",
                "runs",
                "paper_own",
                "verdict",
                "missing",
            ],
            &csv,
        ),
    };
    (table, quotes(paper))
}

/// A kind's key, as the data file spells it.
fn kind_key(kind: ClaimKind) -> &'static str {
    match kind {
        ClaimKind::Fewer => "fewer",
        ClaimKind::AtMost => "at_most",
        ClaimKind::MajorityAtMost => "majority_at_most",
        ClaimKind::NeverReaches => "never_reaches",
    }
}

fn csv_row(r: &ClaimRow) -> Vec<String> {
    let missing = match &r.verdict {
        ClaimVerdict::NotTested { missing } => missing.clone(),
        _ => String::new(),
    };
    vec![
        r.number.to_string(),
        r.claim.clone(),
        kind_key(r.kind).into(),
        r.paper_tasks
            .iter()
            .map(|t| t.key())
            .collect::<Vec<_>>()
            .join(" "),
        r.task.clone().unwrap_or_default(),
        r.method.clone().unwrap_or_default(),
        r.than.clone().unwrap_or_default(),
        csv_opt(r.interval.map(|i| i.estimate)),
        csv_opt(r.interval.map(|i| i.lo)),
        csv_opt(r.interval.map(|i| i.hi)),
        r.reached.map_or(String::new(), |(k, _)| k.to_string()),
        r.reached.map_or(String::new(), |(_, n)| n.to_string()),
        r.paper_own.clone(),
        r.verdict.key().into(),
        missing,
    ]
}

/// The numbered claims with their quotes, then the paper's text against its tables.
fn quotes(paper: &PaperData) -> String {
    let mut out = String::new();
    for (i, c) in paper.claims.iter().enumerate() {
        out.push_str(&format!(
            "{}. {} — \"{}\" ({})",
            i + 1,
            c.statement,
            c.quote,
            c.location
        ));
        if let Some(note) = &c.note {
            out.push_str(&format!(" {note}"));
        }
        out.push('\n');
    }
    let text: Vec<&str> = paper
        .inconsistencies
        .iter()
        .filter(|x| x.kind == InconsistencyKind::Text)
        .map(|x| x.note.as_str())
        .collect();
    if !text.is_empty() {
        out.push_str("\nThe paper's text against its own tables (from an outside reading; `data/sehgal2022.toml`):\n\n");
        for t in text {
            out.push_str(&format!("- {t}\n"));
        }
    }
    out
}
