//! The paper's four measures of one final run, recomputed from its `progress.csv` rows and
//! the task's stop rule.

use gadrl_core::{ProgressRow, StopRule};

/// A run's measures at the first epoch its task's stop rule held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AtTarget {
    /// The epoch (1-based).
    pub epochs: u32,
    /// Training episodes up to and including it.
    pub episodes: u64,
    /// Training env steps up to and including it.
    pub env_steps: u64,
    /// Training and test seconds up to and including it (setup excluded).
    pub wall_s: f64,
}

/// One of the paper's four measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measure {
    /// Training episodes to the target.
    Episodes,
    /// Training and test seconds to the target.
    WallS,
    /// Training env steps to the target.
    EnvSteps,
    /// Epochs to the target.
    Epochs,
}

impl Measure {
    /// The four, in the paper's order.
    pub const ALL: [Measure; 4] = [
        Measure::Episodes,
        Measure::WallS,
        Measure::EnvSteps,
        Measure::Epochs,
    ];

    /// The measure's value at the target.
    pub fn of(self, t: &AtTarget) -> f64 {
        match self {
            Measure::Episodes => t.episodes as f64,
            Measure::WallS => t.wall_s,
            Measure::EnvSteps => t.env_steps as f64,
            Measure::Epochs => f64::from(t.epochs),
        }
    }

    /// Its short name: the stem of its CSV file.
    pub fn key(self) -> &'static str {
        match self {
            Measure::Episodes => "episodes",
            Measure::WallS => "wall_s",
            Measure::EnvSteps => "env_steps",
            Measure::Epochs => "epochs",
        }
    }

    /// Its table title.
    pub fn title(self) -> &'static str {
        match self {
            Measure::Episodes => "Training episodes to the target",
            Measure::WallS => "Running time to the target (s)",
            Measure::EnvSteps => "Training env steps to the target",
            Measure::Epochs => "Epochs to the target",
        }
    }

    /// Whether its values are counts (printed as integers).
    pub fn is_count(self) -> bool {
        matches!(self, Measure::Episodes | Measure::EnvSteps)
    }
}

/// Which success rate a stop rule is judged on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SuccessSignal {
    /// Our greedy test episodes after each epoch (`test_success_rate`).
    Test,
    /// Stable-Baselines3's `rollout/success_rate`: the last 100 training episodes
    /// (`train_success_100`; 0 before the first training episode ended). The paper's PPO,
    /// A2C and DDPG had no test and were judged on it.
    TrainLast100,
}

impl SuccessSignal {
    /// The rate of `row`.
    pub fn of(self, row: &ProgressRow) -> f64 {
        match self {
            SuccessSignal::Test => row.test_success_rate,
            SuccessSignal::TrainLast100 => row.train_success_rate.unwrap_or(0.0),
        }
    }

    /// Its short description, as the report's "success on" column prints it.
    pub fn describe(self) -> &'static str {
        match self {
            SuccessSignal::Test => "test",
            SuccessSignal::TrainLast100 => "training (last 100)",
        }
    }
}

/// The measures at the first row where `stop` holds over the test success rates so far,
/// or `None` if it never does. Rows are taken in file order.
pub fn at_target(rows: &[ProgressRow], stop: &StopRule) -> Option<AtTarget> {
    at_target_on(rows, stop, SuccessSignal::Test)
}

/// As [`at_target`], judged on `signal`.
pub fn at_target_on(
    rows: &[ProgressRow],
    stop: &StopRule,
    signal: SuccessSignal,
) -> Option<AtTarget> {
    let mut success = Vec::with_capacity(rows.len());
    for r in rows {
        success.push(signal.of(r));
        if stop.holds(&success) {
            return Some(at_row(r));
        }
    }
    None
}

/// The measures at the run's last row: where a run that never reached the target stood at
/// its cap (final runs always run to it). `None` for no rows.
pub fn at_cap(rows: &[ProgressRow]) -> Option<AtTarget> {
    rows.last().map(at_row)
}

fn at_row(r: &ProgressRow) -> AtTarget {
    AtTarget {
        epochs: r.epoch,
        episodes: r.episodes,
        env_steps: r.env_steps,
        wall_s: r.wall_s,
    }
}

/// How the paper counted a method's episodes, steps and epochs, so that our run can be
/// stated in the same units.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PaperUnits {
    /// DDPG+HER under OpenAI baselines with MPI: one worker's episodes and steps (the
    /// paper's FetchPush row: 2,760 episodes in 27.6 epochs, 100 per epoch), epochs as ours.
    PerWorker {
        /// Emulated workers of the agent.
        workers: usize,
    },
    /// Stable-Baselines3 1.4's PPO: an epoch is one 2,048-step rollout, "episodes" are its
    /// gradient epochs (`n_updates`), 10 per rollout — both logged one rollout behind the
    /// steps.
    Sb3Ppo,
    /// Stable-Baselines3 1.4's A2C: an epoch is 100 updates of 5 steps (500 steps),
    /// "episodes" are its updates (`n_updates`), one per 5 steps, logged one update behind.
    Sb3A2c,
    /// Stable-Baselines3 1.4's DDPG: an epoch is 10 episodes.
    Sb3Ddpg,
}

/// PPO's rollout in Stable-Baselines3 (`n_steps`).
pub const SB3_PPO_ROLLOUT_STEPS: u64 = 2_048;
/// PPO's gradient epochs per rollout in Stable-Baselines3 (`n_epochs`).
pub const SB3_PPO_EPOCHS_PER_ROLLOUT: u64 = 10;
/// A2C's steps per update in Stable-Baselines3 (`n_steps`).
pub const SB3_A2C_STEPS_PER_UPDATE: u64 = 5;
/// A2C's updates per logged epoch in the paper's runs (SB3's `log_interval`).
pub const SB3_A2C_UPDATES_PER_EPOCH: u64 = 100;
/// DDPG's episodes per logged epoch in the paper's runs.
pub const SB3_DDPG_EPISODES_PER_EPOCH: u64 = 10;

impl PaperUnits {
    /// The units of an agent type with `workers` emulated workers: `ppo`, `a2c` and `ddpg`
    /// were the paper's Stable-Baselines3 baselines; anything else counts like DDPG+HER.
    pub fn of(agent_type: &str, workers: usize) -> Self {
        match agent_type {
            "ppo" => PaperUnits::Sb3Ppo,
            "a2c" => PaperUnits::Sb3A2c,
            "ddpg" => PaperUnits::Sb3Ddpg,
            _ => PaperUnits::PerWorker {
                workers: workers.max(1),
            },
        }
    }

    /// Which success the paper judged these methods on: its baselines had no test.
    pub fn success(self) -> SuccessSignal {
        match self {
            PaperUnits::PerWorker { .. } => SuccessSignal::Test,
            _ => SuccessSignal::TrainLast100,
        }
    }

    /// `at` in these units: episodes, seconds, env steps and epochs as the paper counted them.
    pub fn convert(self, at: &AtTarget) -> [f64; 4] {
        let steps = at.env_steps as f64;
        let (episodes, env_steps, epochs) = match self {
            PaperUnits::PerWorker { workers } => {
                let n = workers as f64;
                (at.episodes as f64 / n, steps / n, f64::from(at.epochs))
            }
            // SB3 1.4 logs after collecting rollout k: its steps are the k rollouts' 2,048 × k,
            // its `n_updates` those of the k − 1 trainings before it, so the paper's epochs
            // are k − 1 and its "episodes" 10 × (k − 1).
            PaperUnits::Sb3Ppo => {
                let rollouts = at.env_steps.div_ceil(SB3_PPO_ROLLOUT_STEPS);
                let logged = rollouts.saturating_sub(1);
                (
                    (logged * SB3_PPO_EPOCHS_PER_ROLLOUT) as f64,
                    (rollouts * SB3_PPO_ROLLOUT_STEPS) as f64,
                    logged as f64,
                )
            }
            // Likewise A2C's log row of update u shows the u − 1 updates before it.
            PaperUnits::Sb3A2c => (
                (steps / SB3_A2C_STEPS_PER_UPDATE as f64 - 1.0).max(0.0),
                steps,
                steps / (SB3_A2C_STEPS_PER_UPDATE * SB3_A2C_UPDATES_PER_EPOCH) as f64,
            ),
            PaperUnits::Sb3Ddpg => (
                at.episodes as f64,
                steps,
                at.episodes as f64 / SB3_DDPG_EPISODES_PER_EPOCH as f64,
            ),
        };
        [episodes, at.wall_s, env_steps, epochs]
    }

    /// What a reader needs to know of the units, in a few words.
    pub fn describe(self) -> String {
        match self {
            PaperUnits::PerWorker { workers: 1 } => "one worker".into(),
            PaperUnits::PerWorker { workers } => {
                format!("per worker (÷ {workers}), epochs of all {workers}")
            }
            PaperUnits::Sb3Ppo => {
                "SB3 1.4 PPO: steps at the rollout's end (2,048 × k), epoch = rollout, \
                 episodes = 10 × epochs, both one rollout behind"
                    .into()
            }
            PaperUnits::Sb3A2c => "SB3 1.4 A2C: epoch = 500 steps, episodes = steps ÷ 5 − 1".into(),
            PaperUnits::Sb3Ddpg => "SB3 1.4 DDPG: epoch = 10 episodes".into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(epoch: u32, s: f64) -> ProgressRow {
        ProgressRow {
            epoch,
            env_steps: u64::from(epoch) * 100,
            episodes: u64::from(epoch) * 2,
            gradient_steps: 0,
            wall_s: f64::from(epoch) * 1.5,
            env_s: 0.0,
            test_success_rate: s,
            test_mean_return: 0.0,
            train_success_rate: None,
        }
    }

    #[test]
    fn the_first_epoch_meeting_the_rule_gives_every_measure() {
        let rows: Vec<_> = [0.1, 0.9, 1.0, 1.0, 0.2]
            .iter()
            .enumerate()
            .map(|(i, s)| row(i as u32 + 1, *s))
            .collect();
        let t = at_target(&rows, &StopRule::default()).unwrap();
        assert_eq!(
            (t.epochs, t.episodes, t.env_steps, t.wall_s),
            (2, 4, 200, 3.0)
        );
        let two = StopRule::Consecutive {
            n: 2,
            threshold: 1.0,
        };
        assert_eq!(at_target(&rows, &two).map(|t| t.epochs), Some(4));
        let three = StopRule::Consecutive {
            n: 3,
            threshold: 1.0,
        };
        assert_eq!(at_target(&rows, &three), None);
        assert_eq!(Measure::Epochs.of(&t), 2.0);
    }

    #[test]
    fn paper_units_count_as_the_paper_did() {
        let at = |epochs, episodes, env_steps| AtTarget {
            epochs,
            episodes,
            env_steps,
            wall_s: 12.5,
        };
        // DDPG+HER with 4 workers, FetchPush's epoch of 4 × 100 episodes: one worker's count.
        let her = PaperUnits::of("ddpg_her", 4);
        assert_eq!(
            her.convert(&at(27, 10_800, 540_000)),
            [2_700.0, 12.5, 135_000.0, 27.0]
        );
        assert_eq!(her.success(), SuccessSignal::Test);
        // PPO: 5,000 steps end in rollout 3 (of 2,048), logged at its end (6,144 steps) with
        // the 2 trainings before it.
        let ppo = PaperUnits::of("ppo", 1);
        assert_eq!(ppo.convert(&at(5, 100, 5_000)), [20.0, 12.5, 6_144.0, 2.0]);
        // Exactly two rollouts: logged after the second, one training before it.
        assert_eq!(ppo.convert(&at(4, 80, 4_096)), [10.0, 12.5, 4_096.0, 1.0]);
        assert_eq!(ppo.success(), SuccessSignal::TrainLast100);
        // A2C: 600,000 steps are 1,200 epochs of 500 and 119,999 logged updates (the paper's
        // A2C cap).
        let a2c = PaperUnits::of("a2c", 1);
        assert_eq!(
            a2c.convert(&at(600, 12_000, 600_000)),
            [119_999.0, 12.5, 600_000.0, 1_200.0]
        );
        // DDPG: epochs of 10 episodes, whatever their length (AuboReach: 200 steps).
        let ddpg = PaperUnits::of("ddpg", 1);
        assert_eq!(
            ddpg.convert(&at(50, 1_000, 200_000)),
            [1_000.0, 12.5, 200_000.0, 100.0]
        );
        assert_eq!(ddpg.success(), SuccessSignal::TrainLast100);
        assert_eq!(
            PaperUnits::of("custom", 0),
            PaperUnits::PerWorker { workers: 1 }
        );
    }

    #[test]
    fn the_paper_signal_and_the_cap() {
        let mut rows: Vec<_> = [0.1, 0.9, 1.0]
            .iter()
            .enumerate()
            .map(|(i, s)| row(i as u32 + 1, *s))
            .collect();
        rows[0].train_success_rate = None;
        rows[1].train_success_rate = Some(0.5);
        rows[2].train_success_rate = Some(0.86);
        let stop = StopRule::default();
        assert_eq!(
            at_target_on(&rows, &stop, SuccessSignal::Test).map(|t| t.epochs),
            Some(2)
        );
        assert_eq!(
            at_target_on(&rows, &stop, SuccessSignal::TrainLast100).map(|t| t.epochs),
            Some(3)
        );
        assert_eq!(at_cap(&rows).map(|t| t.env_steps), Some(300));
        assert_eq!(at_cap(&[]), None);
    }
}
