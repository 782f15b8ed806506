//! The `train` objective: a candidate's hyperparameters set on an agent config, one run of
//! the [`Trainer`] on a task per seed. What the paper's GA evaluates.

use serde::{Deserialize, Serialize};

use crate::{
    AgentConfig, ConfigError, EnvConfig, Hyperparams, Objective, ObjectiveConfig, ObjectiveContext,
    ObjectiveError, Outcome, SearchSpace, Trainer, TrainerConfig, Training,
};

fn default_test_episodes() -> usize {
    crate::DEFAULT_TEST_EPISODES
}

/// `[objective] type = "train"`: train `agent` on `task` with the candidate's
/// hyperparameters (key paths into `agent`).
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainObjectiveConfig {
    /// The task (`task = { type = "point_reach" }`).
    pub task: Box<dyn EnvConfig>,
    /// The agent the hyperparameters apply to (`agent = { type = "ddpg_her" }`).
    pub agent: Box<dyn AgentConfig>,
    /// Greedy test episodes per epoch.
    #[serde(default = "default_test_episodes")]
    pub n_test_episodes: usize,
}

struct TrainObjective {
    task: Box<dyn EnvConfig>,
    agent: Box<dyn AgentConfig>,
    trainer: Trainer,
}

impl TrainObjectiveConfig {
    fn configured_agent(&self, hp: &Hyperparams) -> Result<Box<dyn AgentConfig>, ConfigError> {
        let agent = hp
            .apply(&self.agent)
            .map_err(|e| ConfigError::new("agent", e.to_string()))?;
        agent.validate().map_err(|e| e.under("agent"))?;
        Ok(agent)
    }
}

#[typetag::serde(name = "train")]
impl ObjectiveConfig for TrainObjectiveConfig {
    fn build(&self, context: &ObjectiveContext) -> Result<Box<dyn Objective>, ConfigError> {
        let trainer = Trainer::new(TrainerConfig {
            n_test_episodes: self.n_test_episodes,
            max_epochs: context.max_epochs,
            stop: context.stop,
            run_to_cap: context.run_to_cap,
        });
        trainer.config.validate()?;
        // Round-trip the plugin configs so the objective owns copies.
        let copy_task: Box<dyn EnvConfig> = serde_json::to_value(&self.task)
            .and_then(serde_json::from_value)
            .map_err(|e| ConfigError::new("task", e.to_string()))?;
        let copy_agent = self.configured_agent(&Hyperparams::new())?;
        Ok(Box::new(TrainObjective {
            task: copy_task,
            agent: copy_agent,
            trainer,
        }))
    }

    fn validate(&self, space: &SearchSpace) -> Result<(), ConfigError> {
        TrainerConfig::check_test_episodes("n_test_episodes", self.n_test_episodes)?;
        self.task.validate().map_err(|e| e.under("task"))?;
        crate::check_agent_for_task(self.task.as_ref(), self.agent.as_ref())?;
        // Every key of the space must name a field of the agent, and both ends of its range
        // must be values the agent accepts (every range is an interval, so every value in
        // between is then accepted too).
        for (i, p) in space.params.iter().enumerate() {
            // A key the agent does not have is the key's error, not a bound's.
            let mut hp = space.fixed.clone();
            hp.insert(p.key.clone(), p.low);
            if let Err(e @ crate::HyperparamError::UnknownKey { .. }) = hp.apply(&self.agent) {
                return Err(ConfigError::new(
                    format!("space[{i}].key"),
                    format!("`{}` is not a key of the agent: {e}", p.key),
                ));
            }
            for (end, value) in [("low", p.low), ("high", p.high)] {
                let mut hp = space.fixed.clone();
                hp.insert(p.key.clone(), value);
                self.configured_agent(&hp).map_err(|e| {
                    ConfigError::new(
                        format!("space[{i}].{end}"),
                        format!("`{}` = {value} is not valid for the agent: {}", p.key, e),
                    )
                })?;
            }
        }
        Ok(())
    }

    fn training(&self) -> Option<Training<'_>> {
        Some(Training {
            task: self.task.as_ref(),
            agent: self.agent.as_ref(),
            n_test_episodes: self.n_test_episodes,
        })
    }
}

impl Objective for TrainObjective {
    fn evaluate(
        &self,
        hyperparams: &Hyperparams,
        seed: u64,
        epoch_bound: Option<u32>,
    ) -> Result<Outcome, ObjectiveError> {
        let agent = hyperparams
            .apply(&self.agent)
            .map_err(|e| ObjectiveError::candidate(e.to_string()))?;
        // The agent checks its config once, when the trainer builds it; an invalid candidate
        // is a failed evaluation with the config error as its reason.
        let outcome = self
            .trainer
            .run(
                self.task.as_ref(),
                agent.as_ref(),
                seed,
                epoch_bound,
                &mut |_| {},
            )
            .map_err(|e| ObjectiveError {
                reason: e.to_string(),
                cause: e.cause(),
            })?;
        Ok(Outcome::Train(outcome))
    }
}
