//! The agent's configuration: every field is a hyperparameter, addressable by key path
//! (`gamma`, `her.k`, `hidden`), defaults = baselines' HER (DESIGN §5).

use std::marker::PhantomData;

use gadrl_core::ConfigError;
use serde::{Deserialize, Serialize};

/// How hindsight goals are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HerStrategy {
    /// The achieved goal at a uniform later step of the same episode.
    Future,
    /// The achieved goal at the episode's last step.
    Final,
    /// The achieved goal at a uniform step of the same episode.
    Episode,
    /// No relabelling: plain DDPG.
    None,
}

/// Hindsight experience replay.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HerConfig {
    /// Which goals replace the desired goal.
    pub strategy: HerStrategy,
    /// Relabelled goals per real one: a transition is relabelled with p = 1 − 1/(1 + k).
    pub k: f64,
}

impl HerConfig {
    /// Probability that a sampled transition gets a hindsight goal.
    pub fn relabel_probability(&self) -> f64 {
        match self.strategy {
            HerStrategy::None => 0.0,
            _ => 1.0 - 1.0 / (1.0 + self.k),
        }
    }
}

/// Which agent type a config is; sets the HER default.
pub trait Variant: Send + Sync + Clone + Copy + PartialEq + std::fmt::Debug + 'static {
    /// The registered type name.
    const NAME: &'static str;
    /// The HER default of this type.
    fn her() -> HerConfig;
}

/// `ddpg_her`: HER `future` with k = 4.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WithHer;
/// `ddpg`: no relabelling.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NoHer;

impl Variant for WithHer {
    const NAME: &'static str = "ddpg_her";
    fn her() -> HerConfig {
        HerConfig {
            strategy: HerStrategy::Future,
            k: 4.0,
        }
    }
}

impl Variant for NoHer {
    const NAME: &'static str = "ddpg";
    fn her() -> HerConfig {
        HerConfig {
            strategy: HerStrategy::None,
            k: 4.0,
        }
    }
}

/// DDPG(+HER) as OpenAI baselines' `her` ran it (the `baselines` preset). `V` picks the
/// registered type, `ddpg_her` or `ddpg`, which differ only in the `her` default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default, bound = "")]
pub struct DdpgConfig<V: Variant> {
    /// Hidden layer widths of actor and critic.
    pub hidden: Vec<usize>,
    /// Hidden activation.
    pub activation: gadrl_nn::Activation,
    /// Actor learning rate (Adam).
    pub actor_lr: f64,
    /// Critic learning rate (Adam).
    pub critic_lr: f64,
    /// Target-network averaging: `target ← polyak·target + (1 − polyak)·main`, once per cycle.
    pub polyak: f64,
    /// Discount.
    pub gamma: f64,
    /// Transitions per gradient step.
    pub batch_size: usize,
    /// Gradient steps per cycle.
    pub n_batches: usize,
    /// Episodes collected per cycle (and envs stepped together).
    pub rollout_batch_size: usize,
    /// Cycles per epoch; `null` = the task's `epoch_episodes / rollout_batch_size`.
    pub n_cycles: Option<usize>,
    /// Replay capacity in transitions (whole episodes of T are stored).
    pub buffer_size: usize,
    /// Weight of the actor's action penalty `mean((π/max_u)²)`.
    pub action_l2: f64,
    /// Action scale of the actor's `max_u·tanh` head.
    pub max_u: f64,
    /// Probability that an exploration action is uniform random.
    pub random_eps: f64,
    /// Std of the Gaussian exploration noise, as a fraction of `max_u`.
    pub noise_eps: f64,
    /// Hindsight relabelling.
    pub her: HerConfig,
    /// Observations and goals are clipped to ±clip_obs before normalising.
    pub clip_obs: f64,
    /// Floor of the normaliser's std.
    pub norm_eps: f64,
    /// Normalised inputs are clipped to ±norm_clip.
    pub norm_clip: f64,
    /// Critic targets are clipped to [−clip_return, 0]; `null` = 1/(1 − gamma), following gamma.
    pub clip_return: Option<f64>,
    /// The agent type (no data; not serialised).
    #[serde(skip)]
    pub variant: PhantomData<V>,
}

impl<V: Variant> Default for DdpgConfig<V> {
    fn default() -> Self {
        Self {
            hidden: vec![256, 256, 256],
            activation: gadrl_nn::Activation::Relu,
            actor_lr: 1e-3,
            critic_lr: 1e-3,
            polyak: 0.95,
            gamma: 0.98,
            batch_size: 256,
            n_batches: 40,
            rollout_batch_size: 2,
            n_cycles: None,
            buffer_size: 1_000_000,
            action_l2: 1.0,
            max_u: 1.0,
            random_eps: 0.3,
            noise_eps: 0.2,
            her: V::her(),
            clip_obs: 200.0,
            norm_eps: 0.01,
            norm_clip: 5.0,
            clip_return: None,
            variant: PhantomData,
        }
    }
}

impl<V: Variant> DdpgConfig<V> {
    /// The critic-target clip in use: `clip_return`, or 1/(1 − gamma).
    pub fn effective_clip_return(&self) -> f64 {
        self.clip_return.unwrap_or(1.0 / (1.0 - self.gamma))
    }

    /// Cycles per epoch on a task with `epoch_episodes` training episodes per epoch.
    pub fn cycles_per_epoch(&self, epoch_episodes: usize) -> usize {
        self.n_cycles
            .unwrap_or_else(|| (epoch_episodes / self.rollout_batch_size.max(1)).max(1))
    }

    /// Checks every field; the error names the field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let unit = |key: &str, v: f64| {
            if (0.0..=1.0).contains(&v) {
                Ok(())
            } else {
                Err(ConfigError::new(key, format!("must be in [0, 1], got {v}")))
            }
        };
        let positive = |key: &str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(ConfigError::new(
                    key,
                    format!("must be > 0 and finite, got {v}"),
                ))
            }
        };
        let count = |key: &str, v: usize| {
            if v > 0 {
                Ok(())
            } else {
                Err(ConfigError::new(key, "must be at least 1"))
            }
        };
        if self.hidden.is_empty() || self.hidden.contains(&0) {
            return Err(ConfigError::new(
                "hidden",
                "needs at least one layer, each at least 1 wide",
            ));
        }
        positive("actor_lr", self.actor_lr)?;
        positive("critic_lr", self.critic_lr)?;
        unit("polyak", self.polyak)?;
        if !(0.0..1.0).contains(&self.gamma) {
            return Err(ConfigError::new(
                "gamma",
                format!("must be in [0, 1), got {}", self.gamma),
            ));
        }
        count("batch_size", self.batch_size)?;
        count("n_batches", self.n_batches)?;
        count("rollout_batch_size", self.rollout_batch_size)?;
        if let Some(n) = self.n_cycles {
            count("n_cycles", n)?;
        }
        count("buffer_size", self.buffer_size)?;
        if !(self.action_l2 >= 0.0 && self.action_l2.is_finite()) {
            return Err(ConfigError::new(
                "action_l2",
                format!("must be ≥ 0, got {}", self.action_l2),
            ));
        }
        positive("max_u", self.max_u)?;
        unit("random_eps", self.random_eps)?;
        if !(self.noise_eps >= 0.0 && self.noise_eps.is_finite()) {
            return Err(ConfigError::new(
                "noise_eps",
                format!("must be ≥ 0, got {}", self.noise_eps),
            ));
        }
        if !(self.her.k >= 0.0 && self.her.k.is_finite()) {
            return Err(ConfigError::new(
                "her.k",
                format!("must be ≥ 0, got {}", self.her.k),
            ));
        }
        positive("clip_obs", self.clip_obs)?;
        positive("norm_eps", self.norm_eps)?;
        positive("norm_clip", self.norm_clip)?;
        if let Some(c) = self.clip_return {
            positive("clip_return", c)?;
        }
        Ok(())
    }
}

/// The `ddpg_her` agent type.
pub type DdpgHerConfig = DdpgConfig<WithHer>;
/// The `ddpg` agent type (no HER).
pub type PlainDdpgConfig = DdpgConfig<NoHer>;
