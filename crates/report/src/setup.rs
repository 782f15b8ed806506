//! "Setup against the paper": per method of the study its networks, workers, tune, episodes
//! per epoch, test episodes and budget, and per task its physics and stop rule — read from
//! what the study recorded (`experiment.json`, the final runs' `run.json` and
//! `progress.csv`) — beside the paper's (`[setup]` of `data/sehgal2022.toml`), each deviation
//! marked.
//!
//! A method is set beside the paper's row its `paper_row` or name gives (as in "Against the
//! paper"); one that names no row is set beside the row whose agent is its agent type
//! (`setup.methods.*.agent_type`), and a tuned one's tune beside the paper's GA. The agents'
//! settings are read by name from the recorded agent config (`hidden`), so no agent crate is
//! needed; a setting an agent does not record reads `—` and is not compared.

use gadrl_study::layout::MethodEntry;
use gadrl_study::paper::{Backend, Counting, MethodSetup, PaperData, PaperMethod, PaperTask};
use serde_json::Value;

use crate::against_paper::paper_method_of;
use crate::format::{csv_text, markdown_table};
use crate::measures::{PaperUnits, SuccessSignal};
use crate::study::{RunState, Study};
use crate::table_text::TableText;

/// The hidden layers of a method's networks.
pub const NETWORKS: &str = "networks";
/// The parallel workers of one run.
pub const WORKERS: &str = "workers";
/// The optimizer and its evaluations per tune.
pub const TUNE: &str = "tune";
/// The searched keys.
pub const SPACE: &str = "space";
/// Where the tune ran and whose choice each task used.
pub const TUNED_ON: &str = "tuned on";
/// Training episodes of one worker's epoch.
pub const EPOCH: &str = "episodes per epoch per worker";
/// Greedy test episodes per worker and epoch.
pub const TEST: &str = "test episodes per worker";
/// The final runs' cap.
pub const BUDGET: &str = "budget";
/// A task's physics.
pub const BACKEND: &str = "backend";
/// A task's stop rule.
pub const STOP: &str = "stop rule";

/// The method settings, in the table's column order.
pub const METHOD_SETTINGS: [&str; 8] = [
    NETWORKS, WORKERS, TUNE, SPACE, TUNED_ON, EPOCH, TEST, BUDGET,
];

/// The task settings, in the table's column order.
pub const TASK_SETTINGS: [&str; 2] = [BACKEND, STOP];

/// One setting of one method (or task), ours beside the paper's.
#[derive(Debug, Clone, PartialEq)]
pub struct SetupEntry {
    /// The method's name, or the task's for a task setting.
    pub name: String,
    /// The task a method's setting is on, where it is one per task (workers, episodes per
    /// epoch, budget); `None` for a setting of the whole method, and for a task setting.
    pub task: Option<String>,
    /// Which setting ([`METHOD_SETTINGS`], [`TASK_SETTINGS`]).
    pub setting: &'static str,
    /// Ours, as the study recorded it.
    pub ours: String,
    /// The paper's, where it has one for this method and task.
    pub paper: Option<String>,
    /// Whether ours deviates from the paper's (`None`: not compared).
    pub deviates: Option<bool>,
}

/// The study's setup beside the paper's.
#[derive(Debug, Clone, PartialEq)]
pub struct SetupComparison {
    /// Per method (manifest order), its settings in [`METHOD_SETTINGS`] order, per task
    /// where a setting is one per task.
    pub methods: Vec<SetupEntry>,
    /// Per task (manifest order), its [`TASK_SETTINGS`].
    pub tasks: Vec<SetupEntry>,
    /// Per method, the paper's row it is set beside (its label), if any.
    pub rows: Vec<(String, Option<String>)>,
}

fn entry(name: &str, task: Option<&str>, setting: &'static str, ours: String) -> SetupEntry {
    SetupEntry {
        name: name.to_string(),
        task: task.map(str::to_string),
        setting,
        ours,
        paper: None,
        deviates: None,
    }
}

impl SetupEntry {
    /// With the paper's value, and whether ours deviates from it.
    fn against(mut self, paper: Option<String>, deviates: Option<bool>) -> Self {
        self.deviates = paper.as_ref().and(deviates);
        self.paper = paper;
        self
    }

    /// Ours with the mark: `64×64 ≠ paper 256×256×256`, `1 = paper`, or ours alone.
    pub fn cell(&self) -> String {
        match (&self.paper, self.deviates) {
            (Some(p), Some(true)) => format!("{} ≠ paper {p}", self.ours),
            (Some(_), Some(false)) => format!("{} = paper", self.ours),
            (Some(p), None) => format!("{} (paper: {p})", self.ours),
            (None, _) => self.ours.clone(),
        }
    }
}

/// `[64, 64]` as `64×64`.
fn layers(hidden: &[u64]) -> String {
    hidden
        .iter()
        .map(u64::to_string)
        .collect::<Vec<_>>()
        .join("×")
}

/// What one method of ours is set beside: the paper's row it names, else (for its agent's
/// setup) the row whose agent is its agent type.
struct Reference<'a> {
    row: Option<PaperMethod>,
    agent: Option<&'a MethodSetup>,
    agent_row: Option<PaperMethod>,
}

fn reference<'a>(study: &Study, paper: &'a PaperData, m: &MethodEntry) -> Reference<'a> {
    let row = paper_method_of(study, paper, &m.name);
    let agent_row = row.or_else(|| {
        PaperMethod::ALL
            .into_iter()
            .find(|&p| paper.method_setup(p).agent_type == m.agent_type)
    });
    Reference {
        row,
        agent: agent_row.map(|p| paper.method_setup(p)),
        agent_row,
    }
}

/// `experiment.json`'s `[[method]]` section of the method `name`, if recorded.
fn method_config<'a>(study: &'a Study, name: &str) -> Option<&'a Value> {
    study
        .manifest
        .config
        .get("method")?
        .as_array()?
        .iter()
        .find(|m| m.get("name").and_then(Value::as_str) == Some(name))
}

/// The first finished final run of `method` (on `task`, if given).
fn first_finished<'a>(
    study: &'a Study,
    method: &str,
    task: Option<&str>,
) -> Option<(&'a gadrl_core::RunRecord, &'a [gadrl_core::ProgressRow])> {
    study
        .finals
        .iter()
        .filter(|r| r.method == method && task.is_none_or(|t| r.task == t))
        .find_map(|r| match &r.state {
            RunState::Finished { record, rows } => Some((record.as_ref(), rows.as_slice())),
            _ => None,
        })
}

/// The method's agent config as recorded: a final run's (the agent it trained), else the
/// experiment file's.
fn agent_config(study: &Study, name: &str) -> Option<Value> {
    first_finished(study, name, None)
        .map(|(record, _)| record.config.agent.clone())
        .or_else(|| method_config(study, name)?.get("agent").cloned())
}

/// The paper task of our task `name`, if the paper has a column for it.
fn paper_task(study: &Study, paper: &PaperData, name: &str) -> Option<PaperTask> {
    let t = study.manifest.tasks.iter().find(|t| t.name == name)?;
    paper.paper_task_of(&t.task_type)
}

/// The study's setup beside the paper's (pure).
pub fn setup(study: &Study, paper: &PaperData) -> SetupComparison {
    let mut methods = Vec::new();
    let mut rows = Vec::new();
    for (mi, m) in study.manifest.methods.iter().enumerate() {
        let r = reference(study, paper, m);
        rows.push((m.name.clone(), r.row.map(|p| paper.method(p).label.clone())));
        methods.push(networks(study, m, &r));
        methods.extend(workers(study, paper, m, &r));
        methods.push(tune(study, paper, m, &r));
        methods.push(space(study, paper, m, &r));
        methods.push(tuned_on(paper, m, &r));
        methods.extend(epoch_episodes(study, paper, m, &r));
        methods.push(test_episodes(study, m, &r));
        methods.extend(budgets(study, paper, mi, &r));
    }
    let tasks = study
        .manifest
        .tasks
        .iter()
        .flat_map(|t| {
            let pt = paper
                .paper_task_of(&t.task_type)
                .map(|p| paper.task_setup(p));
            let ours = Backend::of_task_type(&t.task_type);
            let backend = entry(&t.name, None, BACKEND, ours.label().into()).against(
                pt.map(|s| s.backend.label().to_string()),
                pt.map(|s| s.backend != ours),
            );
            let stop = entry(&t.name, None, STOP, t.stop.to_string())
                .against(pt.map(|s| s.stop.to_string()), pt.map(|s| s.stop != t.stop));
            [backend, stop]
        })
        .collect();
    SetupComparison {
        methods,
        tasks,
        rows,
    }
}

/// The hidden layers, from the agent config's `hidden`.
fn networks(study: &Study, m: &MethodEntry, r: &Reference) -> SetupEntry {
    let hidden: Option<Vec<u64>> = agent_config(study, &m.name).as_ref().and_then(|a| {
        a.get("hidden")?
            .as_array()?
            .iter()
            .map(Value::as_u64)
            .collect()
    });
    let ours = hidden.as_deref().map_or("—".into(), layers);
    let paper: Option<Vec<u64>> = r
        .agent
        .map(|s| s.hidden.iter().map(|&h| h.into()).collect());
    entry(&m.name, None, NETWORKS, ours).against(
        paper.as_deref().map(layers),
        hidden.zip(paper.as_ref()).map(|(h, p)| &h != p),
    )
}

/// The workers per task (the paper's differ on AuboReach).
fn workers(study: &Study, paper: &PaperData, m: &MethodEntry, r: &Reference) -> Vec<SetupEntry> {
    study
        .manifest
        .tasks
        .iter()
        .map(|t| {
            let theirs = r
                .agent
                .zip(paper_task(study, paper, &t.name))
                .map(|(s, pt)| u64::from(s.workers_on(pt)));
            entry(&m.name, Some(&t.name), WORKERS, m.workers.to_string()).against(
                theirs.map(|w| w.to_string()),
                theirs.map(|w| w != m.workers as u64),
            )
        })
        .collect()
}

/// The paper's tune for a method: the GA for its GA row and for a tuned method of ours
/// without a row; untuned for its other rows.
fn paper_tune(paper: &PaperData, m: &MethodEntry, r: &Reference) -> Option<(String, bool)> {
    let ga = r.row == Some(PaperMethod::GaDdpgHer) || (r.row.is_none() && m.tune.is_some());
    if ga {
        let t = &paper.setup.tune;
        let text = format!(
            "{} (population {} × {} generations), {} evaluations",
            t.optimizer, t.population, t.generations, t.evaluations
        );
        Some((text, true))
    } else {
        r.row.map(|_| ("untuned".to_string(), false))
    }
}

/// The optimizer and the evaluations each of its tunes recorded.
fn tune(study: &Study, paper: &PaperData, m: &MethodEntry, r: &Reference) -> SetupEntry {
    let theirs = paper_tune(paper, m, r);
    let Some(t) = &m.tune else {
        let deviates = theirs.as_ref().map(|(_, tuned)| *tuned);
        return entry(&m.name, None, TUNE, "untuned".into())
            .against(theirs.map(|(text, _)| text), deviates);
    };
    let optimizer = method_config(study, &m.name).and_then(|c| c.pointer("/tune/optimizer"));
    let shape = optimizer
        .and_then(|o| {
            Some((
                o.get("population")?.as_u64()?,
                o.get("generations")?.as_u64()?,
            ))
        })
        .map_or(String::new(), |(p, g)| {
            format!(" (population {p} × {g} generations)")
        });
    // Each tune's evaluations as it recorded them (best.json's count, else its records).
    let mut counts: Vec<u64> = study
        .tunes
        .iter()
        .filter(|d| d.method == m.name && (d.best.is_some() || !d.evaluations.is_empty()))
        .map(|d| {
            d.best
                .as_ref()
                .map_or(d.evaluations.len() as u64, |b| b.cost.evaluations)
        })
        .collect();
    if counts.is_empty() {
        counts.extend(optimizer.and_then(|o| o.get("evaluations")?.as_u64()));
    }
    counts.dedup();
    let n: Vec<String> = counts.iter().map(u64::to_string).collect();
    let ours = match n.is_empty() {
        true => format!("{}{shape}", t.optimizer),
        false => format!("{}{shape}, {} evaluations", t.optimizer, n.join(" / ")),
    };
    let ga = &paper.setup.tune;
    let deviates = theirs.as_ref().map(|(_, tuned)| {
        let evaluations = !counts.is_empty() && counts != [u64::from(ga.evaluations)];
        !tuned || t.optimizer != ga.optimizer || evaluations
    });
    entry(&m.name, None, TUNE, ours).against(theirs.map(|(text, _)| text), deviates)
}

/// The searched keys (with the space's preset name where it has one).
fn space(study: &Study, paper: &PaperData, m: &MethodEntry, r: &Reference) -> SetupEntry {
    let theirs = paper_tune(paper, m, r).filter(|(_, tuned)| *tuned);
    let keys = &paper.setup.tune.keys;
    let paper_text = theirs.map(|_| keys.join(", "));
    let Some(t) = &m.tune else {
        return entry(&m.name, None, SPACE, "—".into());
    };
    let preset = method_config(study, &m.name)
        .and_then(|c| c.pointer("/tune/space")?.as_str().map(|s| format!("{s}: ")))
        .unwrap_or_default();
    let mut ours_sorted = t.keys.clone();
    let mut paper_sorted = keys.clone();
    ours_sorted.sort();
    paper_sorted.sort();
    let deviates = Some(ours_sorted != paper_sorted);
    entry(
        &m.name,
        None,
        SPACE,
        format!("{preset}{}", t.keys.join(", ")),
    )
    .against(paper_text, deviates)
}

/// Where the tune ran and which tasks were tuned apart.
fn tuned_on(paper: &PaperData, m: &MethodEntry, r: &Reference) -> SetupEntry {
    let theirs = paper_tune(paper, m, r)
        .filter(|(_, tuned)| *tuned)
        .map(|_| paper.setup.tune.tuned_on.clone());
    let ours = match &m.tune {
        None => return entry(&m.name, None, TUNED_ON, "—".into()),
        Some(t) => match &t.tune_on {
            None => "each task".to_string(),
            Some(on) if t.separately.is_empty() => on.clone(),
            Some(on) => format!("{on}; separately {}", t.separately.join(", ")),
        },
    };
    entry(&m.name, None, TUNED_ON, ours).against(theirs, None)
}

/// The paper's epoch of a row counted other than in one worker's episodes, in words.
fn sb3_epoch(counting: &Counting, task: PaperTask) -> String {
    match counting {
        Counting::Sb3Ppo { rollout_steps, .. } => format!("SB3's: a {rollout_steps}-step rollout"),
        Counting::Sb3A2c {
            update_steps,
            updates_per_epoch,
        } => format!("SB3's: {updates_per_epoch} updates of {update_steps} steps"),
        Counting::EpochsOfEpisodes { epoch_episodes } => {
            format!("SB3's: a log row of {} episodes", epoch_episodes.get(task))
        }
    }
}

/// One worker's training episodes in the first epoch, per task (from `progress.csv`).
fn epoch_episodes(
    study: &Study,
    paper: &PaperData,
    m: &MethodEntry,
    r: &Reference,
) -> Vec<SetupEntry> {
    let units = PaperUnits::of(&m.agent_type, m.workers);
    let workers = m.workers.max(1) as u64;
    study
        .manifest
        .tasks
        .iter()
        .map(|t| {
            let first = first_finished(study, &m.name, Some(&t.name))
                .and_then(|(_, rows)| rows.first())
                .map(|row| row.episodes / workers);
            let ours = first.map_or("—".into(), |e| e.to_string());
            let counting = r
                .agent_row
                .zip(paper_task(study, paper, &t.name))
                .map(|(p, pt)| (&paper.method(p).counting, pt));
            let (theirs, deviates) = match (counting, units) {
                (
                    Some((Counting::EpochsOfEpisodes { epoch_episodes }, pt)),
                    PaperUnits::PerWorker { .. },
                ) => {
                    let n = *epoch_episodes.get(pt);
                    (Some(format!("{n}")), first.map(|e| e as f64 != n))
                }
                (Some((c, pt)), _) => (Some(sb3_epoch(c, pt)), None),
                (None, _) => (None, None),
            };
            entry(&m.name, Some(&t.name), EPOCH, ours).against(theirs, deviates)
        })
        .collect()
}

/// Greedy test episodes per worker (a run's `run.json`, else the experiment's), or none
/// where the method is judged, as the paper's baselines were, on its training success.
fn test_episodes(study: &Study, m: &MethodEntry, r: &Reference) -> SetupEntry {
    const TRAINING: &str = "none: training success (last 100 episodes)";
    let units = PaperUnits::of(&m.agent_type, m.workers);
    let theirs = r.agent.map(|s| s.test_episodes);
    let paper_text = theirs.map(|t| t.map_or(TRAINING.to_string(), |n| n.to_string()));
    if units.success() == SuccessSignal::TrainLast100 {
        let deviates = theirs.map(|t| t.is_some());
        return entry(&m.name, None, TEST, TRAINING.into()).against(paper_text, deviates);
    }
    let n = first_finished(study, &m.name, None)
        .map(|(record, _)| record.config.trainer.n_test_episodes as u64)
        .or_else(|| {
            study
                .manifest
                .config
                .pointer("/experiment/n_test_episodes")?
                .as_u64()
        });
    let ours = n.map_or("—".into(), |n| n.to_string());
    let deviates = theirs.zip(n).map(|(t, n)| t.map(u64::from) != Some(n));
    entry(&m.name, None, TEST, ours).against(paper_text, deviates)
}

/// The final runs' cap per task beside the paper's row's cap there, where its tables show
/// one: epochs for a method counted in epochs of episodes, steps for SB3's.
fn budgets(study: &Study, paper: &PaperData, mi: usize, r: &Reference) -> Vec<SetupEntry> {
    let m = &study.manifest.methods[mi];
    let units = PaperUnits::of(&m.agent_type, m.workers);
    let per_worker = matches!(units, PaperUnits::PerWorker { .. });
    study
        .manifest
        .tasks
        .iter()
        .enumerate()
        .map(|(ti, t)| {
            let epochs = study.manifest.final_max_epochs(mi, ti);
            let cap = m.final_caps.get(ti);
            let steps = cap.and_then(|c| {
                c.max_env_steps
                    .or_else(|| Some(c.steps_per_epoch? * u64::from(c.max_epochs)))
            });
            let mut ours = match cap.and_then(|c| c.max_env_steps) {
                Some(s) => format!("{s} env steps ({epochs} epochs)"),
                None => format!("{epochs} epochs"),
            };
            if stops_at_target(study) {
                ours.push_str(", each run stopped at the target");
            }
            let theirs = r
                .agent_row
                .zip(paper_task(study, paper, &t.name))
                .and_then(|(p, pt)| *paper.method(p).cap.get(pt));
            let (text, deviates) = match theirs {
                Some(c) if per_worker => (
                    Some(format!("{} epochs", c.epochs)),
                    Some(f64::from(epochs) != c.epochs),
                ),
                Some(c) => (
                    Some(format!("{} steps", c.steps)),
                    steps.map(|s| s as f64 != c.steps),
                ),
                None => (None, None),
            };
            entry(&m.name, Some(&t.name), BUDGET, ours).against(text, deviates)
        })
        .collect()
}

/// Whether the study's final runs stopped at the target (`stop_at_target`) instead of
/// training on to their cap.
fn stops_at_target(study: &Study) -> bool {
    study.manifest.config["experiment"]["stop_at_target"].as_bool() == Some(true)
}

/// The entries of one (name, setting) as one cell: where ours reads the same on every task
/// and the paper's reads the same on every task it has a value for, one value; else
/// `task: value` per task.
fn merged(entries: &[SetupEntry], name: &str, setting: &str) -> String {
    let mine: Vec<&SetupEntry> = entries
        .iter()
        .filter(|e| e.name == name && e.setting == setting)
        .collect();
    let Some(first) = mine.first() else {
        return "—".into();
    };
    if mine.iter().all(|e| e.ours == first.ours) {
        let cells: Vec<String> = mine
            .iter()
            .filter(|e| e.paper.is_some())
            .map(|e| e.cell())
            .collect();
        match cells.first() {
            None => return first.ours.clone(),
            Some(c) if cells.iter().all(|x| x == c) => return c.clone(),
            Some(_) => {}
        }
    }
    mine.iter()
        .map(|e| format!("{}: {}", e.task.as_deref().unwrap_or(""), e.cell()))
        .collect::<Vec<_>>()
        .join("; ")
}

/// The two tables (methods, then tasks) as Markdown, and every entry as `setup.csv`.
pub fn setup_text(s: &SetupComparison) -> TableText {
    let method_rows: Vec<Vec<String>> = s
        .rows
        .iter()
        .map(|(name, row)| {
            let mut cells = vec![name.clone(), row.clone().unwrap_or_else(|| "—".into())];
            cells.extend(METHOD_SETTINGS.iter().map(|k| merged(&s.methods, name, k)));
            cells
        })
        .collect();
    let mut header = vec!["method", "paper's row"];
    header.extend(METHOD_SETTINGS);
    let mut task_names: Vec<&str> = s.tasks.iter().map(|e| e.name.as_str()).collect();
    task_names.dedup();
    let task_rows: Vec<Vec<String>> = task_names
        .iter()
        .map(|name| {
            let mut cells = vec![name.to_string()];
            cells.extend(TASK_SETTINGS.iter().map(|k| merged(&s.tasks, name, k)));
            cells
        })
        .collect();
    let mut task_header = vec!["task"];
    task_header.extend(TASK_SETTINGS);
    let markdown = format!(
        "{}\n{}",
        markdown_table(&header, &method_rows),
        markdown_table(&task_header, &task_rows)
    );
    let csv_rows: Vec<Vec<String>> = s
        .methods
        .iter()
        .map(|e| ("method", e))
        .chain(s.tasks.iter().map(|e| ("task", e)))
        .map(|(scope, e)| {
            vec![
                scope.to_string(),
                e.name.clone(),
                e.task.clone().unwrap_or_default(),
                e.setting.to_string(),
                e.ours.clone(),
                e.paper.clone().unwrap_or_default(),
                e.deviates.map_or(String::new(), |d| d.to_string()),
            ]
        })
        .collect();
    TableText {
        stem: "setup".into(),
        markdown,
        csv: csv_text(
            &[
                "scope", "name", "task", "setting", "ours", "paper", "deviates",
            ],
            &csv_rows,
        ),
    }
}

/// Where the paper's values come from: one line each, from the data file.
pub fn setup_sources(paper: &PaperData) -> Vec<String> {
    let mut out = Vec::new();
    for method in PaperMethod::ALL {
        let s = paper.method_setup(method);
        let label = &paper.method(method).label;
        out.push(format!(
            "{label}: networks {} ({}); workers {} ({}); test episodes {} ({})",
            layers(&s.hidden.iter().map(|&h| h.into()).collect::<Vec<u64>>()),
            s.networks_source,
            s.workers,
            s.workers_source,
            s.test_episodes.map_or("none".into(), |n| n.to_string()),
            s.test_source,
        ));
    }
    let t = &paper.setup.tune;
    out.push(format!(
        "The GA: {} evaluations ({}); keys {} ({}); tuned on: {} ({})",
        t.evaluations,
        t.source,
        t.keys.join(", "),
        t.keys_source,
        t.tuned_on,
        t.tuned_on_source
    ));
    out.push(format!("Physics: {}", paper.setup.backend_source));
    out.push(format!("Stop rules: {}", paper.setup.stop_source));
    for task in PaperTask::ALL {
        if let Some(note) = &paper.task_setup(task).note {
            out.push(format!("{}: {note}", paper.task(task).label));
        }
    }
    out.push(
        "Budgets: the rows' caps as the tables show them (where a run never reached the \
         target), and episodes per epoch the rows' counting (`methods.*` of the data file)"
            .into(),
    );
    out
}
