//! `report.md`: the explanation, the tables and the figures in one Markdown file.

use std::fmt::Write;

use crate::figures::FigureSpec;
use crate::measures::Measure;
use crate::stats::{BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED};
use crate::study::{RunState, Study};
use crate::table_text::TableText;
use gadrl_study::provenance::SessionEvent;

/// The tables `report.md` shows, already rendered.
#[derive(Debug, Clone)]
pub struct RenderedTables {
    /// The four measure tables, in [`Measure::ALL`] order.
    pub measures: Vec<(Measure, TableText)>,
    /// The all-tasks aggregate.
    pub aggregate: TableText,
    /// The probability of improvement between tuned methods (shown with two or more).
    pub improvement: Option<TableText>,
    /// Default against chosen hyperparameters.
    pub hyperparams: TableText,
    /// The chosen candidates.
    pub choice: TableText,
    /// The re-evaluated candidates (shown when there are any).
    pub reevaluations: Option<TableText>,
    /// The tuning cost.
    pub cost: TableText,
    /// Every final run.
    pub runs: TableText,
    /// "Against the paper": episodes, env steps, epochs, then the running-time ratios.
    pub against_paper: Vec<TableText>,
    /// "What this run found", its Markdown (see [`crate::findings()`]), after the first line.
    pub findings: String,
    /// "Setup against the paper": the methods' and the tasks' tables (`setup.csv`).
    pub setup: TableText,
    /// Where the paper's setup values come from, one line each.
    pub setup_sources: Vec<String>,
    /// "The paper's claims": the verdicts (`claims.csv`).
    pub claims: TableText,
    /// The numbered claims with their quotes, and the paper's text against its tables.
    pub claims_notes: String,
}

/// What a measure's table counts, under its heading.
fn unit(measure: Measure) -> &'static str {
    match measure {
        Measure::Episodes => {
            "Training episodes (all workers of an epoch together) up to and including the \
             target epoch; test episodes are not counted."
        }
        Measure::WallS => {
            "Seconds of training and testing up to the end of the target epoch, as the run's \
             `progress.csv` recorded them (setup — building the envs and the agent — \
             excluded); wall time on the machine that ran it, so compare within one study."
        }
        Measure::EnvSteps => "Training env steps up to and including the target epoch.",
        Measure::Epochs => {
            "The target epoch itself, in each agent's own epochs (see the notes on epochs \
             above)."
        }
    }
}

/// "How to read this": where the numbers come from, the env-step budgets, what each column
/// means, and what an epoch is for each method.
fn how_to_read(study: &Study, out: &mut String) {
    let _ = writeln!(out, "## How to read this\n");
    sources(study, out);
    budgets(study, out);
    definitions(study.manifest.max_epochs, out);
    epochs(study, out);
}

/// Where every number comes from: the final runs, their seeds, the cap and the stop rules.
fn sources(study: &Study, out: &mut String) {
    let m = &study.manifest;
    let seeds: Vec<String> = m.final_seeds.iter().map(u64::to_string).collect();
    let tuning = study.tuning_seed_count();
    let _ = writeln!(
        out,
        "Every number below is recomputed from the final runs' `progress.csv` files: for each \
         (method, task) the {} final seeds ({}) ran to the cap of {} epochs, and a run's \
         measures are taken at the **first epoch its task's stop rule held** ({}). The final \
         seeds are disjoint from the {tuning} seeds the tunes trained on (checked; a warning \
         below says otherwise), so the chosen hyperparameters are judged on runs they were \
         not picked on.\n",
        m.final_seeds.len(),
        seeds.join(", "),
        m.max_epochs,
        m.tasks
            .iter()
            .map(|t| format!("{}: `{}`", t.name, t.stop))
            .collect::<Vec<_>>()
            .join("; "),
    );
}

/// The methods run to an env-step budget instead of the study's epochs, if any.
fn budgets(study: &Study, out: &mut String) {
    let m = &study.manifest;
    let budgets: Vec<String> = m
        .methods
        .iter()
        .filter_map(|method| {
            let caps: Vec<String> = method
                .final_caps
                .iter()
                .zip(&m.tasks)
                .filter_map(|(c, t)| {
                    c.max_env_steps.map(|steps| {
                        format!("{steps} env steps = {} epochs on {}", c.max_epochs, t.name)
                    })
                })
                .collect();
            (!caps.is_empty()).then(|| format!("{}: {}", method.name, caps.join(", ")))
        })
        .collect();
    if !budgets.is_empty() {
        let _ = writeln!(
            out,
            "Methods with a budget in env steps ran to it instead of the {} epochs (a run that \
             never reached the target counts at that cap): {}.\n",
            m.max_epochs,
            budgets.join("; ")
        );
    }
}

/// What each column and statistic of the tables means.
fn definitions(max_epochs: u32, out: &mut String) {
    let _ = writeln!(
        out,
        "- **reached / runs**: runs that reached the target out of the runs that finished. \
         A run that never reached it is never dropped: it counts in `runs`, and as +∞ in the \
         IQM. (The paper reported the cap for such runs, which hides them.)\n\
         - **mean ± std**: over the runs that reached the target only (sample standard \
         deviation, divisor n − 1); read it together with `reached / runs`.\n\
         - **mean, never = cap**: the paper's statistic — the mean over *all* finished runs, \
         a run that never reached the target entered at its cap (its value at its last \
         epoch), with a 95 % bootstrap interval; it is bounded by the cap, so it understates \
         how far from the target a method is when many runs never reach it.\n\
         - **per worker**: for a method that runs several emulated workers per epoch, its \
         episodes and env steps ÷ the workers — the paper counted one MPI worker's; the \
         totals (all workers) stand beside them.\n\
         - **IQM**: the interquartile mean over *all* finished runs, never reached = +∞, as \
         rliable computes it (`scipy.stats.trim_mean(x, 0.25)`): the ⌊n/4⌋ smallest and \
         largest values dropped, the mean of the rest. It is finite only while at most ⌊n/4⌋ \
         runs never reached the target; otherwise it reads `not reached (∞)` — censoring \
         shown, not guessed.\n\
         - **95 % CI**: percentile bootstrap of the IQM, {BOOTSTRAP_RESAMPLES} resamples of \
         the runs with replacement (ChaCha8 seeded with {BOOTSTRAP_SEED:#x}, so the report is \
         reproducible), nearest-rank 2.5 % and 97.5 % percentiles; an upper end of ∞ means that \
         resamples in which more than ⌊n/4⌋ runs never reach the target are common.\n\
         - **not finished**: units that failed (`failed: <reason>`, from `failed.json`) or \
         have no result yet (`missing`). They are left out of every statistic.\n\
         - **All tasks**: per method, the IQM over every (task, seed) run of epochs to target \
         ÷ its cap ({} epochs, or the method's env-step budget's), never = ∞, with a *stratified* bootstrap (seeds resampled within \
         each task, then pooled).\n",
        max_epochs
    );
}

/// What one epoch is for each method.
fn epochs(study: &Study, out: &mut String) {
    let m = &study.manifest;
    let _ = writeln!(out, "**Epochs are each agent's own.**\n");
    for method in &m.methods {
        let on_policy = matches!(method.agent_type.as_str(), "ppo" | "a2c");
        let text = if on_policy {
            format!(
                "one epoch is the task's epoch of env steps (its epoch episodes × their \
                 length, as for one DDPG+HER worker), collected and trained in the agent's own \
                 rollouts (`{}`): the same env steps as a DDPG+HER epoch, not the epoch \
                 Stable-Baselines3 logged (see Against the paper)",
                method.agent_type
            )
        } else if method.workers > 1 {
            format!(
                "one epoch is {} emulated workers' epochs together (`{}`; the paper ran \
                 DDPG+HER with {} MPI workers and counted those epochs)",
                method.workers, method.agent_type, method.workers
            )
        } else {
            format!("one epoch is one worker's epoch (`{}`)", method.agent_type)
        };
        let _ = writeln!(out, "- {}: {text}.", method.name);
    }
    out.push('\n');
}

/// "Against the paper": what is compared and how, then its four tables (none: no section).
fn against_paper(out: &mut String, tables: &[TableText]) {
    if tables.is_empty() {
        return;
    }
    let _ = writeln!(out, "## Against the paper\n");
    let _ = writeln!(
        out,
        "Each (task, method) in the paper's units and with the paper's statistic, beside the \
         number Sehgal et al. print in their Tables 5–8 (the data file ships with gadrl: \
         `data/sehgal2022.toml`). Our statistic here is theirs: the mean over all finished runs \
         with a run that never reached the target entered at its cap, with a 95 % percentile \
         bootstrap interval; `paper inside our CI` says whether their number is one our runs \
         make plausible. Where both are results, our runs are also set against the paper's 10 \
         runs as two samples (the authors' per-run values, `data/sehgal2022-runs.toml`, in \
         the same units): `ratio of means` is our mean ÷ theirs, and `P(ours < theirs)` the \
         chance that one of our runs, drawn at random, needs less than one of theirs (ties \
         half), each with a 95 % percentile bootstrap interval that resamples the two samples \
         independently (a ratio whose interval excludes 1, or a P whose interval excludes \
         0.5, separates the two). Units: DDPG+HER's episodes and steps are one worker's (the paper \
         counted one MPI worker's); PPO, A2C and DDPG are counted as Stable-Baselines3 1.4 \
         logged them for the paper (PPO: an epoch is one 2,048-step rollout and its \
         \"episodes\" are its 10 gradient epochs per rollout; A2C: an epoch is 100 updates \
         of 5 steps, \"episodes\" are updates, steps ÷ 5; DDPG: an epoch is 10 episodes), \
         and — as the paper's baselines had no test — they are judged on the success rate of \
         their last 100 training episodes (SB3's `rollout/success_rate`), not on our greedy \
         test. The caps differ from the paper's where our budget does. Only results are \
         divided: a paper cell whose runs all sat at its cap is its budget, a cell the data \
         file doubts is compared only against its consistent value (else not at all), and \
         ours where no run reached is our budget — such rows say in `reading` what the two \
         sides are, with no ratio and no `inside`. Epochs are compared as counts from 1: the \
         paper's door column, a 0-based index, is converted (`printed` beside it). PPO's \
         steps are counted at the end of the rollout that reached the target, as SB3 logs \
         them. Running time is compared only as ratios within one study (each method ÷ \
         DDPG+HER on the same task), since our machine and physics backend are not the \
         paper's, and only between cells whose runs all reached the target.\n"
    );
    let titles = [
        "### Against the paper: episodes to the target",
        "### Against the paper: env steps to the target",
        "### Against the paper: epochs to the target",
        "### Against the paper: running time, as a ratio to DDPG+HER",
    ];
    for (i, (table, title)) in tables.iter().zip(titles).enumerate() {
        if i == TABLE_8 {
            let _ = writeln!(
                out,
                "{title}\n\nAbove, after the paper's claims ([`{}.csv`]({}.csv)).\n",
                table.stem, table.stem
            );
        } else {
            section(out, title, table, "");
        }
    }
}

/// Which of the "Against the paper" tables is the epochs one (the paper's Table 8).
const TABLE_8: usize = 2;

/// The paper's Table 8 (epochs to the target) beside ours, right after the claims: the
/// fitness the GA optimised and the table the paper's text argues from.
fn table_8_section(out: &mut String, tables: &[TableText]) {
    let Some(table) = tables.get(TABLE_8) else {
        return;
    };
    section(
        out,
        "## The paper's Table 8 beside ours: epochs to the target",
        table,
        "The paper's statistic (the mean over runs, a run that never reached the target at its \
         cap) in its units, beside its Table 8; `reading` says where the two are not both \
         results (a cap, a doubted cell, ours never reached), and the ratio of means and \
         P(ours < theirs) compare our runs with the authors' own per-run values. How the \
         units are matched: \"Against the paper\" below, with the episodes, steps and \
         running time.",
    );
}

/// "Setup against the paper": the study's recorded setup beside the paper's, deviations
/// marked, then where the paper's values come from.
fn setup_section(out: &mut String, tables: &RenderedTables) {
    section(
        out,
        "## Setup against the paper",
        &tables.setup,
        "Per method, what the study recorded (`experiment.json`, the final runs' `run.json` \
         and `progress.csv`) beside the paper's setup (`[setup]` of `data/sehgal2022.toml`): \
         `≠ paper X` marks a deviation, `= paper` agreement; a value without either has no \
         counterpart in the paper (a task it has no column for, a setting it does not state). \
         A method is set beside its paper's row (`paper_row`, else its name); one with no row \
         beside the row of its agent type, and a tuned one's tune beside the paper's GA. \
         Values that differ by task read `task: value`. Episodes per epoch are one worker's \
         training episodes in the first epoch; the baselines' epochs are not the ones \
         Stable-Baselines3 logged for the paper (Against the paper converts them). Then per \
         task its physics and its stop rule.",
    );
    let _ = writeln!(out, "Where the paper's values come from:\n");
    for s in &tables.setup_sources {
        let _ = writeln!(out, "- {s}");
    }
    out.push('\n');
}

/// "The paper's claims": each claim's verdict with what it rests on, the rules, then the
/// claims with their quotes and the paper's text against its tables.
fn claims_section(out: &mut String, tables: &RenderedTables) {
    section(
        out,
        "## The paper's claims",
        &tables.claims,
        "Each finding the paper's text states (numbered below, with its words), judged on our \
         final runs of the methods set beside its rows and the tasks set beside its columns, \
         in the paper's units and on its success signal (its baselines on their training \
         success), a run that never reached the target counting as ∞. The rules: \
         **fewer** (X needs less than Y): P(X beats Y), the chance that a run of X drawn at \
         random needs less than one of Y (ties half), with its 95 % bootstrap interval — \
         *supported* if the interval lies above 0.5, *contradicted* if below, *not \
         separated* if it holds 0.5. **At most f ×** (X needs less than f × Y's): the IQMs \
         with their 95 % intervals — *supported* if X's upper end is below f × Y's lower \
         end, *contradicted* if X's lower end is at or above f × Y's upper end, else *not \
         separated*; **on the majority of tasks**: supported if supported on more than half \
         the tasks with a verdict, contradicted if contradicted on at least half. **Never \
         reaches**: *contradicted* if k > 0 of our runs reached the target within the \
         paper's cap (its steps), *supported* if none did and every run had at least that \
         budget. **Not tested** says what is missing: a task for the paper's column, a \
         method for its row, a finished run, or the scale (no run of either method reached \
         the target within our caps, or our budget is below the paper's cap). \
         *The paper's own tables*: whether its Tables 5–8 bear the claim out (a cell whose \
         runs all sat at the cap counted as never reached, epochs as counts, a doubted cell \
         by its consistent value where the data file gives one).",
    );
    let _ = writeln!(out, "{}", tables.claims_notes);
}

/// A table under `heading`, after its `intro` (if any), with a link to its CSV file.
fn section(out: &mut String, heading: &str, table: &TableText, intro: &str) {
    let _ = writeln!(out, "{heading}\n");
    if !intro.is_empty() {
        let _ = writeln!(out, "{intro}\n");
    }
    let _ = writeln!(out, "{}", table.markdown);
    let _ = writeln!(out, "CSV: [`{0}.csv`]({0}.csv)\n", table.stem);
}

/// The figures `figs` under `heading`, each with its caption and a link to its SVG (none:
/// nothing).
fn figures(out: &mut String, heading: &str, figs: &[&FigureSpec]) {
    if figs.is_empty() {
        return;
    }
    let _ = writeln!(out, "### {heading}\n");
    for f in figs {
        let _ = writeln!(
            out,
            "![{0}]({1}.png)\n\n*{0}* ([SVG]({1}.svg))\n",
            f.caption, f.stem
        );
    }
}

/// Which command, code and machine produced the study, from `sessions.jsonl`.
fn provenance(study: &Study, out: &mut String) {
    if study.sessions.is_empty() {
        out.push_str(
            "Produced by: not recorded (no `sessions.jsonl`: the study predates gadrl's record \
             of the command, commit and machine of each `gadrl run`).\n\n",
        );
        return;
    }
    let n = study.sessions.len();
    let wall: f64 = study
        .sessions
        .iter()
        .filter_map(|s| s.end.as_ref())
        .map(|e| e.0)
        .sum();
    let _ = writeln!(
        out,
        "Produced by {n} `gadrl run` session{} ({} of wall time in those that ended):\n",
        if n == 1 { "" } else { "s" },
        format_duration(wall)
    );
    for s in &study.sessions {
        let SessionEvent::Start {
            at_unix,
            command,
            jobs,
            build,
            machine,
            ..
        } = &s.start
        else {
            continue;
        };
        let end = match &s.end {
            Some((wall_s, outcome)) => format!("{outcome} after {}", format_duration(*wall_s)),
            None => "no end recorded (killed, or still running)".into(),
        };
        let _ = writeln!(
            out,
            "- `{}` — {}, on {}, --jobs {jobs}; started at Unix time {at_unix:.0}; {end}.",
            command.join(" "),
            build.describe(),
            machine.describe(),
        );
    }
    out.push('\n');
}

/// `95 s` under two minutes, `12.5 min` under two hours, else `3.2 h`.
fn format_duration(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.0} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.2} h", s / 3600.0)
    }
}

/// The text of `report.md`.
pub fn markdown(
    study: &Study,
    tables: &RenderedTables,
    warnings: &[String],
    figs: &[FigureSpec],
    hyperparams_section: &str,
) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "# {} — report\n", study.manifest.name);
    out.push_str(&tables.findings);
    counts(study, &mut out);
    provenance(study, &mut out);
    setup_section(&mut out, tables);
    claims_section(&mut out, tables);
    table_8_section(&mut out, &tables.against_paper);
    how_to_read(study, &mut out);
    warnings_section(&mut out, warnings);
    results(&mut out, tables);
    against_paper(&mut out, &tables.against_paper);
    figures_section(&mut out, figs);
    hyperparameters(&mut out, tables);
    out.push_str(hyperparams_section);
    section(
        &mut out,
        "## Tuning cost",
        &tables.cost,
        "`run`: evaluations that trained (the rest were cache hits). Epochs saved: per pruned \
         run, the cap minus the epochs it ran (an upper bound: it might have reached the \
         target sooner), plus the epochs a cache hit's source trained. Core-hours: the sum of \
         the evaluations' wall seconds ÷ 3600.",
    );
    section(
        &mut out,
        "## Every final run",
        &tables.runs,
        "The measures of each run at its target epoch, recomputed from its `progress.csv`.",
    );
    out
}

/// The study's size and how many of its final runs finished, failed or are missing, and the
/// gadrl versions that wrote the study and the report.
fn counts(study: &Study, out: &mut String) {
    let m = &study.manifest;
    let (mut finished, mut failed, mut missing) = (0, 0, 0);
    for r in &study.finals {
        match r.state {
            RunState::Finished { .. } => finished += 1,
            RunState::Failed { .. } => failed += 1,
            RunState::Missing => missing += 1,
        }
    }
    let _ = writeln!(
        out,
        "{} tasks × {} methods × {} seeds: {finished} final runs finished, {failed} failed, \
         {missing} missing. Study written by gadrl {}; report by gadrl {}.\n",
        m.tasks.len(),
        m.methods.len(),
        m.final_seeds.len(),
        m.gadrl_version,
        env!("CARGO_PKG_VERSION"),
    );
    // Methods run on some tasks only: their cells elsewhere are not run (no row), which a
    // reader counting rows should know.
    for method in m.methods.iter().filter(|x| !x.tasks.is_empty()) {
        let skipped: Vec<&str> = m
            .tasks
            .iter()
            .filter(|t| !method.runs_on(&t.name))
            .map(|t| t.name.as_str())
            .collect();
        if !skipped.is_empty() {
            let _ = writeln!(
                out,
                "{} runs on {} only: not run on {} (no cells there).\n",
                method.name,
                method.tasks.join(", "),
                skipped.join(", ")
            );
        }
    }
}

/// "Warnings": the inconsistencies found while computing the tables, if any.
fn warnings_section(out: &mut String, warnings: &[String]) {
    if warnings.is_empty() {
        return;
    }
    let _ = writeln!(out, "## Warnings\n");
    for w in warnings {
        let _ = writeln!(out, "- {w}");
    }
    out.push('\n');
}

/// "Results per task": the four measure tables, the all-tasks aggregate and, with two or
/// more tuned methods, their pairwise probability of improvement.
fn results(out: &mut String, tables: &RenderedTables) {
    let _ = writeln!(out, "## Results per task\n");
    for (i, (measure, table)) in tables.measures.iter().enumerate() {
        let heading = format!("### {}. {}", i + 1, measure.title());
        section(out, &heading, table, unit(*measure));
    }
    section(
        out,
        "### All tasks",
        &tables.aggregate,
        "Epochs to target as a fraction of the cap, pooled over tasks (lower is better).",
    );
    if let Some(table) = &tables.improvement {
        section(
            out,
            "### Tuned methods, pairwise: probability of improvement",
            table,
            "P(X > Y): the chance that a final run of X, drawn at random, reaches the target in \
             fewer epochs than one of Y on the same task (never reached = ∞, ties count half), \
             averaged over the tasks both ran (rliable's probability of improvement). 0.5 is no \
             difference; an interval that excludes 0.5 separates them. 95 % stratified \
             bootstrap intervals (runs resampled within each task); P(Y > X) = 1 − P(X > Y).",
        );
    }
}

/// "Figures": each kind of figure under its heading, by its file stem's prefix.
fn figures_section(out: &mut String, figs: &[FigureSpec]) {
    let _ = writeln!(out, "## Figures\n");
    if figs.is_empty() {
        let _ = writeln!(
            out,
            "No figures yet: no final run, tune or sweep has results.\n"
        );
    }
    let kinds = [
        (
            "At a glance: env steps to the target, every run",
            "summary-",
        ),
        (
            "Interval estimates: the IQM and its 95 % interval",
            "intervals-",
        ),
        ("Probability of improvement", "probability-of-improvement"),
        (
            "Performance profiles: runs at the target by env steps",
            "profile-",
        ),
        ("Test success by env steps", "success-"),
        ("Test return by env steps", "return-"),
        ("Tuning progress", "tune-progress-"),
        (
            "GA progress per evaluation (the paper's panels)",
            "ga-progress-",
        ),
        ("Sweeps", "sweep-"),
    ];
    for (heading, prefix) in kinds {
        let picked: Vec<&FigureSpec> = figs.iter().filter(|f| f.stem.starts_with(prefix)).collect();
        figures(out, heading, &picked);
    }
}

/// "Hyperparameters": the searched keys, the chosen candidates and the re-evaluated ones.
fn hyperparameters(out: &mut String, tables: &RenderedTables) {
    let _ = writeln!(out, "## Hyperparameters\n");
    section(
        out,
        "### Searched keys: defaults and chosen values",
        &tables.hyperparams,
        "",
    );
    section(
        out,
        "### The chosen candidates",
        &tables.choice,
        "A tune's best fitness is the best of many noisy measurements and so biased high; \
         the re-evaluated fitness, on fresh seeds, is the honest estimate.",
    );
    if let Some(r) = &tables.reevaluations {
        section(out, "### Re-evaluated candidates", r, "");
    }
}
