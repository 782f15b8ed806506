//! Progress for long work: an indicatif bar on a terminal, a plain line per evaluation
//! otherwise, nothing with `--quiet`.

use std::io::IsTerminal;

use gadrl_core::{EvalStatus, Evaluation, TuneObserver, TuneSummary};
use indicatif::{ProgressBar, ProgressStyle};

pub(super) struct TuneProgress {
    quiet: bool,
    bar: Option<ProgressBar>,
    total: Option<u64>,
    /// The executor's last status line (printed again only when it changes).
    status: String,
}

impl TuneProgress {
    pub(super) fn new(quiet: bool) -> Self {
        Self {
            quiet,
            bar: None,
            total: None,
            status: String::new(),
        }
    }

    pub(super) fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

fn describe(e: &Evaluation) -> String {
    let status = match &e.status {
        EvalStatus::Ok => "ok".to_string(),
        EvalStatus::Failed { reason } => format!("failed ({reason})"),
        EvalStatus::Pruned { at } => format!("pruned at {at}"),
    };
    let cached = e
        .cached_of
        .map_or(String::new(), |of| format!(" (cached: #{of})"));
    let epochs = e
        .epochs_to_target
        .map_or(String::new(), |x| format!(", epochs {x}"));
    // A pruned run's fitness is the bound it could not beat, not a measurement.
    let fitness = match e.status {
        EvalStatus::Pruned { .. } => format!("fitness ≤ {:.4}", e.fitness),
        _ => format!("fitness {:.4}", e.fitness),
    };
    format!("#{} {status}{cached}, {fitness}{epochs}", e.index)
}

impl TuneObserver for TuneProgress {
    fn on_status(&mut self, status: &str) {
        if self.quiet || status == self.status {
            return;
        }
        self.status = status.to_string();
        match &self.bar {
            Some(bar) => bar.set_message(status.to_string()),
            None => eprintln!("{status}"),
        }
    }

    fn on_start(&mut self, done: &TuneSummary, max_candidates: Option<u64>) {
        self.total = max_candidates;
        if self.quiet || !std::io::stderr().is_terminal() {
            return;
        }
        let bar = ProgressBar::new(max_candidates.unwrap_or(0));
        bar.set_style(
            ProgressStyle::with_template(
                "{elapsed_precise} [{bar:30}] {pos}/{len} evaluations, ETA {eta} {msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        bar.set_position(done.cost.evaluations);
        self.bar = Some(bar);
    }

    fn on_evaluation(&mut self, evaluation: &Evaluation, summary: &TuneSummary) {
        super::cancel::report_progress(&describe(evaluation));
        if self.quiet {
            return;
        }
        match &self.bar {
            Some(bar) => {
                bar.set_position(summary.cost.evaluations);
                bar.set_message(describe(evaluation));
            }
            None => {
                let total = self.total.map_or(String::new(), |t| format!("/{t}"));
                eprintln!(
                    "[{}{total}] {}",
                    summary.cost.evaluations,
                    describe(evaluation)
                );
            }
        }
    }
}
