use std::path::PathBuf;

use gadrl_core::{Hyperparams, StopRule};

use super::*;
use crate::tables::{AggregateRow, MeasureTable};
use gadrl_study::layout::{MethodEntry, StudyManifest, TaskEntry, STUDY_SCHEMA};

const CAP: u32 = 6;

fn study(tasks: &[&str], methods: &[&str]) -> Study {
    Study {
        dir: PathBuf::from("unused"),
        manifest: StudyManifest {
            schema: STUDY_SCHEMA,
            gadrl_version: "0.1.0".into(),
            name: "constructed".into(),
            config: serde_json::json!({}),
            max_epochs: CAP,
            final_seeds: vec![1, 2, 3, 4],
            tasks: tasks
                .iter()
                .map(|t| TaskEntry {
                    name: t.to_string(),
                    task_type: format!("rapier.{t}"),
                    stop: StopRule::FirstReach { threshold: 0.9 },
                })
                .collect(),
            methods: methods
                .iter()
                .map(|m| MethodEntry {
                    name: m.to_string(),
                    agent_type: "ddpg_her".into(),
                    workers: 1,
                    defaults: Hyperparams::new(),
                    tune: None,
                    final_caps: Vec::new(),
                    paper_row: None,
                    agent_on: Default::default(),
                    tasks: Vec::new(),
                })
                .collect(),
            sweeps: Vec::new(),
        },
        finals: Vec::new(),
        tunes: Vec::new(),
        sweeps: Vec::new(),
        sessions: Vec::new(),
    }
}

fn interval(estimate: f64, lo: f64, hi: f64) -> Interval {
    Interval { estimate, lo, hi }
}

/// A cell of `finished` runs, `reached` of them, with the given mean and IQM.
fn cell(
    task: &str,
    method: &str,
    (reached, finished): (usize, usize),
    mean: Option<f64>,
    iqm: Interval,
) -> Cell {
    Cell {
        task: task.into(),
        method: method.into(),
        finished,
        reached,
        failed: Vec::new(),
        missing: Vec::new(),
        mean,
        std: None,
        iqm: Some(iqm),
        capped: None,
        workers: 1,
    }
}

fn tables(cells: Vec<Cell>, aggregate: Vec<AggregateRow>) -> Tables {
    Tables {
        runs: Vec::new(),
        measures: vec![MeasureTable {
            measure: Measure::Epochs,
            cells,
        }],
        paper: Vec::new(),
        aggregate,
        hyperparams: Vec::new(),
        choices: Vec::new(),
        reevaluations: Vec::new(),
        costs: Vec::new(),
        warnings: Vec::new(),
    }
}

fn aggregate(method: &str, iqm: Interval) -> AggregateRow {
    AggregateRow {
        method: method.into(),
        finished: 4,
        reached: 4,
        not_finished: 0,
        iqm: Some(iqm),
    }
}

#[test]
fn every_method_at_epoch_one_is_a_tie_that_separates_nothing() {
    let methods = [TUNED_METHOD, CONTROL_METHOD, DEFAULT_METHOD];
    let s = study(&["reach"], &methods);
    let one = interval(1.0, 1.0, 1.0);
    let mut cells: Vec<Cell> = methods
        .iter()
        .map(|m| cell("reach", m, (4, 4), Some(1.0), one))
        .collect();
    let agg = methods
        .iter()
        .map(|m| aggregate(m, interval(1.0 / 6.0, 1.0 / 6.0, 1.0 / 6.0)));
    let f = findings(&s, &tables(cells.clone(), agg.clone().collect()));
    let t = &f.tasks[0];
    assert_eq!(t.fastest, Fastest::FirstEpochTie);
    assert!(t.against.is_empty() && t.control.is_none());
    assert_eq!(
        t.sentences,
        vec![
            "On reach, every method reached the target in the first epoch on every seed \
             (12 runs): the task separates nothing (a tie at epoch 1)."
                .to_string()
        ]
    );
    let o = f.overall.as_ref().unwrap();
    assert_eq!(o.lowest, methods.map(String::from).to_vec());
    assert_eq!(
        o.sentence,
        "Over all tasks, GA+DDPG+HER, RS+DDPG+HER and DDPG+HER tie for the lowest IQM of \
         epochs ÷ cap: 0.167 each."
    );
    // A failed unit is counted, not hidden.
    cells[1].failed = vec![(3, "boom".into())];
    cells[1].finished = 3;
    cells[1].reached = 3;
    let f = findings(&s, &tables(cells, agg.collect()));
    let t = &f.tasks[0];
    assert_eq!(t.fastest, Fastest::FirstEpochTie);
    assert_eq!(
        t.sentences[1],
        "GA+DDPG+HER and DDPG+HER reached it in 4 of 4 runs; RS+DDPG+HER (1 failed) \
         reached it in 3 of 3 runs."
    );
}

#[test]
fn no_method_reaching_the_target_says_the_cap_may_be_too_low() {
    let methods = ["PPO", "A2C", "DDPG"];
    let s = study(&["push"], &methods);
    let never = interval(f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let cells = methods
        .iter()
        .map(|m| cell("push", m, (0, 4), None, never))
        .collect();
    let agg = methods.iter().map(|m| aggregate(m, never)).collect();
    let f = findings(&s, &tables(cells, agg));
    let t = &f.tasks[0];
    assert_eq!(t.fastest, Fastest::NoneReached);
    assert!(t.against.is_empty());
    assert_eq!(
        t.sentences,
        vec![
            "On push, no method reached the target in any of the 12 finished runs within \
             the cap of 6 epochs: the cap may be too low."
                .to_string(),
            "PPO, A2C and DDPG never reached it in 4 runs.".to_string(),
        ]
    );
    let o = f.overall.unwrap();
    assert!(o.lowest.is_empty() && o.runner_up.is_none());
    assert!(
        o.sentence.contains("no method has a finite IQM"),
        "{}",
        o.sentence
    );
}

#[test]
fn the_fastest_against_the_default_the_others_and_the_control() {
    let methods = [TUNED_METHOD, CONTROL_METHOD, DEFAULT_METHOD, "PPO", "A2C"];
    let s = study(&["slide"], &methods);
    let never = interval(f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let mut cells = vec![
        cell(
            "slide",
            TUNED_METHOD,
            (4, 4),
            Some(3.0),
            interval(3.0, 2.0, 4.0),
        ),
        cell(
            "slide",
            CONTROL_METHOD,
            (4, 4),
            Some(4.5),
            interval(4.5, 3.5, 5.0),
        ),
        cell(
            "slide",
            DEFAULT_METHOD,
            (4, 4),
            Some(8.0),
            interval(8.0, 6.0, 10.0),
        ),
        cell("slide", "PPO", (0, 4), None, never),
        cell(
            "slide",
            "A2C",
            (3, 4),
            Some(4.0),
            interval(4.0, 3.0, f64::INFINITY),
        ),
    ];
    cells[3].missing = vec![4];
    cells[3].finished = 3;
    let agg = vec![
        aggregate(TUNED_METHOD, interval(0.5, 0.4, 0.6)),
        aggregate(CONTROL_METHOD, interval(0.75, 0.55, 0.9)),
        aggregate(DEFAULT_METHOD, interval(1.3, 1.0, 1.6)),
    ];
    let f = findings(&s, &tables(cells, agg));
    let t = &f.tasks[0];
    assert_eq!(t.fastest, Fastest::Methods(vec![TUNED_METHOD.into()]));
    let verdicts: Vec<(&str, Verdict)> = t
        .against
        .iter()
        .map(|c| (c.other.as_str(), c.verdict))
        .collect();
    assert_eq!(
        verdicts,
        vec![
            (CONTROL_METHOD, Verdict::Overlap),
            (DEFAULT_METHOD, Verdict::Below),
            ("PPO", Verdict::Below),
            ("A2C", Verdict::Overlap),
        ]
    );
    let default = &t.against[1];
    assert_eq!(default.ratio(), Some(3.0 / 8.0));
    assert_eq!(default.difference(), Some(5.0));
    assert_eq!(
        t.sentences,
        vec![
            "On slide, GA+DDPG+HER reached the target in the fewest epochs: IQM 3.00 epochs \
             [95 % CI 2.00, 4.00]."
                .to_string(),
            "Against the default DDPG+HER, IQM 8.00 epochs [95 % CI 6.00, 10.0], a ratio \
             of 0.375 (5.00 epochs fewer): its interval lies below; against PPO its \
             interval lies below; against A2C the intervals overlap, so the data do not \
             separate them."
                .to_string(),
            "GA+DDPG+HER, RS+DDPG+HER and DDPG+HER reached it in 4 of 4 runs; PPO \
             (1 missing) never reached it in 3 runs; A2C reached it in 3 of 4 runs."
                .to_string(),
            "GA+DDPG+HER against its equal-budget control RS+DDPG+HER: IQM 3.00 epochs \
             [95 % CI 2.00, 4.00] against 4.50 epochs [95 % CI 3.50, 5.00], a ratio of \
             0.667 (1.50 epochs fewer); the intervals overlap, so the data do not \
             separate them."
                .to_string(),
        ]
    );
    let o = f.overall.unwrap();
    assert_eq!(o.lowest, vec![TUNED_METHOD.to_string()]);
    let r = o.runner_up.as_ref().unwrap();
    assert_eq!(
        (r.other.as_str(), r.verdict),
        (CONTROL_METHOD, Verdict::Overlap)
    );
    assert_eq!(
        o.sentence,
        "Over all tasks, GA+DDPG+HER has the lowest IQM of epochs ÷ cap, 0.500 \
         [95 % CI 0.400, 0.600] (stratified by task); against the runner-up RS+DDPG+HER, \
         0.750 [95 % CI 0.550, 0.900], the intervals overlap, so the data do not separate \
         them."
    );
}

#[test]
fn intervals_compare_with_infinite_ends() {
    let a = interval(3.0, 2.0, 4.0);
    assert_eq!(
        Verdict::of(&a, &interval(5.0, 4.5, f64::INFINITY)),
        Verdict::Below
    );
    assert_eq!(Verdict::of(&a, &interval(4.0, 4.0, 5.0)), Verdict::Overlap);
    assert_eq!(
        Verdict::of(&interval(9.0, 8.0, f64::INFINITY), &a),
        Verdict::Above
    );
    let never = interval(f64::INFINITY, f64::INFINITY, f64::INFINITY);
    assert_eq!(Verdict::of(&never, &never), Verdict::Overlap);
}
