//! "Setup against the paper" on a small study written by hand: a DDPG+HER on 64×64 networks
//! with one worker (the paper: 256×256×256, 4 MPI workers) is marked on both, one on the
//! paper's networks and workers agrees; a PPO run to 1,000,000 env steps is marked against
//! the paper's 301,056 on the door; an A2C with no finished run is read from
//! `experiment.json`; an agent that records no `hidden` reads `—`, not compared.

use std::path::{Path, PathBuf};

use gadrl::report::{setup, write_report, SetupEntry, Study};
use gadrl::study::layout::{
    final_dir, write_json, FinalCap, MethodEntry, StudyManifest, TaskEntry, TuneEntry, STUDY_SCHEMA,
};
use gadrl::study::paper::sehgal2022;
use gadrl_core::{
    EpochRecord, Host, Hyperparams, ProgressCsv, RunConfig, RunOutcome, RunRecord, StopRule,
    TrainerRecord, RUN_SCHEMA,
};
use serde_json::{json, Value};

const MAX_EPOCHS: u32 = 4;
const STOP: StopRule = StopRule::FirstReach { threshold: 0.85 };

/// Name, agent type, workers, the agent config's `hidden` (none: not recorded), tuned.
type Method = (&'static str, &'static str, usize, Option<[u32; 2]>, bool);

const SMALL: Method = ("DDPG+HER", "ddpg_her", 1, Some([64, 64]), false);
const DEEP: &str = "DDPG+HER (deep)";
const TUNED: Method = ("GA+DDPG+HER", "ddpg_her", 1, None, true);
const PPO: Method = ("PPO", "ppo", 1, Some([64, 64]), false);
const A2C: &str = "A2C";

struct Fixture {
    _tmp: tempfile::TempDir,
    dir: PathBuf,
}

fn write_run(dir: &Path, agent: Value, workers: usize) {
    std::fs::create_dir_all(dir).unwrap();
    let mut csv = ProgressCsv::create(&dir.join(ProgressCsv::FILE), vec![]).unwrap();
    for e in 1..=MAX_EPOCHS {
        let episodes = u64::from(e) * 10 * workers as u64;
        csv.append(&EpochRecord {
            epoch: e,
            env_steps: episodes * 50,
            episodes,
            gradient_steps: 0,
            wall_s: f64::from(e),
            env_s: 0.0,
            test_success_rate: 0.0,
            test_mean_return: -1.0,
            train_success_rate: Some(0.0),
            diagnostics: vec![],
        })
        .unwrap();
    }
    RunRecord {
        schema: RUN_SCHEMA,
        gadrl_version: "0.1.0".into(),
        git_revision: None,
        seed: 0,
        config: RunConfig {
            task: json!({ "type": "rapier.door_reach" }),
            agent,
            trainer: TrainerRecord {
                max_epochs: MAX_EPOCHS,
                stop: STOP,
                run_to_cap: true,
                n_test_episodes: 10,
                workers,
            },
        },
        hyperparams: Hyperparams::new(),
        task_set: Hyperparams::new(),
        host: Host::current(),
        outcome: RunOutcome {
            epochs_to_target: None,
            epochs_run: MAX_EPOCHS as usize,
            final_success_rate: Some(0.0),
            episodes_to_target: None,
            env_steps_to_target: None,
            wall_s_to_target: None,
            setup_s: 0.0,
            train_wall_s: 4.0,
            train_env_s: 0.0,
            wall_s: 4.0,
        },
        agent_file: None,
    }
    .write(dir)
    .unwrap();
}

fn method_entry(name: &str, agent: &str, workers: usize, tuned: bool) -> MethodEntry {
    MethodEntry {
        name: name.into(),
        agent_type: agent.into(),
        workers,
        defaults: Hyperparams::new(),
        tune: tuned.then(|| TuneEntry {
            optimizer: "ga".into(),
            tune_on: Some("door".into()),
            separately: vec![],
            max_epochs: MAX_EPOCHS,
            reevaluate_top: 0,
            keys: ["polyak", "gamma", "random_eps", "noise_eps"]
                .map(String::from)
                .to_vec(),
        }),
        final_caps: vec![FinalCap {
            max_epochs: MAX_EPOCHS,
            max_env_steps: None,
            steps_per_epoch: None,
        }],
        paper_row: None,
        agent_on: Default::default(),
        tasks: Vec::new(),
    }
}

fn write_study() -> Fixture {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("study");
    std::fs::create_dir_all(&dir).unwrap();
    let mut methods: Vec<MethodEntry> = [SMALL, TUNED, PPO]
        .iter()
        .map(|(name, agent, workers, _, tuned)| method_entry(name, agent, *workers, *tuned))
        .collect();
    // The paper's networks and workers, set beside its DDPG+HER row.
    let mut deep = method_entry(DEEP, "ddpg_her", 4, false);
    deep.paper_row = Some("DDPG+HER".into());
    methods.push(deep);
    // PPO to the paper's largest budget: 1,000,000 env steps = 2,000 epochs of 500.
    methods[2].final_caps[0] = FinalCap {
        max_epochs: 2_000,
        max_env_steps: Some(1_000_000),
        steps_per_epoch: Some(500),
    };
    methods.push(method_entry(A2C, "a2c", 1, false));
    let manifest = StudyManifest {
        schema: STUDY_SCHEMA,
        gadrl_version: "0.1.0".into(),
        name: "setup".into(),
        // The experiment file as recorded: A2C's agent is read from here (no run finished).
        config: json!({
            "experiment": { "n_test_episodes": 10 },
            "method": [
                { "name": A2C, "agent": { "type": "a2c", "hidden": [64, 64] } },
                { "name": "GA+DDPG+HER", "agent": { "type": "ddpg_her" },
                  "tune": { "optimizer": { "type": "ga", "population": 30, "generations": 30 },
                            "space": "paper4" } }
            ]
        }),
        max_epochs: MAX_EPOCHS,
        final_seeds: vec![0],
        tasks: vec![TaskEntry {
            name: "door".into(),
            task_type: "rapier.door_reach".into(),
            stop: STOP,
        }],
        methods,
        sweeps: vec![],
    };
    write_json(&dir.join(StudyManifest::FILE), &manifest).unwrap();
    for (name, agent, workers, hidden, _) in [SMALL, TUNED, PPO] {
        let mut config = json!({ "type": agent });
        if let Some(h) = hidden {
            config["hidden"] = json!(h);
        }
        write_run(&final_dir(&dir, name, "door", 0), config, workers);
    }
    let deep = json!({ "type": "ddpg_her", "hidden": [256, 256, 256] });
    write_run(&final_dir(&dir, DEEP, "door", 0), deep, 4);
    Fixture { _tmp: tmp, dir }
}

fn entry<'a>(entries: &'a [SetupEntry], name: &str, setting: &str) -> &'a SetupEntry {
    entries
        .iter()
        .find(|e| e.name == name && e.setting == setting)
        .unwrap_or_else(|| panic!("no {setting} of {name}"))
}

#[test]
fn deviations_in_networks_and_workers_are_marked() {
    let f = write_study();
    let study = Study::load(&f.dir).unwrap();
    let s = setup(&study, &sehgal2022().unwrap());
    let m = &s.methods;
    let small = entry(m, "DDPG+HER", "networks");
    assert_eq!(small.cell(), "64×64 ≠ paper 256×256×256");
    assert_eq!(small.deviates, Some(true));
    assert_eq!(entry(m, "DDPG+HER", "workers").cell(), "1 ≠ paper 4");
    assert_eq!(entry(m, DEEP, "networks").cell(), "256×256×256 = paper");
    assert_eq!(entry(m, DEEP, "workers").cell(), "4 = paper");
    // An epoch of 10 episodes per worker (40 over 4 workers) against the door's 20.
    assert_eq!(
        entry(m, DEEP, "episodes per epoch per worker").cell(),
        "10 ≠ paper 20"
    );
    assert_eq!(
        entry(m, "DDPG+HER", "test episodes per worker").cell(),
        "10 ≠ paper 20"
    );
    // No `hidden` recorded: not compared.
    let tuned = entry(m, "GA+DDPG+HER", "networks");
    assert_eq!((tuned.ours.as_str(), tuned.deviates), ("—", None));
    // The tune: the GA's shape from experiment.json, its evaluations not recorded yet.
    let tune = entry(m, "GA+DDPG+HER", "tune");
    assert_eq!(tune.ours, "ga (population 30 × 30 generations)");
    assert_eq!(tune.deviates, Some(false));
    let space = entry(m, "GA+DDPG+HER", "space");
    assert_eq!(
        space.cell(),
        "paper4: polyak, gamma, random_eps, noise_eps = paper"
    );
    // The baselines: SB3's 64×64 (A2C from experiment.json), PPO's budget against the cap.
    assert_eq!(entry(m, "PPO", "networks").cell(), "64×64 = paper");
    assert_eq!(entry(m, A2C, "networks").cell(), "64×64 = paper");
    assert_eq!(
        entry(m, "PPO", "budget").cell(),
        "1000000 env steps (2000 epochs) ≠ paper 301056 steps"
    );
    assert_eq!(
        entry(m, "PPO", "test episodes per worker").cell(),
        "none: training success (last 100 episodes) = paper"
    );
    // The task: rapier, not the paper's MuJoCo; the paper's stop rule.
    assert_eq!(
        entry(&s.tasks, "door", "backend").cell(),
        "rapier ≠ paper MuJoCo"
    );
    assert_eq!(
        entry(&s.tasks, "door", "stop rule").cell(),
        "first_reach:0.85 = paper"
    );
}

#[test]
fn report_md_and_setup_csv_carry_the_marks() {
    let f = write_study();
    write_report(&f.dir).unwrap();
    let report = f.dir.join("report");
    let md = std::fs::read_to_string(report.join("report.md")).unwrap();
    let section = md
        .split("## Setup against the paper")
        .nth(1)
        .and_then(|s| s.split("\n## ").next())
        .expect("a setup section");
    let small = section
        .lines()
        .find(|l| l.starts_with("| DDPG+HER | DDPG+HER |"))
        .expect("DDPG+HER's row");
    assert!(
        small.contains("| 64×64 ≠ paper 256×256×256 | 1 ≠ paper 4 |"),
        "{small}"
    );
    let deep = section
        .lines()
        .find(|l| l.starts_with("| DDPG+HER (deep) |"))
        .unwrap();
    assert!(
        deep.contains("| 256×256×256 = paper | 4 = paper |"),
        "{deep}"
    );
    assert!(section.contains("| door | rapier ≠ paper MuJoCo | first_reach:0.85 = paper |"));
    assert!(section.contains("the authors' config.py"));
    let csv = std::fs::read_to_string(report.join("setup.csv")).unwrap();
    assert!(csv.starts_with("scope,name,task,setting,ours,paper,deviates\n"));
    assert!(
        csv.contains("\nmethod,DDPG+HER,,networks,64×64,256×256×256,true\n"),
        "{csv}"
    );
    assert!(csv.contains("\nmethod,DDPG+HER,door,workers,1,4,true\n"));
    assert!(csv.contains("\nmethod,DDPG+HER (deep),door,workers,4,4,false\n"));
    assert!(csv.contains("\nmethod,GA+DDPG+HER,,networks,—,256×256×256,\n"));
    assert!(csv.contains("\ntask,door,,backend,rapier,MuJoCo,true\n"));
}
