//! `gadrl::report` on a small study directory written by hand: every table number is checked
//! against values recomputed here from the curves the test wrote, the failed and missing
//! units show, and the figures are what `report.md` links (SVG series countable, PNGs
//! decodable).

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use gadrl::report::{findings, sig3, write_report, Fastest, ReportError, Study, Verdict};
use gadrl::study::layout::{
    final_dir, report_dir, sweep_dir, tune_dir, write_json, Chosen, MethodEntry, Reevaluation,
    StudyManifest, SweepEntry, TaskEntry, TuneEntry, UnitFailure, STUDY_SCHEMA,
};
use gadrl_core::{
    BestRecord, CostCounters, EpochRecord, EvalStatus, Evaluation, Hyperparams, ProgressCsv,
    RunConfig, RunRecord, SeedRun, StopRule, TrainerRecord, EVALUATION_SCHEMA,
};
use serde_json::json;

const MAX_EPOCHS: u32 = 6;
const SEEDS: [u64; 4] = [100, 101, 102, 103];
const GA: &str = "GA+DDPG+HER";
const RS: &str = "RS+DDPG+HER";
const PPO: &str = "PPO";
const FAILED_REASON: &str = "agent diverged: critic loss NaN at epoch 3, step 1200 | \
    the replay held 24000 transitions and the last update clipped every gradient norm to 1.0";

/// The tasks: name and stop rule.
fn tasks() -> Vec<(&'static str, StopRule)> {
    vec![
        ("reach", StopRule::FirstReach { threshold: 0.85 }),
        (
            "door",
            StopRule::Consecutive {
                n: 2,
                threshold: 1.0,
            },
        ),
    ]
}

/// The task type of a task name: tasks the paper's tables have columns for.
fn task_type(name: &str) -> &'static str {
    match name {
        "reach" => "rapier.fetch_reach",
        _ => "rapier.door_reach",
    }
}

/// The methods: name, agent type, workers.
fn methods() -> Vec<(&'static str, &'static str, usize)> {
    vec![(GA, "ddpg_her", 4), (RS, "ddpg_her", 4), (PPO, "ppo", 1)]
}

/// What the unit (method, task, seed) is: a curve, a failure or nothing.
enum Unit {
    Curve(Vec<f64>),
    Failed,
    Missing,
}

fn unit(m: usize, t: usize, seed: u64) -> Unit {
    let (method, task) = (methods()[m].0, tasks()[t].0);
    match (method, task, seed) {
        (PPO, "door", 102) => return Unit::Failed,
        (RS, "door", 103) => return Unit::Missing,
        (PPO, "reach", 103) => return Unit::Curve(vec![0.4; MAX_EPOCHS as usize]),
        (PPO, "door", 101) => return Unit::Curve(vec![0.6; MAX_EPOCHS as usize]),
        // A fast GA run: GA+DDPG+HER's reach epochs spread over the paper's 3.
        (GA, "reach", 102) => return Unit::Curve(vec![0.5, 0.9, 1.0, 1.0, 1.0, 1.0]),
        _ => {}
    }
    let speed = 1.0 + 0.25 * ((seed + m as u64) % 3) as f64 + 0.1 * m as f64 + 0.05 * t as f64;
    let mut curve: Vec<f64> = (1..=MAX_EPOCHS)
        .map(|e| (0.2 * f64::from(e) * speed).min(1.0))
        .collect();
    if task == "door" && seed % 2 == 0 {
        curve[3] = 0.5; // breaks a streak: the consecutive rule must wait
    }
    Unit::Curve(curve)
}

/// The progress.csv rows of a curve (the counters follow from the epoch and the workers).
fn records(curve: &[f64], workers: usize, seed: u64) -> Vec<EpochRecord> {
    curve
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let e = i as u32 + 1;
            let episodes = u64::from(e) * 10 * workers as u64;
            EpochRecord {
                epoch: e,
                env_steps: episodes * 50,
                episodes,
                gradient_steps: u64::from(e) * 40,
                // Three decimals at most: progress.csv keeps three.
                wall_s: f64::from(e) * 1.5 + seed as f64 * 0.125,
                env_s: 0.25,
                test_success_rate: *s,
                test_mean_return: -1.0,
                train_success_rate: Some(train_success(*s)),
                diagnostics: vec![],
            }
        })
        .collect()
}

/// The last-100 training success beside a test success: a little lower (exploration).
fn train_success(test: f64) -> f64 {
    (test - 0.15).max(0.0)
}

/// The first epoch (1-based) where the rule holds, computed here without the library.
fn first_target(curve: &[f64], stop: StopRule) -> Option<usize> {
    match stop {
        StopRule::FirstReach { threshold } => curve.iter().position(|s| *s >= threshold),
        StopRule::Consecutive { n, threshold } => {
            let n = n as usize;
            (n - 1..curve.len()).find(|&i| curve[i + 1 - n..=i].iter().all(|s| *s >= threshold))
        }
    }
    .map(|i| i + 1)
}

fn hp(pairs: &[(&str, f64)]) -> Hyperparams {
    pairs.iter().map(|(k, v)| (*k, json!(v))).collect()
}

fn evaluation(index: u64, batch: Option<u64>, fitness: f64, status: EvalStatus) -> Evaluation {
    Evaluation {
        schema: EVALUATION_SCHEMA,
        index,
        batch,
        genome: None,
        hyperparams: hp(&[("polyak", 0.9 + index as f64 * 0.01), ("gamma", 0.98)]),
        seeds: vec![index + 1],
        status,
        cached_of: None,
        fitness,
        epochs_to_target: None,
        epochs_trained: 0,
        runs: vec![],
        value: None,
        wall_s: 0.0,
    }
}

fn jsonl(path: &Path, records: &[Evaluation]) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    let lines: Vec<String> = records
        .iter()
        .map(|e| serde_json::to_string(e).unwrap())
        .collect();
    std::fs::write(path, lines.join("\n") + "\n").unwrap();
}

/// The GA tune on reach: two generations of three. Epochs saved: the pruned record 3 ran
/// 2 of 6 epochs (4 saved); the cache hit 4 copies record 1, which trained 4.
fn ga_evaluations() -> Vec<Evaluation> {
    let mut e = vec![
        evaluation(0, Some(0), 0.2, EvalStatus::Ok),
        evaluation(1, Some(0), 0.25, EvalStatus::Ok),
        evaluation(
            2,
            Some(0),
            f64::NEG_INFINITY,
            EvalStatus::Failed {
                reason: "boom".into(),
            },
        ),
        evaluation(3, Some(1), 0.1, EvalStatus::Pruned { at: 2 }),
        evaluation(4, Some(1), 0.25, EvalStatus::Ok),
        evaluation(5, Some(1), 0.5, EvalStatus::Ok),
    ];
    for (r, (trained, wall)) in
        e.iter_mut()
            .zip([(5, 10.0), (4, 8.0), (0, 1.0), (2, 4.0), (0, 0.0), (2, 3.0)])
    {
        r.epochs_trained = trained;
        r.wall_s = wall;
    }
    // The best (fitness 1/2) reached the target at epoch 2, as best.json says.
    e[5].epochs_to_target = Some(2.0);
    e[3].runs = vec![SeedRun {
        seed: 4,
        epochs_to_target: None,
        success: vec![0.1, 0.2],
        returns: vec![-1.0, -1.0],
    }];
    e[4].cached_of = Some(1);
    e[4].hyperparams = e[1].hyperparams.clone();
    e
}

struct Fixture {
    _tmp: tempfile::TempDir,
    dir: PathBuf,
}

fn write_study() -> Fixture {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("study");
    std::fs::create_dir_all(&dir).unwrap();
    let defaults = hp(&[("polyak", 0.95), ("gamma", 0.98)]);
    let tune = |optimizer: &str| TuneEntry {
        optimizer: optimizer.into(),
        tune_on: Some("reach".into()),
        separately: Vec::new(),
        max_epochs: MAX_EPOCHS,
        reevaluate_top: 2,
        keys: vec!["polyak".into(), "gamma".into()],
    };
    let manifest = StudyManifest {
        schema: STUDY_SCHEMA,
        gadrl_version: "0.1.0".into(),
        name: "tiny study".into(),
        config: json!({}),
        max_epochs: MAX_EPOCHS,
        final_seeds: SEEDS.to_vec(),
        tasks: tasks()
            .into_iter()
            .map(|(name, stop)| TaskEntry {
                name: name.into(),
                // The paper's FetchReach and DoorOpening columns (the report only reads names).
                task_type: task_type(name).into(),
                stop,
            })
            .collect(),
        methods: methods()
            .into_iter()
            .map(|(name, agent, workers)| MethodEntry {
                name: name.into(),
                agent_type: agent.into(),
                workers,
                defaults: if agent == "ppo" {
                    Hyperparams::new()
                } else {
                    defaults.clone()
                },
                tune: match name {
                    GA => Some(tune("ga")),
                    RS => Some(tune("random_search")),
                    _ => None,
                },
                final_caps: Vec::new(),
                // Set beside the paper's default DDPG+HER: the reference of time ratios.
                paper_row: (name == RS).then(|| "DDPG+HER".into()),
                agent_on: Default::default(),
                tasks: Vec::new(),
            })
            .collect(),
        sweeps: vec![SweepEntry {
            name: "polyak".into(),
            task: "reach".into(),
            key: "polyak".into(),
        }],
    };
    write_json(&dir.join(StudyManifest::FILE), &manifest).unwrap();
    for (m, (method, agent, workers)) in methods().into_iter().enumerate() {
        for (t, (task, stop)) in tasks().into_iter().enumerate() {
            for seed in SEEDS {
                let run_dir = final_dir(&dir, method, task, seed);
                std::fs::create_dir_all(&run_dir).unwrap();
                let curve = match unit(m, t, seed) {
                    Unit::Curve(c) => c,
                    Unit::Failed => {
                        let f = UnitFailure {
                            schema: STUDY_SCHEMA,
                            reason: FAILED_REASON.into(),
                        };
                        write_json(&run_dir.join(UnitFailure::FILE), &f).unwrap();
                        continue;
                    }
                    Unit::Missing => continue,
                };
                let recs = records(&curve, workers, seed);
                let mut csv =
                    ProgressCsv::create(&run_dir.join(ProgressCsv::FILE), vec!["loss".into()])
                        .unwrap();
                for r in &recs {
                    csv.append(r).unwrap();
                }
                let target = first_target(&curve, stop);
                // One run.json disagrees with its curve: the report must say so.
                let recorded = if (method, task, seed) == (GA, "reach", 100) {
                    Some(MAX_EPOCHS)
                } else {
                    target.map(|e| e as u32)
                };
                let config = RunConfig {
                    task: json!({"type": task}),
                    agent: json!({"type": agent}),
                    trainer: TrainerRecord {
                        max_epochs: MAX_EPOCHS,
                        stop,
                        run_to_cap: true,
                        n_test_episodes: 10,
                        workers,
                    },
                };
                let mut record = common::run_record(seed, config, &recs, target, 20.0);
                record.outcome.epochs_to_target = recorded;
                record.write(&run_dir).unwrap();
            }
        }
    }
    // The GA's tune, with best.json and a chosen.json with two re-evaluations.
    let ga_dir = tune_dir(&dir, GA, "reach");
    jsonl(&ga_dir.join("evaluations.jsonl"), &ga_evaluations());
    let best = BestRecord {
        schema: 1,
        gadrl_version: "0.1.0".into(),
        seed: 7,
        finished: true,
        index: Some(5),
        seeds: vec![6],
        genome: None,
        hyperparams: Some(ga_evaluations()[5].hyperparams.clone()),
        fitness: 0.5,
        epochs_to_target: Some(2.0),
        cost: CostCounters {
            evaluations: 6,
            evaluated: 5,
            cache_hits: 1,
            failed: 1,
            pruned: 1,
            epochs_trained: 13,
        },
    };
    write_json(&ga_dir.join("best.json"), &best).unwrap();
    let reeval = |index: u64, tune_fitness: f64, fitness: f64| Reevaluation {
        index,
        hyperparams: ga_evaluations()[index as usize].hyperparams.clone(),
        tune_fitness,
        seeds: vec![50, 51],
        epochs_to_target: vec![Some(3), None],
        fitness,
    };
    let chosen = Chosen {
        schema: STUDY_SCHEMA,
        index: 5,
        hyperparams: hp(&[("polyak", 0.9), ("gamma", 0.99)]),
        tune_fitness: 0.5,
        reevaluated: vec![reeval(5, 0.5, 0.3), reeval(1, 0.25, 0.28)],
    };
    write_json(&ga_dir.join(Chosen::FILE), &chosen).unwrap();
    // Random search: no batch field (grouped by index / 10), no best.json, no re-evaluation.
    let rs_dir = tune_dir(&dir, RS, "reach");
    let rs: Vec<Evaluation> = [0.1, 0.3, 0.2]
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let mut e = evaluation(i as u64 + 10, None, *f, EvalStatus::Ok);
            e.epochs_trained = 3;
            e.wall_s = 36.0;
            e
        })
        .collect();
    jsonl(&rs_dir.join("evaluations.jsonl"), &rs);
    let rs_chosen = Chosen {
        schema: STUDY_SCHEMA,
        index: 11,
        hyperparams: rs[1].hyperparams.clone(),
        tune_fitness: 0.3,
        reevaluated: vec![],
    };
    write_json(&rs_dir.join(Chosen::FILE), &rs_chosen).unwrap();
    // The sweep: three values of polyak.
    let sweep: Vec<Evaluation> = [0.9, 0.95, 0.99]
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let mut e = evaluation(i as u64, Some(0), 0.2, EvalStatus::Ok);
            e.hyperparams = hp(&[("polyak", *v)]);
            e.runs = vec![SeedRun {
                seed: 30 + i as u64,
                epochs_to_target: None,
                success: (1..=MAX_EPOCHS)
                    .map(|k| f64::from(k) / (6.0 + i as f64))
                    .collect(),
                returns: vec![0.0; MAX_EPOCHS as usize],
            }];
            e
        })
        .collect();
    jsonl(&sweep_dir(&dir, "polyak").join("evaluations.jsonl"), &sweep);
    Fixture { _tmp: tmp, dir }
}

/// A CSV file as header → value maps (quoted fields with commas and doubled quotes).
fn read_csv(path: &Path) -> Vec<BTreeMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut rows: Vec<Vec<String>> = Vec::new();
    let (mut row, mut field, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => row.push(std::mem::take(&mut field)),
            ('\n', false) => {
                row.push(std::mem::take(&mut field));
                rows.push(std::mem::take(&mut row));
            }
            (c, _) => field.push(c),
        }
    }
    let header = rows.remove(0);
    rows.into_iter()
        .map(|r| {
            assert_eq!(r.len(), header.len(), "{}: {r:?}", path.display());
            header.iter().cloned().zip(r).collect()
        })
        .collect()
}

fn num(row: &BTreeMap<String, String>, key: &str) -> Option<f64> {
    let v = &row[key];
    (!v.is_empty()).then(|| {
        if v == "inf" {
            f64::INFINITY
        } else {
            v.parse().unwrap_or_else(|e| panic!("{key} = {v:?}: {e}"))
        }
    })
}

fn assert_close(got: Option<f64>, want: Option<f64>, what: &str) {
    match (got, want) {
        (Some(g), Some(w)) if g == w || (g - w).abs() <= 1e-9 * w.abs().max(1.0) => {}
        (None, None) => {}
        _ => panic!("{what}: got {got:?}, want {want:?}"),
    }
}

/// The IQM as `scipy.stats.trim_mean(x, 0.25)`: ⌊n/4⌋ values dropped at each end of the
/// sorted sample, the mean of the rest (written out apart from the library's).
fn reference_iqm(values: &[f64]) -> f64 {
    let mut s = values.to_vec();
    s.sort_by(f64::total_cmp);
    let cut = s.len() / 4;
    let kept: Vec<f64> = s
        .iter()
        .skip(cut)
        .take(s.len() - 2 * cut)
        .copied()
        .collect();
    kept.iter().sum::<f64>() / kept.len() as f64
}

/// What the test expects of one unit's measure: Some(value) reached, Some(None) never.
fn expected(m: usize, t: usize, seed: u64) -> Result<Option<[f64; 4]>, &'static str> {
    let workers = methods()[m].2;
    match unit(m, t, seed) {
        Unit::Failed => Err("failed"),
        Unit::Missing => Err("missing"),
        Unit::Curve(curve) => Ok(first_target(&curve, tasks()[t].1).map(|e| {
            let r = &records(&curve, workers, seed)[e - 1];
            [r.episodes as f64, r.wall_s, r.env_steps as f64, e as f64]
        })),
    }
}

fn mean_std(x: &[f64]) -> (Option<f64>, Option<f64>) {
    if x.is_empty() {
        return (None, None);
    }
    let m = x.iter().sum::<f64>() / x.len() as f64;
    let sd = (x.len() > 1)
        .then(|| (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt());
    (Some(m), sd)
}

#[test]
fn every_table_number_matches_the_progress_files() {
    let fx = write_study();
    let summary = write_report(&fx.dir).unwrap();
    let out = report_dir(&fx.dir);
    for (k, measure) in ["episodes", "wall_s", "env_steps", "epochs"]
        .into_iter()
        .enumerate()
    {
        let rows = read_csv(&out.join(format!("measure-{measure}.csv")));
        assert!(summary
            .tables
            .contains(&out.join(format!("measure-{measure}.csv"))));
        assert_eq!(rows.len(), tasks().len() * methods().len());
        let mut seen = BTreeSet::new();
        for row in &rows {
            let t = tasks().iter().position(|x| x.0 == row["task"]).unwrap();
            let m = methods().iter().position(|x| x.0 == row["method"]).unwrap();
            seen.insert((t, m));
            let results: Vec<_> = SEEDS.iter().map(|s| expected(m, t, *s)).collect();
            let finished: Vec<f64> = results
                .iter()
                .filter_map(|r| r.as_ref().ok())
                .map(|r| r.map_or(f64::INFINITY, |v| v[k]))
                .collect();
            let reached: Vec<f64> = finished.iter().copied().filter(|v| v.is_finite()).collect();
            let what = format!("{measure} {} {}", row["task"], row["method"]);
            let count = |want: &str| {
                results
                    .iter()
                    .filter(|r| r.as_ref().err() == Some(&want))
                    .count()
            };
            assert_eq!(num(row, "runs"), Some(finished.len() as f64), "{what}");
            assert_eq!(num(row, "reached"), Some(reached.len() as f64), "{what}");
            assert_eq!(
                num(row, "never"),
                Some((finished.len() - reached.len()) as f64),
                "{what}"
            );
            assert_eq!(num(row, "failed"), Some(count("failed") as f64));
            assert_eq!(num(row, "missing"), Some(count("missing") as f64));
            let (mean, sd) = mean_std(&reached);
            assert_close(num(row, "mean"), mean, &format!("{what} mean"));
            assert_close(num(row, "std"), sd, &format!("{what} std"));
            let iqm = reference_iqm(&finished);
            assert_close(num(row, "iqm"), Some(iqm), &format!("{what} iqm"));
            let (lo, hi) = (num(row, "iqm_lo").unwrap(), num(row, "iqm_hi").unwrap());
            let min = finished.iter().copied().fold(f64::INFINITY, f64::min);
            let max = finished.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            assert!(
                min <= lo && lo <= iqm && iqm <= hi && hi <= max,
                "{what}: {lo} {hi}"
            );
        }
        assert_eq!(seen.len(), rows.len());
    }
    // Every run, one row each.
    let runs = read_csv(&out.join("runs.csv"));
    assert_eq!(runs.len(), methods().len() * tasks().len() * SEEDS.len());
    for row in &runs {
        let t = tasks().iter().position(|x| x.0 == row["task"]).unwrap();
        let m = methods().iter().position(|x| x.0 == row["method"]).unwrap();
        let seed: u64 = row["seed"].parse().unwrap();
        let keys = [
            "episodes_to_target",
            "wall_s_to_target",
            "env_steps_to_target",
            "epochs_to_target",
        ];
        match expected(m, t, seed) {
            Err(status) => assert_eq!(row["status"], status),
            Ok(None) => {
                assert_eq!(row["status"], "never");
                assert_eq!(num(row, "epochs_run"), Some(f64::from(MAX_EPOCHS)));
            }
            Ok(Some(v)) => {
                assert_eq!(row["status"], "reached");
                for (key, want) in keys.iter().zip(v) {
                    assert_close(num(row, key), Some(want), key);
                }
            }
        }
    }
    // All tasks: epochs ÷ the cap, never = ∞, pooled.
    for row in read_csv(&out.join("aggregate.csv")) {
        let m = methods().iter().position(|x| x.0 == row["method"]).unwrap();
        let pooled: Vec<f64> = (0..tasks().len())
            .flat_map(|t| SEEDS.iter().map(move |s| expected(m, t, *s)))
            .filter_map(Result::ok)
            .map(|r| r.map_or(f64::INFINITY, |v| v[3] / f64::from(MAX_EPOCHS)))
            .collect();
        assert_eq!(num(&row, "runs"), Some(pooled.len() as f64));
        let iqm = reference_iqm(&pooled);
        assert_close(num(&row, "iqm"), Some(iqm), "aggregate iqm");
        let (lo, hi) = (num(&row, "iqm_lo").unwrap(), num(&row, "iqm_hi").unwrap());
        assert!(lo <= iqm && iqm <= hi, "{lo} {iqm} {hi}");
    }
    // The same numbers from the pure API, and no warning but the one planted.
    let tables = Study::load(&fx.dir).unwrap().tables();
    assert_eq!(tables.runs.len(), runs.len());
    assert_eq!(tables.warnings.len(), 1, "{:?}", tables.warnings);
    let epochs = &tables.measures[3];
    let cell = epochs
        .cells
        .iter()
        .find(|c| c.task == "door" && c.method == PPO)
        .unwrap();
    assert_eq!((cell.finished, cell.reached), (3, 2));
    assert_eq!(cell.failed, vec![(102, FAILED_REASON.to_string())]);
}

#[test]
fn failed_missing_and_inconsistent_units_are_shown() {
    let fx = write_study();
    write_report(&fx.dir).unwrap();
    let out = report_dir(&fx.dir);
    let rows = read_csv(&out.join("measure-epochs.csv"));
    let cell = |task: &str, method: &str| {
        rows.iter()
            .find(|r| r["task"] == task && r["method"] == method)
            .unwrap()
            .clone()
    };
    let ppo_door = cell("door", PPO);
    assert_eq!(ppo_door["failures"], format!("seed 102: {FAILED_REASON}"));
    assert_eq!(cell("door", RS)["missing"], "1");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    // The Markdown cell: the reason truncated, its pipe escaped, the seed named.
    let line = md
        .lines()
        .find(|l| l.starts_with("| door | PPO |") && l.contains("failed: "))
        .expect("the failed PPO door cell");
    assert!(
        line.contains("failed: agent diverged: critic loss NaN at epoch 3"),
        "{line}"
    );
    assert!(line.contains("…") && line.contains("(seed 102)"), "{line}");
    assert!(line.contains("\\|"), "{line}");
    assert!(md.contains("missing (seed 103)"), "{md}");
    // One of four PPO reach runs never reached: the count shows, the IQM stays finite.
    let ppo_reach = cell("reach", PPO);
    assert_eq!(
        (&ppo_reach["reached"][..], &ppo_reach["runs"][..]),
        ("3", "4")
    );
    assert!(num(&ppo_reach, "iqm").unwrap().is_finite());
    // PPO door: one of three finished runs never reached (> 25 %): IQM ∞, printed so.
    assert_eq!(num(&ppo_door, "iqm"), Some(f64::INFINITY));
    assert!(md
        .lines()
        .any(|l| l.starts_with("| door | PPO |") && l.contains("not reached (∞)")));
    // The run.json that disagrees with its progress.csv is named.
    assert!(md.contains("GA+DDPG+HER / reach / seed 100: run.json says epochs to target 6"));
    // Units and conventions are explained.
    for needle in [
        "4 emulated workers",
        "collected and trained in the agent's own rollouts",
        "disjoint",
        "setup",
        "stratified",
    ] {
        assert!(md.contains(needle), "report.md lacks {needle:?}");
    }
}

#[test]
fn hyperparameter_and_cost_tables() {
    let fx = write_study();
    write_report(&fx.dir).unwrap();
    let out = report_dir(&fx.dir);
    let hp = read_csv(&out.join("hyperparams.csv"));
    let find = |method: &str, key: &str| {
        hp.iter()
            .find(|r| r["method"] == method && r["key"] == key)
            .unwrap()
            .clone()
    };
    let polyak = find(GA, "polyak");
    assert_eq!(
        (&polyak["default"][..], &polyak["chosen"][..]),
        ("0.95", "0.9")
    );
    assert_eq!(polyak["tuned_on"], "reach");
    assert_eq!(find(GA, "gamma")["chosen"], "0.99");
    assert_eq!(hp.len(), 4);
    let choice = read_csv(&out.join("choice.csv"));
    let ga = choice.iter().find(|r| r["method"] == GA).unwrap();
    assert_eq!(num(ga, "tune_fitness"), Some(0.5));
    assert_eq!(num(ga, "reevaluated_fitness"), Some(0.3));
    assert_eq!(
        ga["any_reached"], "true",
        "some GA evaluation reached the target"
    );
    let rs = choice.iter().find(|r| r["method"] == RS).unwrap();
    assert_eq!(num(rs, "reevaluated_fitness"), None);
    assert_eq!(
        rs["any_reached"], "false",
        "no random-search evaluation reached it"
    );
    assert_eq!(read_csv(&out.join("reevaluations.csv")).len(), 2);
    let cost = read_csv(&out.join("cost.csv"));
    let ga = cost.iter().find(|r| r["method"] == GA).unwrap();
    for (key, want) in [
        ("evaluations", 6.0),
        ("evaluated", 5.0),
        ("cache_hits", 1.0),
        ("pruned", 1.0),
        ("failed", 1.0),
        ("epochs_trained", 13.0),
        ("epochs_saved_pruned", 4.0),
        ("epochs_saved_cached", 4.0),
        ("epochs_saved", 8.0),
    ] {
        assert_eq!(num(ga, key), Some(want), "{key}");
    }
    assert_close(num(ga, "core_hours"), Some(26.0 / 3600.0), "core hours");
    // Without best.json the counters come from the records.
    let rs = cost.iter().find(|r| r["method"] == RS).unwrap();
    assert_eq!(num(rs, "evaluations"), Some(3.0));
    assert_eq!(num(rs, "epochs_trained"), Some(9.0));
    assert_close(num(rs, "core_hours"), Some(0.03), "core hours");
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("0.300 (chosen among 2 re-evaluated)"), "{md}");
}

/// `(stroke colour, vertex count)` of every series (2 px `<polyline>`) in an SVG.
fn series(svg: &str) -> Vec<(String, usize)> {
    series_of_width(svg, |w| w == 2)
        .into_iter()
        .map(|(colour, n, _)| (colour, n))
        .collect()
}

/// The polylines whose stroke width passes `wanted`, in drawing order: (colour, vertices,
/// width).
fn series_of_width(svg: &str, wanted: impl Fn(u32) -> bool) -> Vec<(String, usize, u32)> {
    let attr = |tag: &str, name: &str| -> Option<String> {
        let start = tag.find(&format!(" {name}=\""))? + name.len() + 3;
        Some(tag[start..].split('"').next()?.to_string())
    };
    svg.split("<polyline")
        .skip(1)
        .map(|rest| &rest[..rest.find("/>").unwrap()])
        .filter_map(|tag| {
            let width: u32 = attr(tag, "stroke-width")?.parse().ok()?;
            wanted(width).then(|| {
                let points = attr(tag, "points").unwrap();
                (
                    attr(tag, "stroke").unwrap(),
                    points.split_whitespace().count(),
                    width,
                )
            })
        })
        .collect()
}

fn svg_size(svg: &str) -> (u32, u32) {
    let head = &svg[svg.find("<svg").unwrap()..];
    let get = |name: &str| -> u32 {
        let s = head.find(&format!("{name}=\"")).unwrap() + name.len() + 2;
        head[s..].split('"').next().unwrap().parse().unwrap()
    };
    (get("width"), get("height"))
}

#[test]
fn figures_are_linked_and_well_formed() {
    let fx = write_study();
    let summary = write_report(&fx.dir).unwrap();
    let out = report_dir(&fx.dir);
    let md = std::fs::read_to_string(&summary.markdown).unwrap();
    // Every link of report.md names a file that exists.
    let links: Vec<&str> = md
        .split("](")
        .skip(1)
        .map(|rest| &rest[..rest.find(')').unwrap()])
        .collect();
    for link in &links {
        assert!(out.join(link).is_file(), "{link} is linked but missing");
    }
    let stems = [
        "summary-env_steps",
        "success-reach",
        "success-door",
        "return-reach",
        "return-door",
        "tune-progress-reach",
        "sweep-polyak",
    ];
    for stem in stems {
        for ext in ["png", "svg"] {
            let file = format!("{stem}.{ext}");
            assert!(
                links.contains(&file.as_str()),
                "report.md does not link {file}"
            );
            assert!(summary.figures.contains(&out.join(&file)));
        }
        let svg = std::fs::read_to_string(out.join(format!("{stem}.svg"))).unwrap();
        // The PNG decodes, at the SVG's size, and is not blank.
        let decoder =
            png::Decoder::new(std::fs::File::open(out.join(format!("{stem}.png"))).unwrap());
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), svg_size(&svg), "{stem}");
        assert!(info.width >= 720 && info.height >= 400);
        let pixels = &buf[..info.buffer_size()];
        let white = pixels.iter().filter(|b| **b == 255).count();
        assert!(white < pixels.len() * 99 / 100, "{stem}.png is blank");
        // The tunes' best-so-far curves are nested (each drawn earlier wider), so they are
        // the polylines of width 2 and up; the batch means are width 1.
        let found = if stem.starts_with("tune-progress-") {
            let nested = series_of_width(&svg, |w| w >= 2);
            let widths: Vec<u32> = nested.iter().map(|s| s.2).collect();
            assert!(
                widths.windows(2).all(|w| w[0] > w[1]) && widths.last() == Some(&2),
                "{stem}: each later best-so-far curve must be narrower, so none hides another: \
                 {widths:?}"
            );
            nested.into_iter().map(|(c, n, _)| (c, n)).collect()
        } else {
            series(&svg)
        };
        let want = match stem {
            // One median series per method (every method finished a run on each task).
            "success-reach" | "success-door" | "return-reach" | "return-door" => methods().len(),
            // GA and random search, best so far each.
            "tune-progress-reach" => 2,
            // Marks only (counted by `summary_figure_has_one_mark_per_finished_run`).
            "summary-env_steps" => 0,
            _ => 3,
        };
        assert_eq!(found.len(), want, "{stem}: {found:?}");
        let colours: BTreeSet<&String> = found.iter().map(|(c, _)| c).collect();
        assert_eq!(colours.len(), want, "{stem}: series share a colour");
        if stem.starts_with("success-") || stem.starts_with("sweep-") || stem.starts_with("return-")
        {
            assert!(
                found.iter().all(|(_, n)| *n == MAX_EPOCHS as usize),
                "{stem}: {found:?}"
            );
            for (name, _, _) in methods() {
                assert!(
                    stem.starts_with("sweep-") || svg.contains(name),
                    "{stem} lacks {name}"
                );
            }
        } else if stem.starts_with("tune-progress-") {
            // Two generations of the GA; one fallback generation of random search.
            let mut counts: Vec<usize> = found.iter().map(|(_, n)| *n).collect();
            counts.sort();
            assert_eq!(counts, vec![1, 2]);
        }
    }
    assert!(std::fs::read_to_string(out.join("sweep-polyak.svg"))
        .unwrap()
        .contains("polyak = 0.95"));
}

/// Every `<name …/>` element of an SVG: its attributes.
fn elements(svg: &str, name: &str) -> Vec<BTreeMap<String, String>> {
    svg.split(&format!("<{name} "))
        .skip(1)
        .map(|rest| {
            let tag = &rest[..rest.find('>').unwrap()];
            let mut attrs = BTreeMap::new();
            for part in tag.split('"').collect::<Vec<_>>().chunks(2) {
                if let [key, value] = part {
                    let key = key.trim().trim_end_matches('=');
                    attrs.insert(key.to_string(), value.to_string());
                }
            }
            attrs
        })
        .collect()
}

/// The vertices of a `points` attribute.
fn vertices(points: &str) -> Vec<(i64, i64)> {
    points
        .split_whitespace()
        .map(|p| {
            let (x, y) = p.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect()
}

#[test]
fn summary_figure_has_one_mark_per_finished_run() {
    use gadrl::report::plot::{DOT_RADIUS, PALETTE, RING_RADIUS, WHISKER_WIDTH};
    let fx = write_study();
    write_report(&fx.dir).unwrap();
    let out = report_dir(&fx.dir);
    let svg = std::fs::read_to_string(out.join("summary-env_steps.svg")).unwrap();
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    // The first figure of the Figures section.
    let figures = &md[md.find("## Figures").unwrap()..];
    assert!(
        figures.find("(summary-env_steps.png)").unwrap() < figures.find(".png)").unwrap() + 1,
        "summary-env_steps is not the first figure"
    );
    assert!(md.contains("(summary-env_steps.svg)"));
    let colour = |m: usize| {
        let c = PALETTE[m];
        format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
    };
    let plot_width = 720.0;
    let int = |e: &BTreeMap<String, String>, k: &str| -> f64 { e[k].parse().unwrap() };
    // Every run mark: (x, y, colour, reached?). Dots are filled, rings hollow.
    let mut runs: Vec<(f64, f64, String, bool)> = Vec::new();
    let mut legend_samples = 0;
    for c in elements(&svg, "circle") {
        let (x, y) = (int(&c, "cx"), int(&c, "cy"));
        let reached = match (c["r"].parse::<u32>().unwrap(), c["fill"].as_str()) {
            (r, fill) if r == DOT_RADIUS && fill != "none" => true,
            (r, "none") if r == RING_RADIUS => false,
            other => panic!("a circle that is no run mark: {other:?}"),
        };
        let paint = if reached { &c["fill"] } else { &c["stroke"] };
        if x >= plot_width {
            assert_eq!(paint, "#5A5A5A", "legend samples are grey");
            legend_samples += 1;
            continue;
        }
        runs.push((x, y, paint.clone(), reached));
    }
    assert_eq!(
        legend_samples, 2,
        "one legend sample of the dot and of the ring"
    );
    // What the hand-made study holds: per (method, task), runs reached and never reached.
    let expected = |m: usize, t: usize| -> (usize, usize) {
        let mut counts = (0, 0);
        for seed in SEEDS {
            if let Unit::Curve(curve) = unit(m, t, seed) {
                match first_target(&curve, tasks()[t].1) {
                    Some(_) => counts.0 += 1,
                    None => counts.1 += 1,
                }
            }
        }
        counts
    };
    let finished: usize = (0..methods().len())
        .flat_map(|m| (0..tasks().len()).map(move |t| (m, t)))
        .map(|(m, t)| expected(m, t).0 + expected(m, t).1)
        .sum();
    let never_total: usize = (0..methods().len())
        .flat_map(|m| (0..tasks().len()).map(move |t| (m, t)))
        .map(|(m, t)| expected(m, t).1)
        .sum();
    // 24 units less the failed PPO door 102 and the missing RS door 103.
    assert_eq!(finished, 22);
    assert!(never_total >= 2, "the study has never-reached runs");
    assert_eq!(runs.len(), finished, "one mark per finished run: {runs:?}");
    assert_eq!(runs.iter().filter(|r| !r.3).count(), never_total);
    // Tasks are groups from left to right: the leftmost marks are the reach runs.
    runs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut start = 0;
    for t in 0..tasks().len() {
        let n: usize = (0..methods().len())
            .map(|m| expected(m, t).0 + expected(m, t).1)
            .sum();
        let group = &runs[start..start + n];
        if let Some(next) = runs.get(start + n) {
            assert!(group.last().unwrap().0 < next.0, "groups overlap");
        }
        for m in 0..methods().len() {
            let mine: Vec<_> = group.iter().filter(|r| r.2 == colour(m)).collect();
            let got = (
                mine.iter().filter(|r| r.3).count(),
                mine.iter().filter(|r| !r.3).count(),
            );
            assert_eq!(
                got,
                expected(m, t),
                "{} on {}",
                methods()[m].0,
                tasks()[t].0
            );
            // Methods side by side: one method's marks lie between the others'.
            let xs: Vec<f64> = mine.iter().map(|r| r.0).collect();
            let others_inside = group
                .iter()
                .filter(|r| r.2 != colour(m))
                .any(|r| xs.first().is_some_and(|lo| *lo < r.0) && xs.last() > Some(&r.0));
            assert!(!others_inside, "{} on {}", methods()[m].0, tasks()[t].0);
        }
        start += n;
    }
    // Each slot's budget: one grey level across it, at the env steps its runs ran (y is env
    // steps on a log axis, no longer ÷ the cap: PPO's one worker ran 3,000 steps in its 6
    // epochs, the 4-worker GA and RS 12,000). Every never-reached run on its slot's level,
    // every reached one on or under it (pixel rows grow downwards).
    let levels: Vec<(i64, i64, i64)> = elements(&svg, "polyline")
        .iter()
        .filter(|p| p["stroke"] == "#5A5A5A" && p["stroke-width"] == "1")
        .map(|p| {
            let v = vertices(&p["points"]);
            assert_eq!(v.len(), 2);
            assert_eq!(v[0].1, v[1].1, "a budget level is horizontal");
            (v[0].0, v[1].0, v[0].1)
        })
        .collect();
    assert_eq!(
        levels.len(),
        methods().len() * tasks().len(),
        "one budget level per slot"
    );
    let level_of = |x: f64| -> f64 {
        let l = levels.iter().find(|l| l.0 as f64 <= x && x <= l.1 as f64);
        l.unwrap_or_else(|| panic!("no level over {x}")).2 as f64
    };
    for (x, y, c, reached) in &runs {
        if *reached {
            assert!(
                *y >= level_of(*x),
                "a reached run above its budget: {x} {y} {c}"
            );
        } else {
            assert_eq!(
                *y,
                level_of(*x),
                "a never-reached run off its budget: {x} {c}"
            );
        }
    }
    assert!(runs.iter().any(|r| r.3 && r.1 > level_of(r.0)));
    let ppo_budget = levels.iter().map(|l| l.2).max().unwrap();
    let ga_budget = levels.iter().map(|l| l.2).min().unwrap();
    assert!(
        ppo_budget > ga_budget,
        "PPO's 3,000 steps below the GA's 12,000"
    );
    // One IQM mark and one interval per (method, task) with a finished run: a diamond, or a
    // triangle at the budget where the IQM is ∞ (PPO door's: one of three never reached).
    let estimates: Vec<(f64, f64, String, usize)> = elements(&svg, "polygon")
        .iter()
        .map(|p| {
            let v = vertices(&p["points"]);
            assert!(v.len() == 4 || v.len() == 3, "{p:?}");
            let n = v.len() as f64;
            let x = v.iter().map(|p| p.0).sum::<i64>() as f64 / n;
            let y = v.iter().map(|p| p.1).sum::<i64>() as f64 / n;
            (x, y, p["fill"].clone(), v.len())
        })
        .filter(|d| d.0 < plot_width)
        .collect();
    assert_eq!(estimates.len(), methods().len() * tasks().len());
    let whiskers = elements(&svg, "polyline")
        .into_iter()
        .filter(|p| p["stroke-width"] == WHISKER_WIDTH.to_string())
        .filter(|p| vertices(&p["points"])[0].0 < plot_width as i64)
        .count();
    assert_eq!(whiskers, estimates.len());
    let mut ppo: Vec<_> = estimates.iter().filter(|d| d.2 == colour(2)).collect();
    ppo.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert_eq!(ppo.len(), 2);
    assert_eq!(ppo[0].3, 4, "PPO reach's IQM is finite: a diamond");
    assert!(ppo[0].1 > level_of(ppo[0].0), "under its budget");
    assert_eq!(ppo[1].3, 3, "PPO door's IQM is ∞: a triangle");
    assert_eq!(
        ppo[1].1,
        level_of(ppo[1].0),
        "PPO door's ∞ IQM at its budget"
    );
    assert_eq!(estimates.iter().filter(|d| d.3 == 3).count(), 1);
    assert!(md.contains("IQM ∞ here: PPO on door"), "{md}");
    for (name, _, _) in methods() {
        assert!(svg.contains(name), "the legend lacks {name}");
    }
}

/// How interval `[a_lo, a_hi]` lies against `[b_lo, b_hi]`, from the CSV's ends.
fn csv_verdict(a: &BTreeMap<String, String>, b: &BTreeMap<String, String>) -> Verdict {
    let (a_lo, a_hi) = (num(a, "iqm_lo").unwrap(), num(a, "iqm_hi").unwrap());
    let (b_lo, b_hi) = (num(b, "iqm_lo").unwrap(), num(b, "iqm_hi").unwrap());
    if a_hi < b_lo {
        Verdict::Below
    } else if b_hi < a_lo {
        Verdict::Above
    } else {
        Verdict::Overlap
    }
}

#[test]
fn what_this_run_found_follows_from_the_curves() {
    let fx = write_study();
    write_report(&fx.dir).unwrap();
    let out = report_dir(&fx.dir);
    let study = Study::load(&fx.dir).unwrap();
    let found = findings(&study, &study.tables());
    let rows = read_csv(&out.join("measure-epochs.csv"));
    let row = |task: &str, method: &str| {
        rows.iter()
            .find(|r| r["task"] == task && r["method"] == method)
            .unwrap()
            .clone()
    };
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert_eq!(found.tasks.len(), tasks().len());
    for (t, (task, _)) in tasks().into_iter().enumerate() {
        let f = &found.tasks[t];
        assert_eq!(f.task, task);
        // The test's own IQM of epochs (never = ∞) and counts, per method.
        let reference: Vec<(f64, usize, usize, usize, usize)> = (0..methods().len())
            .map(|m| {
                let results: Vec<_> = SEEDS.iter().map(|s| expected(m, t, *s)).collect();
                let finished: Vec<f64> = results
                    .iter()
                    .filter_map(|r| r.as_ref().ok())
                    .map(|r| r.map_or(f64::INFINITY, |v| v[3]))
                    .collect();
                let count = |what: &str| results.iter().filter(|r| r.err() == Some(what)).count();
                (
                    reference_iqm(&finished),
                    finished.iter().filter(|v| v.is_finite()).count(),
                    finished.len(),
                    count("failed"),
                    count("missing"),
                )
            })
            .collect();
        for (got, ((name, _, _), want)) in
            f.methods.iter().zip(methods().into_iter().zip(&reference))
        {
            assert_eq!(got.method, name);
            assert_eq!(
                (got.reached, got.finished, got.failed, got.missing),
                (want.1, want.2, want.3, want.4),
                "{task} {name}"
            );
        }
        // The fastest: the argmin of the reference IQMs (every method at the minimum a tie).
        let min = reference.iter().map(|r| r.0).fold(f64::INFINITY, f64::min);
        assert!(min.is_finite(), "{task}");
        let argmin: Vec<String> = methods()
            .iter()
            .zip(&reference)
            .filter(|(_, r)| r.0 == min)
            .map(|((name, _, _), _)| name.to_string())
            .collect();
        assert_eq!(f.fastest, Fastest::Methods(argmin.clone()), "{task}");
        // Each fastest against each other method: the verdict of the CSV's interval ends.
        let others = methods().len() - argmin.len();
        assert_eq!(f.against.len(), argmin.len() * others, "{task}");
        for c in &f.against {
            assert!(argmin.contains(&c.method) && !argmin.contains(&c.other));
            assert_eq!(
                c.verdict,
                csv_verdict(&row(task, &c.method), &row(task, &c.other)),
                "{task}: {} against {}",
                c.method,
                c.other
            );
        }
        // The tuned method against its control, the same way.
        let control = f.control.as_ref().expect("GA and RS both ran");
        assert_eq!((control.method.as_str(), control.other.as_str()), (GA, RS));
        assert_eq!(control.verdict, csv_verdict(&row(task, GA), &row(task, RS)));
        assert_close(
            control.ratio(),
            Some(reference[0].0 / reference[1].0),
            "ratio",
        );
        assert_close(
            control.difference(),
            Some(reference[1].0 - reference[0].0),
            "difference",
        );
        // At most a few sentences, every one in report.md.
        assert!(f.sentences.len() <= 4, "{:?}", f.sentences);
        for s in &f.sentences {
            assert!(md.contains(s.as_str()), "report.md lacks {s:?}");
        }
    }
    // What the sentences say, with the test's numbers: reach a three-way tie at 3.5 epochs
    // (4 3 2 4, 3 4 4 3, 3 4 ∞ 3 → IQMs 3.5), door GA+DDPG+HER's 5.5 (5 5 6 6) the lowest.
    let reach = &found.tasks[0].sentences;
    assert_eq!(
        reach[0],
        format!(
            "On reach, {GA}, {RS} and {PPO} tie for the fewest epochs to the target: IQM {} \
             epochs each.",
            sig3(3.5)
        )
    );
    assert_eq!(
        reach[1],
        format!("{GA} and {RS} reached it in 4 of 4 runs; {PPO} reached it in 3 of 4 runs.")
    );
    let door = &found.tasks[1].sentences;
    let ga_door = row("door", GA);
    assert_eq!(
        door[0],
        format!(
            "On door, {GA} reached the target in the fewest epochs: IQM 5.50 epochs [95 % CI \
             {}, {}].",
            sig3(num(&ga_door, "iqm_lo").unwrap()),
            sig3(num(&ga_door, "iqm_hi").unwrap())
        )
    );
    assert!(door[1].starts_with(&format!("Against {PPO} ")), "{door:?}");
    assert_eq!(
        door[2],
        format!(
            "{GA} reached it in 4 of 4 runs; {RS} (1 missing) reached it in 3 of 3 runs; \
             {PPO} (1 failed) reached it in 2 of 3 runs."
        )
    );
    assert!(door[3].starts_with(&format!(
        "{GA} against its equal-budget control {RS}: IQM 5.50 epochs"
    )));
    assert!(door[3].contains(&format!(
        "a ratio of {} (0.500 epochs fewer)",
        sig3(5.5 / 6.0)
    )));
    // Over all tasks: the lowest of the test's pooled IQMs of epochs ÷ cap, against the
    // runner-up by aggregate.csv's interval ends.
    let agg = read_csv(&out.join("aggregate.csv"));
    let pooled: Vec<(String, f64)> = methods()
        .iter()
        .enumerate()
        .map(|(m, (name, _, _))| {
            let v: Vec<f64> = (0..tasks().len())
                .flat_map(|t| SEEDS.iter().map(move |s| expected(m, t, *s)))
                .filter_map(Result::ok)
                .map(|r| r.map_or(f64::INFINITY, |v| v[3] / f64::from(MAX_EPOCHS)))
                .collect();
            (name.to_string(), reference_iqm(&v))
        })
        .collect();
    let mut by_iqm = pooled.clone();
    by_iqm.sort_by(|a, b| a.1.total_cmp(&b.1));
    assert!(by_iqm[0].1 < by_iqm[1].1, "{by_iqm:?}");
    let overall = found.overall.as_ref().unwrap();
    assert_eq!(overall.lowest, vec![by_iqm[0].0.clone()]);
    let runner = overall.runner_up.as_ref().unwrap();
    assert_eq!(runner.other, by_iqm[1].0);
    let agg_row = |name: &str| agg.iter().find(|r| r["method"] == name).unwrap().clone();
    assert_eq!(
        runner.verdict,
        csv_verdict(&agg_row(&runner.method), &agg_row(&runner.other))
    );
    assert!(md.contains(&overall.sentence));
    // The section comes right after the title, before "How to read this".
    let mut lines = md.lines().filter(|l| !l.trim().is_empty());
    assert_eq!(lines.next(), Some("# tiny study — report"));
    assert_eq!(lines.next(), Some("## What this run found"));
    let section = md.find("## What this run found").unwrap();
    let how = md.find("## How to read this").unwrap();
    for s in found.sentences() {
        let at = md.find(s.as_str()).unwrap();
        assert!(section < at && at < how, "{s:?} is outside the section");
    }
}

#[test]
fn bad_directories_are_typed_errors() {
    let tmp = tempfile::tempdir().unwrap();
    assert!(matches!(
        write_report(tmp.path()),
        Err(ReportError::NoManifest(_))
    ));
    let fx = write_study();
    let run = final_dir(&fx.dir, GA, "door", 101).join(RunRecord::FILE);
    std::fs::write(&run, "{ not json").unwrap();
    match write_report(&fx.dir) {
        Err(ReportError::Parse { path, .. }) => assert_eq!(path, run),
        other => panic!("{other:?}"),
    }
    // A manifest of a schema this gadrl does not know is refused, naming it.
    let manifest = fx.dir.join(StudyManifest::FILE);
    let mut m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&manifest).unwrap()).unwrap();
    m["schema"] = serde_json::json!(99);
    std::fs::write(&manifest, serde_json::to_string(&m).unwrap()).unwrap();
    match write_report(&fx.dir) {
        Err(ReportError::Parse { path, message }) => {
            assert_eq!(path, manifest);
            assert!(message.contains("schema 99"), "{message}");
        }
        other => panic!("{other:?}"),
    }
    std::fs::write(fx.dir.join(StudyManifest::FILE), "[]").unwrap();
    assert!(matches!(
        write_report(&fx.dir),
        Err(ReportError::Parse { .. })
    ));
}

/// A finished run as the paper counted it, computed here without the library: whether the
/// paper's success signal (the test for DDPG+HER, the last 100 training episodes for the
/// SB3 baselines) met the rule, and episodes, seconds, steps, epochs in the paper's units at
/// the target or, never reached, at the cap.
fn paper_expected(m: usize, t: usize, seed: u64) -> Option<(bool, [f64; 4])> {
    let Unit::Curve(curve) = unit(m, t, seed) else {
        return None;
    };
    let (method, agent, workers) = methods()[m];
    let recs = records(&curve, workers, seed);
    let signal: Vec<f64> = if agent == "ppo" {
        curve.iter().map(|s| train_success(*s)).collect()
    } else {
        curve.clone()
    };
    let target = first_target(&signal, tasks()[t].1);
    let r = &recs[target.unwrap_or(recs.len()) - 1];
    let steps = r.env_steps as f64;
    let values = if agent == "ppo" {
        // SB3 1.4: after rollout k (2,048 steps) it logs the k − 1 trainings before it, at
        // the rollout's end (2,048 × k steps).
        let rollouts = (steps / 2048.0).ceil();
        let logged = rollouts - 1.0;
        [10.0 * logged, r.wall_s, 2048.0 * rollouts, logged]
    } else {
        let n = workers as f64;
        // Epochs are counts from 1 on every task (the paper's 0-based door column is
        // converted on its side).
        let _ = method;
        [
            r.episodes as f64 / n,
            r.wall_s,
            steps / n,
            f64::from(r.epoch),
        ]
    };
    Some((target.is_some(), values))
}

#[test]
fn per_worker_capped_and_paper_unit_columns_equal_a_hand_computation() {
    let fx = write_study();
    write_report(&fx.dir).unwrap();
    let out = report_dir(&fx.dir);
    let mut two_sample_rows = 0;
    for (k, measure) in ["episodes", "wall_s", "env_steps", "epochs"]
        .into_iter()
        .enumerate()
    {
        // Our table: the paper's statistic in our units (never = the run's value at its
        // cap, its last epoch), and per worker for the counts.
        for row in read_csv(&out.join(format!("measure-{measure}.csv"))) {
            let t = tasks().iter().position(|x| x.0 == row["task"]).unwrap();
            let m = methods().iter().position(|x| x.0 == row["method"]).unwrap();
            let workers = methods()[m].2 as f64;
            let what = format!("{measure} {} {}", row["task"], row["method"]);
            let capped: Vec<f64> = SEEDS
                .iter()
                .filter_map(|&seed| match unit(m, t, seed) {
                    Unit::Curve(curve) => {
                        let recs = records(&curve, methods()[m].2, seed);
                        let e = first_target(&curve, tasks()[t].1).unwrap_or(recs.len());
                        let r = &recs[e - 1];
                        Some([r.episodes as f64, r.wall_s, r.env_steps as f64, e as f64][k])
                    }
                    _ => None,
                })
                .collect();
            let (mean, _) = mean_std(&capped);
            assert_close(num(&row, "capped_mean"), mean, &format!("{what} capped"));
            let (lo, hi) = (
                num(&row, "capped_lo").unwrap(),
                num(&row, "capped_hi").unwrap(),
            );
            assert!(lo <= mean.unwrap() && mean.unwrap() <= hi, "{what}");
            assert_eq!(num(&row, "workers"), Some(workers));
            if measure == "episodes" || measure == "env_steps" {
                assert_close(
                    num(&row, "per_worker_capped_mean"),
                    mean.map(|v| v / workers),
                    &format!("{what} per worker"),
                );
                assert_close(
                    num(&row, "per_worker_mean"),
                    num(&row, "mean").map(|v| v / workers),
                    &format!("{what} per worker mean"),
                );
            } else {
                assert_eq!(num(&row, "per_worker_mean"), None, "{what}");
            }
        }
        if measure == "wall_s" {
            continue;
        }
        // The paper's units and statistic, and the paper's number beside them.
        let rows = read_csv(&out.join(format!("paper-{measure}.csv")));
        assert_eq!(rows.len(), tasks().len() * methods().len());
        for row in &rows {
            let t = tasks().iter().position(|x| x.0 == row["task"]).unwrap();
            let m = methods().iter().position(|x| x.0 == row["method"]).unwrap();
            let what = format!("paper {measure} {} {}", row["task"], row["method"]);
            let runs: Vec<(bool, [f64; 4])> = SEEDS
                .iter()
                .filter_map(|&s| paper_expected(m, t, s))
                .collect();
            let values: Vec<f64> = runs.iter().map(|r| r.1[k]).collect();
            assert_eq!(num(row, "runs"), Some(runs.len() as f64), "{what}");
            let reached = runs.iter().filter(|r| r.0).count();

            assert_eq!(num(row, "reached"), Some(reached as f64), "{what}");
            let (mean, _) = mean_std(&values);
            assert_close(num(row, "mean"), mean, &what);
            let paper = num(row, "paper");
            let printed = num(row, "paper_printed");
            // What the paper's cell is, by hand from the data file: PPO's door is a cap on
            // all 10 runs (and its steps cell is doubted too); PPO's FetchReach has one run
            // at the cap, and its steps are doubted with a consistent value.
            let (want_cell, want_paper, want_printed) =
                match (row["method"].as_str(), row["task"].as_str()) {
                    (GA, "reach") => ("result", [60.0, 0.0, 3_000.0, 3.0][k], None),
                    // Set beside the paper's DDPG+HER by its `paper_row`; the door's epochs
                    // as a count (the printed 47 is a 0-based index).
                    (RS, "door") => (
                        "result",
                        [960.0, 0.0, 48_000.0, 48.0][k],
                        (k == 3).then_some(47.0),
                    ),
                    (PPO, "reach") if k == 2 => ("inconsistent", 352_460.8, Some(324_961.0)),
                    // One of the paper's 10 PPO FetchReach runs sat at its cap.
                    (PPO, "reach") => ("partly_capped", [1_711.0, 0.0, 0.0, 171.1][k], None),
                    (PPO, "door") if k == 2 => ("inconsistent", 301_056.0, None),
                    // PPO's epochs as SB3 logged them, as the paper printed them.
                    (PPO, "door") => ("cap", [1_500.0, 0.0, 0.0, 150.0][k], None),
                    (GA, "door") => (
                        "result",
                        [180.0, 0.0, 9_000.0, 9.0][k],
                        (k == 3).then_some(8.0),
                    ),
                    (RS, "reach") => ("result", [100.0, 0.0, 5_000.0, 5.0][k], None),
                    other => panic!("unexpected row {other:?}"),
                };
            assert_eq!(row["paper_cell"], want_cell, "{what}");
            assert_eq!(paper, Some(want_paper), "{what}");
            assert_eq!(printed, want_printed, "{what}");
            let p = paper.unwrap();
            let compared = reached > 0
                && (want_cell == "result"
                    || want_cell == "partly_capped"
                    || (want_cell == "inconsistent" && printed.is_some()));
            let (lo, hi) = (num(row, "lo").unwrap(), num(row, "hi").unwrap());
            if compared {
                assert_close(
                    num(row, "ratio"),
                    mean.map(|v| v / p),
                    &format!("{what} ratio"),
                );
                assert_eq!(row["inside"], (lo <= p && p <= hi).to_string(), "{what}");
            } else {
                // A cap, a doubted cell without a consistent value, or ours never reached:
                // no ratio, no verdict, and the reading says why.
                assert_eq!(row["ratio"], "", "{what}");
                assert_eq!(row["inside"], "", "{what}");
                assert!(
                    row["reading"].starts_with("not compared"),
                    "{what}: {row:?}"
                );
            }
            if want_cell == "cap" {
                let words = if reached == 0 {
                    "cap against cap"
                } else {
                    "none of the paper's 10 runs did"
                };
                assert!(row["reading"].contains(words), "{what}: {}", row["reading"]);
            }
            if want_cell == "inconsistent" && printed.is_some() {
                assert!(row["reading"].contains("consistent value"), "{what}");
            }
            if (row["method"].as_str(), row["task"].as_str(), measure) == (GA, "reach", "epochs") {
                // Ours 4, 3, 2, 4 epochs: the paper's 3 lies inside the interval …
                assert_eq!(row["inside"], "true", "{what}");
            }
            if (row["method"].as_str(), row["task"].as_str(), measure) == (RS, "door", "epochs") {
                // … and its DDPG+HER door's 48 (as a count) far outside ours (6, 6, 6).
                assert_eq!(row["inside"], "false", "{what}");
                assert_eq!(num(row, "mean"), Some(6.0), "{what}");
                assert_close(num(row, "ratio"), Some(6.0 / 48.0), "door epochs as counts");
            }
            // Ours against the paper's 10 runs as two samples (the authors' per-run values,
            // written out here): P(ours < theirs) with ties half, and the ratio of means.
            // PPO FetchReach's runs vary (episodes, epochs); its corrected steps cell gets no
            // sample (the runs hold the error); every other paper cell here is 10 equal runs.
            let theirs: Option<Vec<f64>> = match (row["method"].as_str(), row["task"].as_str()) {
                (PPO, "reach") if k == 2 => None,
                (PPO, "reach") => {
                    let episodes = [
                        1660.0, 2900.0, 1480.0, 1370.0, 1530.0, 1710.0, 1250.0, 1740.0, 1630.0,
                        1840.0,
                    ];
                    let epochs = [
                        167.0, 290.0, 148.0, 137.0, 152.0, 171.0, 125.0, 174.0, 163.0, 184.0,
                    ];
                    Some(if k == 0 { episodes } else { epochs }.to_vec())
                }
                _ => Some(vec![p; 10]),
            };
            let sample_keys = ["ratio_of_means", "ratio_of_means_lo", "ratio_of_means_hi"];
            let p_keys = ["p_ours_fewer", "p_ours_fewer_lo", "p_ours_fewer_hi"];
            match theirs.filter(|_| compared) {
                Some(theirs) => {
                    two_sample_rows += 1;
                    let wins: f64 = values
                        .iter()
                        .flat_map(|a| theirs.iter().map(move |b| (a, b)))
                        .map(|(a, b)| {
                            if a < b {
                                1.0
                            } else if a == b {
                                0.5
                            } else {
                                0.0
                            }
                        })
                        .sum();
                    let p_fewer = wins / (values.len() * theirs.len()) as f64;
                    assert_close(num(row, p_keys[0]), Some(p_fewer), &format!("{what} P"));
                    let (theirs_mean, _) = mean_std(&theirs);
                    let ratio = mean.zip(theirs_mean).map(|(o, t)| o / t);
                    assert_close(
                        num(row, sample_keys[0]),
                        ratio,
                        &format!("{what} ratio of means"),
                    );
                    for keys in [sample_keys, p_keys] {
                        let [e, lo, hi] = keys.map(|key| num(row, key).unwrap());
                        assert!(lo <= e && e <= hi, "{what}: {keys:?}");
                    }
                }
                None => {
                    for key in sample_keys.iter().chain(&p_keys) {
                        assert_eq!(row[*key], "", "{what}: {key}");
                    }
                }
            }
            let success_on = if m == 2 {
                "training (last 100)"
            } else {
                "test"
            };
            assert_eq!(row["success_on"], success_on, "{what}");
        }
    }
    // Every compared row of the three measures but PPO FetchReach's steps (a corrected
    // cell) has the two-sample comparison: 5 of episodes, 4 of steps, 5 of epochs.
    assert_eq!(two_sample_rows, 14);
    // Running time only as ratios: each method ÷ the one set beside DDPG+HER (RS here).
    let rows = read_csv(&out.join("paper-time-ratio.csv"));
    let ours_time = |m: usize, t: usize| {
        let v: Vec<f64> = SEEDS
            .iter()
            .filter_map(|&s| paper_expected(m, t, s))
            .map(|r| r.1[1])
            .collect();
        mean_std(&v).0.unwrap()
    };
    let ga_reach = rows
        .iter()
        .find(|r| r["method"] == GA && r["task"] == "reach")
        .unwrap();
    assert_eq!(ga_reach["reference"], RS);
    assert_close(
        num(ga_reach, "ours"),
        Some(ours_time(0, 0) / ours_time(1, 0)),
        "time ratio ours",
    );
    assert_close(
        num(ga_reach, "paper"),
        Some(28.028 / 47.223),
        "time ratio paper",
    );
    // PPO's door: not all of our runs reached (seed 101 stays at 0.6), and every one of the
    // paper's sat at its cap: a time of runs that never reached is no time to the target.
    let ppo_door = rows
        .iter()
        .find(|r| r["method"] == PPO && r["task"] == "door")
        .unwrap();
    assert_eq!(ppo_door["ours"], "", "{ppo_door:?}");
    assert_eq!(ppo_door["paper"], "", "{ppo_door:?}");
    assert!(
        ppo_door["note"].contains("not every run")
            && ppo_door["note"].contains("PPO ran to its cap"),
        "{ppo_door:?}"
    );
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("## Against the paper"), "{md}");
    assert!(md.contains("last 100 training episodes"));
    // The first screen: setup, the claims, then the paper's Table 8 beside ours (the epochs
    // table, once), before how to read the rest.
    let at = |heading: &str| {
        md.find(heading)
            .unwrap_or_else(|| panic!("report.md lacks {heading}"))
    };
    let table_8 = at("## The paper's Table 8 beside ours");
    assert!(at("## Setup against the paper") < at("## The paper's claims"));
    assert!(at("## The paper's claims") < table_8);
    assert!(table_8 < at("## How to read"));
    let epochs_table = &md[table_8..at("## How to read")];
    assert!(
        epochs_table.contains("| reach | GA+DDPG+HER | GA+DDPG+HER |"),
        "{epochs_table}"
    );
    assert_eq!(
        md.matches("CSV: [`paper-epochs.csv`](paper-epochs.csv)")
            .count(),
        1,
        "the epochs table is shown once"
    );
}
