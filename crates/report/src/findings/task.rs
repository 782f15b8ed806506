//! One task's finding: which method reached the target in the fewest epochs, how its interval
//! lies against every other method's and against the equal-budget control, and how many runs
//! of each method reached the target.

use super::words::{ci_text, counts_sentence, epochs_text, list, plural, ratio_text, verdict_text};
use super::{
    Comparison, Fastest, MethodRuns, TaskFinding, Verdict, CONTROL_METHOD, DEFAULT_METHOD,
    TUNED_METHOD,
};
use crate::format::sig3;
use crate::study::Study;
use crate::tables::Cell;

/// The finding of `task` from the epochs-to-target `cells` of `study`.
pub(super) fn task_finding(study: &Study, cells: &[Cell], task: &str) -> TaskFinding {
    let methods = method_runs(cells, task);
    let all_first = methods.iter().any(|m| m.finished > 0)
        && cells
            .iter()
            .filter(|c| c.task == task && c.finished > 0)
            .all(|c| c.reached == c.finished && c.mean == Some(1.0));
    let caps: Vec<u32> = methods
        .iter()
        .map(|m| study.cap_of(&m.method, task))
        .collect();
    let fastest = fastest_of(&methods, all_first);
    let mut sentences = vec![lead_sentence(task, &fastest, &methods, &caps)];
    let mut against = Vec::new();
    if let Fastest::Methods(names) = &fastest {
        against = comparisons(&methods, names);
        sentences.extend(against_sentence(&methods, names, &against));
    }
    // The counts, unless every finished run reached the target in epoch 1 (the sentence
    // above says so) or none finished, and no unit failed or is missing.
    let lost = methods.iter().any(|m| m.failed + m.missing > 0);
    let show_counts = match fastest {
        Fastest::FirstEpochTie | Fastest::NoFinishedRun => lost,
        _ => true,
    };
    if show_counts {
        sentences.push(counts_sentence(&methods));
    }
    let control = control_comparison(&methods, &fastest);
    sentences.extend(control.as_ref().map(control_sentence));
    TaskFinding {
        task: task.to_string(),
        methods,
        fastest,
        against,
        control,
        sentences,
    }
}

/// Every method's runs on `task`, from its cell.
fn method_runs(cells: &[Cell], task: &str) -> Vec<MethodRuns> {
    cells
        .iter()
        .filter(|c| c.task == task)
        .map(|c| MethodRuns {
            method: c.method.clone(),
            finished: c.finished,
            reached: c.reached,
            failed: c.failed.len(),
            missing: c.missing.len(),
            iqm: c.iqm,
        })
        .collect()
}

/// Which method was fastest: those whose IQM prints as the lowest finite one, or why none is
/// named (`all_first`: every finished run reached the target in the first epoch).
fn fastest_of(methods: &[MethodRuns], all_first: bool) -> Fastest {
    let finished: usize = methods.iter().map(|m| m.finished).sum();
    let reached: usize = methods.iter().map(|m| m.reached).sum();
    let lowest = methods
        .iter()
        .filter_map(|m| m.iqm.map(|i| i.estimate))
        .filter(|x| x.is_finite())
        .min_by(f64::total_cmp);
    if finished == 0 {
        Fastest::NoFinishedRun
    } else if all_first {
        Fastest::FirstEpochTie
    } else if reached == 0 {
        Fastest::NoneReached
    } else if let Some(low) = lowest {
        let printed = sig3(low);
        Fastest::Methods(
            methods
                .iter()
                .filter(|m| m.iqm.is_some_and(|i| sig3(i.estimate) == printed))
                .map(|m| m.method.clone())
                .collect(),
        )
    } else {
        Fastest::NoFiniteIqm
    }
}

/// The task's first sentence: what `fastest` says.
fn lead_sentence(task: &str, fastest: &Fastest, methods: &[MethodRuns], caps: &[u32]) -> String {
    let finished: usize = methods.iter().map(|m| m.finished).sum();
    match fastest {
        Fastest::NoFinishedRun => format!("On {task}, no run has finished yet."),
        Fastest::FirstEpochTie => format!(
            "On {task}, every method reached the target in the first epoch on every seed \
             ({}): the task separates nothing (a tie at epoch 1).",
            plural(finished, "run", "runs")
        ),
        Fastest::NoneReached => format!(
            "On {task}, no method reached the target in any of the {} within {}: the \
             cap may be too low.",
            plural(finished, "finished run", "finished runs"),
            caps_text(caps)
        ),
        Fastest::NoFiniteIqm => format!(
            "On {task}, no method has a finite IQM (more than a quarter of each method's \
             runs never reached the target), so none is named fastest."
        ),
        Fastest::Methods(names) => fastest_sentence(task, methods, names),
    }
}

/// `the cap of 6 epochs`, or `the caps of 6–50 epochs` when the methods' caps differ.
fn caps_text(caps: &[u32]) -> String {
    match (caps.iter().min(), caps.iter().max()) {
        (Some(lo), Some(hi)) if lo != hi => format!("the caps of {lo}–{hi} epochs"),
        (Some(c), _) => format!("the cap of {c} epochs"),
        _ => "the cap".into(),
    }
}

/// "On slide, GA+DDPG+HER reached the target in the fewest epochs: IQM …", or the tie of
/// the fastest `names`.
fn fastest_sentence(task: &str, methods: &[MethodRuns], names: &[String]) -> String {
    let first = methods.iter().find(|m| m.method == names[0]);
    let iqm = first.and_then(|m| m.iqm).expect("the fastest has an IQM");
    if names.len() == 1 {
        format!(
            "On {task}, {} reached the target in the fewest epochs: IQM {} {}.",
            names[0],
            epochs_text(iqm.estimate),
            ci_text(&iqm)
        )
    } else {
        format!(
            "On {task}, {} tie for the fewest epochs to the target: IQM {} each.",
            list(names),
            epochs_text(iqm.estimate)
        )
    }
}

/// Each of the fastest `names` against each other method, both with an IQM.
fn comparisons(methods: &[MethodRuns], names: &[String]) -> Vec<Comparison> {
    let mut against = Vec::new();
    for f in methods.iter().filter(|m| names.contains(&m.method)) {
        for o in methods.iter().filter(|m| !names.contains(&m.method)) {
            against.extend(Comparison::new(f, o));
        }
    }
    against
}

/// "Against the default DDPG+HER, IQM …: its interval lies below; against PPO its interval
/// lies below; …": the fastest `names` against every other method, the default first, the
/// others grouped by verdict, the control left to its own sentence; `None` when no other
/// method has an IQM.
fn against_sentence(
    methods: &[MethodRuns],
    names: &[String],
    against: &[Comparison],
) -> Option<String> {
    let (subject, many) = if names.len() == 1 {
        ("its interval", false)
    } else {
        ("their intervals", true)
    };
    let skip = left_to_control(methods, names);
    let mut clauses = Vec::new();
    let mut grouped: Vec<(Verdict, Vec<String>)> = Vec::new();
    for o in methods.iter().filter(|m| !names.contains(&m.method)) {
        if skip == Some(o.method.as_str()) {
            continue;
        }
        let cs: Vec<&Comparison> = against.iter().filter(|c| c.other == o.method).collect();
        if cs.is_empty() {
            continue;
        }
        let v = group_verdict(&cs);
        if o.method == DEFAULT_METHOD {
            let ratio = if names.len() == 1 {
                ratio_text(cs[0])
            } else {
                String::new()
            };
            clauses.insert(
                0,
                format!(
                    "against the default {DEFAULT_METHOD}, IQM {} {}{ratio}: {}",
                    epochs_text(cs[0].other_iqm.estimate),
                    ci_text(&cs[0].other_iqm),
                    verdict_text(v, subject, many)
                ),
            );
            continue;
        }
        match grouped.iter_mut().find(|(g, _)| *g == v) {
            Some((_, names)) => names.push(o.method.clone()),
            None => grouped.push((v, vec![o.method.clone()])),
        }
    }
    clauses.extend(grouped.iter().map(|(v, others)| {
        format!(
            "against {} {}",
            list(others),
            verdict_text(*v, subject, many)
        )
    }));
    (!clauses.is_empty()).then(|| format!("A{}.", &clauses.join("; ")[1..]))
}

/// The other method of the pair the control sentence compares, when the fastest is one of
/// [`TUNED_METHOD`] and [`CONTROL_METHOD`] alone and the task has both.
fn left_to_control(methods: &[MethodRuns], names: &[String]) -> Option<&'static str> {
    let has_control = methods.iter().any(|m| m.method == TUNED_METHOD)
        && methods.iter().any(|m| m.method == CONTROL_METHOD);
    match names {
        [one] if has_control && one == TUNED_METHOD => Some(CONTROL_METHOD),
        [one] if has_control && one == CONTROL_METHOD => Some(TUNED_METHOD),
        _ => None,
    }
}

/// The verdict of a group of tied methods against one other: below (above) when every one
/// of theirs is, else overlapping.
fn group_verdict(cs: &[&Comparison]) -> Verdict {
    if cs.iter().all(|c| c.verdict == Verdict::Below) {
        Verdict::Below
    } else if cs.iter().all(|c| c.verdict == Verdict::Above) {
        Verdict::Above
    } else {
        Verdict::Overlap
    }
}

/// [`TUNED_METHOD`] against [`CONTROL_METHOD`], when both have an IQM and `fastest` names
/// a method or says no IQM is finite (otherwise the task separates nothing).
fn control_comparison(methods: &[MethodRuns], fastest: &Fastest) -> Option<Comparison> {
    if !matches!(fastest, Fastest::Methods(_) | Fastest::NoFiniteIqm) {
        return None;
    }
    let tuned = methods.iter().find(|m| m.method == TUNED_METHOD);
    let rs = methods.iter().find(|m| m.method == CONTROL_METHOD);
    tuned.zip(rs).and_then(|(a, b)| Comparison::new(a, b))
}

/// "GA+DDPG+HER against its equal-budget control RS+DDPG+HER: IQM … against …; …".
fn control_sentence(c: &Comparison) -> String {
    format!(
        "{TUNED_METHOD} against its equal-budget control {CONTROL_METHOD}: IQM {} {} \
         against {} {}{}; {}.",
        epochs_text(c.iqm.estimate),
        ci_text(&c.iqm),
        epochs_text(c.other_iqm.estimate),
        ci_text(&c.other_iqm),
        ratio_text(c),
        verdict_text(c.verdict, &format!("{TUNED_METHOD}'s interval"), false)
    )
}
