//! "The paper's claims" on a small study written by hand, whose verdicts follow by hand:
//! GA+DDPG+HER reaches FetchReach in 1 epoch on every seed and DDPG+HER in 5 (every run of
//! one beats every run of the other: P = 1, and every resample too: supported); on the door
//! both reach in 3 on every seed (P = 1/2 in every resample: not separated); PPO reaches the
//! door on 3 of 4 seeds within 2,048 steps, far inside the paper's cap of 301,056, where the
//! paper says it never does (contradicted, 3/4); A2C never reaches, but within 3,000 steps
//! where the paper gave it 600,000 (not tested: the scale); no task is FetchPush and no
//! method DDPG (not tested: the task, the method).

mod common;

use std::path::{Path, PathBuf};

use gadrl::report::{claims, write_report, ClaimRow, ClaimVerdict, Study};
use gadrl::study::layout::{
    final_dir, write_json, FinalCap, MethodEntry, StudyManifest, TaskEntry, STUDY_SCHEMA,
};
use gadrl::study::paper::sehgal2022;
use gadrl_core::{EpochRecord, Hyperparams, ProgressCsv, RunConfig, StopRule, TrainerRecord};
use serde_json::json;

const MAX_EPOCHS: u32 = 6;
const SEEDS: [u64; 4] = [0, 1, 2, 3];
const STOP: StopRule = StopRule::FirstReach { threshold: 0.85 };

/// The tasks: name and type (the paper's FetchReach and DoorOpening columns).
const TASKS: [(&str, &str); 2] = [
    ("reach", "rapier.fetch_reach"),
    ("door", "rapier.door_reach"),
];

/// The methods: name and agent type (one worker each); their names are the paper's rows.
const METHODS: [(&str, &str); 4] = [
    ("DDPG+HER", "ddpg_her"),
    ("GA+DDPG+HER", "ddpg_her"),
    ("PPO", "ppo"),
    ("A2C", "a2c"),
];

/// The success per epoch of (method, task, seed): test and training success alike.
fn curve(method: &str, task: &str, seed: u64) -> Vec<f64> {
    let first = |e: usize| {
        (1..=MAX_EPOCHS as usize)
            .map(|k| f64::from(u8::from(k >= e)))
            .collect()
    };
    match (method, task) {
        ("GA+DDPG+HER", "reach") => first(1),
        ("DDPG+HER", "reach") => first(5),
        ("GA+DDPG+HER" | "DDPG+HER", "door") => first(3),
        ("PPO", "door") if seed < 3 => first(2),
        _ => vec![0.0; MAX_EPOCHS as usize],
    }
}

struct Fixture {
    _tmp: tempfile::TempDir,
    dir: PathBuf,
}

fn write_run(dir: &Path, task: &str, agent: &str, seed: u64, curve: &[f64]) {
    std::fs::create_dir_all(dir).unwrap();
    let mut csv = ProgressCsv::create(&dir.join(ProgressCsv::FILE), vec![]).unwrap();
    let records: Vec<EpochRecord> = curve
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let e = i as u32 + 1;
            let episodes = u64::from(e) * 10;
            EpochRecord {
                epoch: e,
                env_steps: episodes * 50,
                episodes,
                gradient_steps: u64::from(e) * 40,
                wall_s: f64::from(e) * 1.5,
                env_s: 0.25,
                test_success_rate: *s,
                test_mean_return: -1.0,
                train_success_rate: Some(*s),
                diagnostics: vec![],
            }
        })
        .collect();
    for r in &records {
        csv.append(r).unwrap();
    }
    let target = curve.iter().position(|s| *s >= 0.85).map(|i| i as u32 + 1);
    let config = RunConfig {
        task: json!({ "type": task }),
        agent: json!({ "type": agent }),
        trainer: TrainerRecord {
            max_epochs: MAX_EPOCHS,
            stop: STOP,
            run_to_cap: true,
            n_test_episodes: 10,
            workers: 1,
        },
    };
    common::run_record(seed, config, &records, target.map(|e| e as usize), 10.0)
        .write(dir)
        .unwrap();
}

fn write_study() -> Fixture {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("study");
    let manifest = StudyManifest {
        schema: STUDY_SCHEMA,
        gadrl_version: "0.1.0".into(),
        name: "claims".into(),
        config: json!({}),
        max_epochs: MAX_EPOCHS,
        final_seeds: SEEDS.to_vec(),
        tasks: TASKS
            .iter()
            .map(|(name, task_type)| TaskEntry {
                name: name.to_string(),
                task_type: task_type.to_string(),
                stop: STOP,
            })
            .collect(),
        methods: METHODS
            .iter()
            .map(|(name, agent)| MethodEntry {
                name: name.to_string(),
                agent_type: agent.to_string(),
                workers: 1,
                defaults: Hyperparams::new(),
                tune: None,
                final_caps: vec![
                    FinalCap {
                        max_epochs: MAX_EPOCHS,
                        max_env_steps: None,
                        steps_per_epoch: None,
                    };
                    TASKS.len()
                ],
                paper_row: None,
                agent_on: Default::default(),
                tasks: Vec::new(),
            })
            .collect(),
        sweeps: vec![],
    };
    std::fs::create_dir_all(&dir).unwrap();
    write_json(&dir.join(StudyManifest::FILE), &manifest).unwrap();
    for (method, agent) in METHODS {
        for (task, task_type) in TASKS {
            for seed in SEEDS {
                let run = final_dir(&dir, method, task, seed);
                write_run(&run, task_type, agent, seed, &curve(method, task, seed));
            }
        }
    }
    Fixture { _tmp: tmp, dir }
}

fn rows(f: &Fixture) -> Vec<ClaimRow> {
    let study = Study::load(&f.dir).unwrap();
    let tables = study.tables();
    claims(&study, &tables, &sehgal2022().unwrap())
}

/// The row of claim `id` on our task `task` (`None`: the row of the columns not tested).
fn row<'a>(rows: &'a [ClaimRow], id: &str, task: Option<&str>) -> &'a ClaimRow {
    rows.iter()
        .find(|r| {
            r.claim == id && r.task.as_deref() == task && (task.is_some() || r.method.is_none())
        })
        .unwrap_or_else(|| panic!("no row {id} on {task:?}"))
}

fn not_tested(r: &ClaimRow) -> &str {
    match &r.verdict {
        ClaimVerdict::NotTested { missing } => missing,
        v => panic!("{}: {v:?}, not untested", r.claim),
    }
}

#[test]
fn fewer_epochs_is_supported_where_every_run_beats_and_not_separated_on_a_tie() {
    let f = write_study();
    let rows = rows(&f);
    // FetchReach: 16 of 16 pairs have GA's 1 epoch below DDPG+HER's 5.
    let reach = row(&rows, "ga_fewer_epochs", Some("reach"));
    assert_eq!(reach.verdict, ClaimVerdict::Supported, "{reach:?}");
    let p = reach.interval.unwrap();
    assert_eq!((p.estimate, p.lo, p.hi), (1.0, 1.0, 1.0));
    assert_eq!(
        (reach.method.as_deref(), reach.than.as_deref()),
        (Some("GA+DDPG+HER"), Some("DDPG+HER"))
    );
    assert!(
        reach.evidence.contains("= 1.000 [1.000, 1.000]"),
        "{}",
        reach.evidence
    );
    // The door: every pair ties (3 against 3), in every resample: 1/2 exactly.
    let door = row(&rows, "ga_fewer_epochs", Some("door"));
    assert_eq!(door.verdict, ClaimVerdict::NotSeparated, "{door:?}");
    let p = door.interval.unwrap();
    assert_eq!((p.estimate, p.lo, p.hi), (0.5, 0.5, 0.5));
    // The paper's own Table 8: GA's 3 and 9 epochs (the door's 8 counted from 1) against 5
    // and 48.
    assert_eq!(reach.paper_own, "yes: 3 against 5");
    assert_eq!(door.paper_own, "yes: 9 against 48");
    // DDPG+HER's 2,500 steps on FetchReach against PPO's never: every pair.
    let ppo = row(&rows, "her_beats_ppo", Some("reach"));
    assert_eq!(ppo.verdict, ClaimVerdict::Supported, "{ppo:?}");
    assert_eq!(ppo.interval.unwrap().estimate, 1.0);
}

#[test]
fn a_baseline_reaching_within_the_papers_cap_contradicts_and_a_small_budget_is_untested() {
    let f = write_study();
    let rows = rows(&f);
    // PPO: 3 of 4 door runs reached at epoch 2, 1,000 env steps, logged by SB3 at 2,048.
    let ppo = row(&rows, "ppo_never", Some("door"));
    assert_eq!(ppo.verdict, ClaimVerdict::Contradicted, "{ppo:?}");
    assert_eq!(ppo.reached, Some((3, 4)));
    assert!(
        ppo.evidence.starts_with("3/4 of PPO's runs"),
        "{}",
        ppo.evidence
    );
    assert!(ppo.evidence.contains("301056 steps"), "{}", ppo.evidence);
    // A2C never reached, but had 3,000 steps where the paper's had 600,000.
    for task in ["reach", "door"] {
        let a2c = row(&rows, "a2c_never", Some(task));
        assert_eq!(a2c.reached, Some((0, 4)));
        let missing = not_tested(a2c);
        assert!(missing.starts_with("the scale"), "{missing}");
        assert!(
            missing.contains("3000 steps") && missing.contains("600000"),
            "{missing}"
        );
    }
}

#[test]
fn claims_without_our_task_or_method_are_not_tested_and_say_which() {
    let f = write_study();
    let rows = rows(&f);
    let headline = row(&rows, "headline_time_saving", None);
    assert_eq!(
        not_tested(headline),
        "no task of ours is the paper's Fetch Push"
    );
    // The columns ga_fewer_epochs has and the study does not, in one row.
    let untested = row(&rows, "ga_fewer_epochs", None);
    assert_eq!(
        not_tested(untested),
        "no task of ours is the paper's Fetch Pick & Place, Fetch Push, Aubo Reach"
    );
    let ddpg = row(&rows, "ddpg_never", None);
    assert_eq!(
        not_tested(ddpg),
        "no method of ours is set beside the paper's DDPG"
    );
    let her_ddpg = row(&rows, "her_beats_ddpg", None);
    assert!(not_tested(her_ddpg).ends_with("the paper's DDPG"));
    // Its own tables contradict that one on the door and leave PickAndPlace unreached.
    assert_eq!(
        her_ddpg.paper_own,
        "yes on 4 of 6; no on FetchPickAndPlace, DoorOpening"
    );
}

#[test]
fn the_majority_claim_counts_the_per_task_sizes() {
    let f = write_study();
    let rows = rows(&f);
    // FetchReach: GA's IQM 1 [1, 1] below 0.5 × DDPG+HER's 5 [5, 5] = 2.5: supported.
    let reach = row(&rows, "majority_over_half", Some("reach"));
    assert_eq!(reach.verdict, ClaimVerdict::Supported, "{reach:?}");
    // The door: 3 [3, 3] against 0.5 × 3 = 1.5: contradicted.
    let door = row(&rows, "majority_over_half", Some("door"));
    assert_eq!(door.verdict, ClaimVerdict::Contradicted, "{door:?}");
    // One of two supported is no majority, one of two contradicted is half: contradicted.
    let summary = rows
        .iter()
        .find(|r| r.claim == "majority_over_half" && r.task.is_none() && r.method.is_some())
        .unwrap();
    assert_eq!(summary.verdict, ClaimVerdict::Contradicted, "{summary:?}");
    assert_eq!(summary.paper_own, "no: on 3 of its 6");
}

#[test]
fn the_report_prints_each_verdict_beside_what_it_rests_on() {
    let f = write_study();
    write_report(&f.dir).unwrap();
    let report = f.dir.join("report");
    let md = std::fs::read_to_string(report.join("report.md")).unwrap();
    let section = md
        .split("## The paper's claims")
        .nth(1)
        .and_then(|s| s.split("\n## ").next())
        .expect("a claims section");
    let line = |start: &str, task: &str| {
        section
            .lines()
            .find(|l| l.starts_with(start) && l.contains(&format!("| {task} |")))
            .unwrap_or_else(|| panic!("no line {start} on {task}"))
            .to_string()
    };
    let reach = line("| 1 |", "reach");
    assert!(reach.contains("P(GA+DDPG+HER beats DDPG+HER) on epochs = 1.000 [1.000, 1.000]"));
    assert!(reach.ends_with("| supported |"), "{reach}");
    assert!(line("| 1 |", "door").ends_with("| not separated |"));
    assert!(line("| 13 |", "door").ends_with("| contradicted |"));
    assert!(line("| 14 |", "reach").contains("| not tested: the scale"));
    assert!(section.contains("not tested: no task of ours is the paper's Fetch Push |"));
    // The numbered claims with their quotes, and the paper's text against its tables.
    assert!(section.contains("4. GA+DDPG+HER saves 57 % of DDPG+HER's running time"));
    assert!(section.contains("706 against DDPG+HER's 960"));
    // claims.csv: one line per row, the verdict's key and the interval.
    let csv = std::fs::read_to_string(report.join("claims.csv")).unwrap();
    let ppo = csv
        .lines()
        .find(|l| l.starts_with("13,ppo_never,never_reaches,DoorOpening,door,PPO,"))
        .unwrap();
    assert!(
        ppo.contains(",3,4,") && ppo.contains(",contradicted,"),
        "{ppo}"
    );
    let reach = csv
        .lines()
        .find(|l| l.starts_with("1,ga_fewer_epochs,fewer,FetchReach,reach,"))
        .unwrap();
    assert!(
        reach.contains(",1,1,1,") && reach.contains(",supported,"),
        "{reach}"
    );
}
