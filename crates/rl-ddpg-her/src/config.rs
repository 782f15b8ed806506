//! The agent's configuration: every field is a hyperparameter, addressable by key path
//! (`gamma`, `her.k`, `hidden`). Its defaults come from a preset: `baselines` (OpenAI
//! baselines' HER, the default), `sb3` (Stable-Baselines3 ≥ 2.3's DDPG) or `sb3_1x`
//! (Stable-Baselines3 1.4's DDPG); fields set beside the preset override it (see
//! [`crate::preset`]).

use std::marker::PhantomData;

use gadrl_core::ConfigError;
use gadrl_nn::Init;
use serde::{Deserialize, Serialize};

/// Which library's DDPG the defaults of a [`DdpgConfig`] reproduce.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Preset {
    /// OpenAI baselines' HER ([`DdpgConfig::default`]): cycles of episodes and updates,
    /// normaliser, clipped targets, action penalty, Xavier initialisation.
    #[default]
    Baselines,
    /// Stable-Baselines3 ≥ 2.3's DDPG ([`DdpgConfig::sb3`]): an update after every env
    /// step, the critic's step before the actor's gradient, raw inputs, unclipped targets,
    /// PyTorch initialisation, no HER.
    Sb3,
    /// Stable-Baselines3 1.4's DDPG ([`DdpgConfig::sb3_1x`], written `sb3_1x`): `sb3` with
    /// batch 100 and, after each finished episode, as many updates as the episode's steps
    /// (`train_freq = 1` episode, `gradient_steps = -1`) — the paper's plain-DDPG baseline.
    #[serde(rename = "sb3_1x")]
    Sb3V1,
}

/// How an epoch interleaves acting and learning.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Schedule {
    /// Baselines: cycles of `rollout_batch_size` whole episodes, then `n_batches` gradient
    /// steps, then one target update.
    Cycles,
    /// Stable-Baselines3: one env stepped at a time, in rollouts of `train_freq` steps or
    /// whole episodes ([`TrainFreqUnit`]); after each rollout, once more than
    /// `learning_starts` steps have been taken in all, `gradient_steps` gradient steps
    /// ([`GradientSteps`]) in one burst, each followed by a target update. Transitions are
    /// stored as they happen, in a flat FIFO buffer; no HER.
    Steps,
}

/// What `train_freq` counts on the `steps` schedule (Stable-Baselines3's
/// `TrainFrequencyUnit`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrainFreqUnit {
    /// A rollout is `train_freq` env steps (SB3 ≥ 2.0's DDPG: `train_freq = 1`); it may span
    /// episodes.
    Step,
    /// A rollout is `train_freq` whole episodes, so training happens only between episodes
    /// (SB3 1.x's DDPG: `train_freq = (1, "episode")`).
    Episode,
}

/// Gradient steps after each rollout of the `steps` schedule. Written as an integer, as
/// Stable-Baselines3 writes it: `n ≥ 1` is [`GradientSteps::Fixed`], `-1` is
/// [`GradientSteps::Collected`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GradientSteps {
    /// This many gradient steps (at least 1).
    Fixed(usize),
    /// As many gradient steps as env steps the rollout collected (`-1`; SB3 1.x's DDPG,
    /// where with `train_freq = 1 episode` that is the episode's length).
    Collected,
}

impl GradientSteps {
    /// The gradient steps after a rollout of `collected` env steps.
    pub fn after(self, collected: u64) -> u64 {
        match self {
            GradientSteps::Fixed(n) => n as u64,
            GradientSteps::Collected => collected,
        }
    }
}

impl Serialize for GradientSteps {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match *self {
            GradientSteps::Fixed(n) => serializer.serialize_u64(n as u64),
            GradientSteps::Collected => serializer.serialize_i64(-1),
        }
    }
}

impl<'de> Deserialize<'de> for GradientSteps {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl serde::de::Visitor<'_> for Visitor {
            type Value = GradientSteps;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(
                    "a number of gradient steps (≥ 1), or -1 for as many as the rollout's env \
                     steps",
                )
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<GradientSteps, E> {
                usize::try_from(v)
                    .map(GradientSteps::Fixed)
                    .map_err(|_| E::custom(format!("{v} gradient steps is too many")))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<GradientSteps, E> {
                match v {
                    -1 => Ok(GradientSteps::Collected),
                    v if v >= 0 => self.visit_u64(v as u64),
                    v => Err(E::custom(format!(
                        "{v} gradient steps: a count ≥ 1, or -1 for as many as the rollout's \
                         env steps"
                    ))),
                }
            }
        }
        deserializer.deserialize_i64(Visitor)
    }
}

/// In which order one gradient step changes critic and actor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UpdateOrder {
    /// Baselines: both gradients are taken from the networks before the step, then both
    /// Adam steps are applied (the actor's gradient goes through the old critic).
    Simultaneous,
    /// Stable-Baselines3 (TD3's `train`, DDPG being TD3 with `policy_delay = 1`): the
    /// critic's Adam step first, then the actor's loss −Q(o, g, π(o, g)) and its gradient
    /// through the *updated* critic, then the actor's Adam step.
    CriticFirst,
}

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

/// DDPG(+HER): by default as OpenAI baselines' `her` ran it (the `baselines` preset), or as
/// Stable-Baselines3 runs DDPG (`preset = "sb3"` for SB3 ≥ 2.3, `preset = "sb3_1x"` for SB3
/// 1.4). `V` picks the registered type, `ddpg_her` or `ddpg`, which differ only in the `her`
/// default.
///
/// Deserialising starts from the named preset's defaults and overlays the given keys (an
/// unknown key is an error); serialising writes every field, `preset` included, so a round
/// trip is exact.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(bound = "")]
pub struct DdpgConfig<V: Variant> {
    /// Which library's defaults the other fields start from: `baselines` (default), `sb3`
    /// or `sb3_1x`. It is chosen where the agent is defined (`preset = "sb3"` in its table or
    /// `--set preset=sb3`); fields set beside it override it. Once a config is built, the
    /// preset only names where its values came from (and `sb3` and `sb3_1x` are rejected for
    /// `ddpg_her` with HER on).
    pub preset: Preset,
    /// Hidden layer widths of actor and critic.
    pub hidden: Vec<usize>,
    /// Hidden activation.
    pub activation: gadrl_nn::Activation,
    /// Actor learning rate (Adam).
    pub actor_lr: f64,
    /// Critic learning rate (Adam).
    pub critic_lr: f64,
    /// Target-network averaging: `target ← polyak·target + (1 − polyak)·main`, once per cycle
    /// (`cycles` schedule) or after every gradient step (`steps`).
    pub polyak: f64,
    /// Discount.
    pub gamma: f64,
    /// Transitions per gradient step.
    pub batch_size: usize,
    /// Gradient steps per cycle (`cycles` schedule only).
    pub n_batches: usize,
    /// Episodes collected per cycle (and envs stepped together) (`cycles` schedule only).
    pub rollout_batch_size: usize,
    /// Cycles per epoch; `null` = the task's `epoch_episodes / rollout_batch_size`
    /// (`cycles` schedule only).
    pub n_cycles: Option<usize>,
    /// Replay capacity in transitions (`cycles`: whole episodes of T are stored; `steps`:
    /// single transitions, first in first out).
    pub buffer_size: usize,
    /// Weight of the actor's action penalty `mean((π/max_u)²)`.
    pub action_l2: f64,
    /// Action scale of the actor's `max_u·tanh` head; `null` (default) = the task's action
    /// bound, which must then be symmetric and equal in every dimension (±1 on Fetch, ±1.7 on
    /// aubo_reach, whose goal joints lie beyond ±1).
    pub max_u: Option<f64>,
    /// Probability that an exploration action is uniform random.
    pub random_eps: f64,
    /// Std of the Gaussian exploration noise, as a fraction of `max_u`.
    pub noise_eps: f64,
    /// Hindsight relabelling.
    pub her: HerConfig,
    /// Emulated parallel workers, as the paper's 4 MPI workers of baselines: per cycle
    /// `workers ×` the rollout episodes, each update on `workers × batch_size` transitions
    /// (baselines sums the workers' gradients; under Adam that is the mean over the larger
    /// batch), and `workers ×` the test episodes and the epoch's episodes — so an epoch means
    /// what the paper's did. 1 is baselines' default; object tasks (Push, PickAndPlace, Slide)
    /// need more: one worker does not learn FetchPush.
    pub workers: usize,
    /// Observations and goals are clipped to ±clip_obs before normalising (with `normalize`).
    pub clip_obs: f64,
    /// Floor of the normaliser's std (with `normalize`).
    pub norm_eps: f64,
    /// Normalised inputs are clipped to ±norm_clip (with `normalize`).
    pub norm_clip: f64,
    /// Critic targets are clipped to [−clip_return, 0] (with `clip_target`); `null` =
    /// 1/(1 − gamma), following gamma.
    pub clip_return: Option<f64>,
    /// How an epoch interleaves acting and learning: `cycles` (baselines) or `steps` (SB3).
    pub schedule: Schedule,
    /// `steps` schedule: env steps (in total, over all epochs) of uniform random actions in
    /// the task's action bounds before the first gradient step (SB3's warm-up).
    pub learning_starts: usize,
    /// `steps` schedule: a rollout is `train_freq` env steps or episodes (`train_freq_unit`);
    /// training happens after each rollout.
    pub train_freq: usize,
    /// `steps` schedule: what `train_freq` counts, `step` or `episode`.
    pub train_freq_unit: TrainFreqUnit,
    /// `steps` schedule: gradient steps (each followed by a target update) after each
    /// rollout: a count ≥ 1, or -1 for as many as the rollout's env steps.
    pub gradient_steps: GradientSteps,
    /// Within one gradient step: `simultaneous` (both gradients from the networks before the
    /// step, baselines) or `critic_first` (the critic stepped first, the actor's gradient
    /// through the updated critic, Stable-Baselines3).
    pub update_order: UpdateOrder,
    /// Whether observations and goals go through baselines' running normaliser (clipped to
    /// ±clip_obs, normalised, clipped to ±norm_clip); `false` = raw into the networks.
    pub normalize: bool,
    /// Whether critic targets `r + γ·Q'(o', g, π'(o', g))` are clipped to [−clip_return, 0]
    /// (baselines, for rewards ≤ 0); `false` = unclipped (SB3).
    pub clip_target: bool,
    /// Weight initialisation of actor and critic: `{ kind = "xavier" }` (baselines'
    /// TensorFlow), `{ kind = "torch" }` (PyTorch's Linear default, SB3), or
    /// `{ kind = "orthogonal", hidden_gain, output_gain }`.
    pub init: Init,
    /// The agent type (no data; not serialised).
    #[serde(skip)]
    pub variant: PhantomData<V>,
}

impl<V: Variant> Default for DdpgConfig<V> {
    /// The `baselines` preset.
    fn default() -> Self {
        Self {
            preset: Preset::Baselines,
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
            max_u: None,
            random_eps: 0.3,
            noise_eps: 0.2,
            her: V::her(),
            workers: 1,
            clip_obs: 200.0,
            norm_eps: 0.01,
            norm_clip: 5.0,
            clip_return: None,
            schedule: Schedule::Cycles,
            learning_starts: 0,
            train_freq: 1,
            train_freq_unit: TrainFreqUnit::Step,
            gradient_steps: GradientSteps::Fixed(1),
            update_order: UpdateOrder::Simultaneous,
            normalize: true,
            clip_target: true,
            init: Init::Xavier {},
            variant: PhantomData,
        }
    }
}

impl<V: Variant> DdpgConfig<V> {
    /// The `sb3` preset: Stable-Baselines3 (≥ 2.3)'s DDPG defaults — 400×300 ReLU, both
    /// learning rates 1e-3, gamma 0.99, tau 0.005 (polyak 0.995), batch 256, a buffer of 10⁶
    /// transitions, 100 warm-up steps, one gradient step after every env step (the critic's
    /// step before the actor's gradient), Gaussian action noise of σ = 0.1 of the action
    /// scale, no random actions, no action penalty, no normaliser, no target clip, PyTorch's
    /// initialisation. The fields of the `cycles` schedule keep the baselines values
    /// (unused). HER stays the type's default, so for `ddpg_her` this config fails
    /// [`DdpgConfig::validate`] (SB3's DDPG has no HER here).
    pub fn sb3() -> Self {
        Self {
            preset: Preset::Sb3,
            hidden: vec![400, 300],
            activation: gadrl_nn::Activation::Relu,
            actor_lr: 1e-3,
            critic_lr: 1e-3,
            polyak: 0.995,
            gamma: 0.99,
            batch_size: 256,
            buffer_size: 1_000_000,
            action_l2: 0.0,
            random_eps: 0.0,
            noise_eps: 0.1,
            workers: 1,
            schedule: Schedule::Steps,
            learning_starts: 100,
            train_freq: 1,
            train_freq_unit: TrainFreqUnit::Step,
            gradient_steps: GradientSteps::Fixed(1),
            update_order: UpdateOrder::CriticFirst,
            normalize: false,
            clip_target: false,
            init: Init::Torch {},
            ..Self::default()
        }
    }

    /// The `sb3_1x` preset: Stable-Baselines3 1.4's DDPG, as Sehgal et al. ran it for their
    /// plain-DDPG baseline — [`DdpgConfig::sb3`] except batch 100 and the 1.x schedule:
    /// `train_freq = 1` *episode* and `gradient_steps = -1`, so no update happens inside an
    /// episode, and after each finished episode, once more than `learning_starts = 100`
    /// steps have been taken in all, as many gradient steps as the episode had env steps
    /// (each followed by a target update).
    pub fn sb3_1x() -> Self {
        Self {
            preset: Preset::Sb3V1,
            batch_size: 100,
            train_freq: 1,
            train_freq_unit: TrainFreqUnit::Episode,
            gradient_steps: GradientSteps::Collected,
            ..Self::sb3()
        }
    }

    /// The defaults of `preset`.
    pub fn for_preset(preset: Preset) -> Self {
        match preset {
            Preset::Baselines => Self::default(),
            Preset::Sb3 => Self::sb3(),
            Preset::Sb3V1 => Self::sb3_1x(),
        }
    }

    /// The critic-target clip in use: `clip_return`, or 1/(1 − gamma).
    pub fn effective_clip_return(&self) -> f64 {
        self.clip_return.unwrap_or(1.0 / (1.0 - self.gamma))
    }

    /// Episodes collected per cycle: `workers × rollout_batch_size`.
    pub fn episodes_per_cycle(&self) -> usize {
        self.workers.max(1) * self.rollout_batch_size
    }

    /// Transitions per gradient step: `workers × batch_size`.
    pub fn transitions_per_update(&self) -> usize {
        self.workers.max(1) * self.batch_size
    }

    /// Envs stepped together: `workers × rollout_batch_size` (`cycles`), 1 (`steps`).
    pub fn n_envs(&self) -> usize {
        match self.schedule {
            Schedule::Cycles => self.episodes_per_cycle(),
            Schedule::Steps => 1,
        }
    }

    /// Cycles per epoch (`cycles` schedule) when an epoch is `episodes` training episodes (the trainer asks for
    /// `workers ×` the task's `epoch_episodes`): `episodes / episodes_per_cycle`.
    pub fn cycles_per_epoch(&self, episodes: usize) -> usize {
        self.n_cycles
            .unwrap_or_else(|| (episodes / self.episodes_per_cycle().max(1)).max(1))
    }

    /// The action scale on a task of `spec`: `max_u`, or the task's bound when it is
    /// symmetric and the same in every dimension.
    pub fn resolved_max_u(&self, spec: &gadrl_core::EnvSpec) -> Result<f64, ConfigError> {
        if let Some(m) = self.max_u {
            return Ok(m);
        }
        let high = spec.action_high.first().copied().unwrap_or(1.0);
        let symmetric = spec.action_high.len() == spec.action_low.len()
            && spec
                .action_high
                .iter()
                .zip(&spec.action_low)
                .all(|(h, l)| *h == high && *l == -high);
        if symmetric && high > 0.0 && high.is_finite() {
            Ok(f64::from(high))
        } else {
            Err(ConfigError::new(
                "max_u",
                format!(
                    "{} has action bounds low {:?}, high {:?}: not one symmetric bound, so \
                     the actor's max_u·tanh scale cannot follow it; set max_u",
                    spec.name, spec.action_low, spec.action_high
                ),
            ))
        }
    }

    /// Checks every field and what depends on the task, once: the checked config is what an
    /// agent is built from ([`crate::DdpgAgent::build`]).
    pub fn check(&self, spec: &gadrl_core::EnvSpec) -> Result<CheckedDdpg<V>, ConfigError> {
        self.validate()?;
        let max_u = self.resolved_max_u(spec)?;
        if spec.action_dim == 0 || spec.max_episode_steps == 0 {
            return Err(ConfigError::new(
                "",
                format!("{} needs actions and at least one step", V::NAME),
            ));
        }
        Ok(CheckedDdpg {
            config: self.clone(),
            spec: spec.clone(),
            max_u,
        })
    }

    /// Checks every field; the error names the field.
    ///
    /// The checks run in groups (network, sizes, exploration, normalisation, training
    /// frequency, then the schedule's own rules), in that order, so the first broken field
    /// in that order is the one reported.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.validate_network()?;
        self.validate_sizes()?;
        self.validate_exploration()?;
        self.validate_normalisation()?;
        self.validate_train_freq()?;
        if self.schedule == Schedule::Steps {
            self.validate_steps()?;
        }
        Ok(())
    }

    /// The networks and what their updates learn with: widths, learning rates, polyak, gamma.
    fn validate_network(&self) -> Result<(), ConfigError> {
        ConfigError::layers("hidden", &self.hidden, MAX_LAYERS, MAX_WIDTH)?;
        // A learning rate of 0 is legal (the paper's space holds it): it trains nothing.
        ConfigError::non_negative("actor_lr", self.actor_lr)?;
        ConfigError::non_negative("critic_lr", self.critic_lr)?;
        ConfigError::within("polyak", self.polyak, 0.0, 1.0)?;
        if !(0.0..1.0).contains(&self.gamma) {
            return Err(ConfigError::new(
                "gamma",
                format!("must be in [0, 1), got {}", self.gamma),
            ));
        }
        Ok(())
    }

    /// Counts, bounded before anything is allocated from them.
    fn validate_sizes(&self) -> Result<(), ConfigError> {
        let count = |key: &str, v: usize, max: usize| ConfigError::count(key, v as u64, max as u64);
        count("batch_size", self.batch_size, 1 << 20)?;
        count("n_batches", self.n_batches, 1 << 20)?;
        count("rollout_batch_size", self.rollout_batch_size, 4096)?;
        count("workers", self.workers, 256)?;
        if self.episodes_per_cycle() > 4096 {
            return Err(ConfigError::new(
                "workers",
                format!(
                    "workers × rollout_batch_size = {} envs at once; at most 4096",
                    self.episodes_per_cycle()
                ),
            ));
        }
        if let Some(n) = self.n_cycles {
            count("n_cycles", n, 1 << 20)?;
        }
        count("buffer_size", self.buffer_size, 100_000_000)
    }

    /// The action penalty, the action scale, exploration noise and HER's relabelling ratio.
    fn validate_exploration(&self) -> Result<(), ConfigError> {
        // These three say "≥ 0" without "and finite" (unlike the learning rates); the
        // messages stay as they were.
        let non_negative = |key: &str, v: f64| {
            if v >= 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(ConfigError::new(key, format!("must be ≥ 0, got {v}")))
            }
        };
        non_negative("action_l2", self.action_l2)?;
        if let Some(m) = self.max_u {
            ConfigError::positive("max_u", m)?;
        }
        ConfigError::within("random_eps", self.random_eps, 0.0, 1.0)?;
        non_negative("noise_eps", self.noise_eps)?;
        non_negative("her.k", self.her.k)
    }

    /// The observation clip, the normaliser's epsilon and clip, and the target clip.
    fn validate_normalisation(&self) -> Result<(), ConfigError> {
        ConfigError::positive("clip_obs", self.clip_obs)?;
        ConfigError::positive("norm_eps", self.norm_eps)?;
        ConfigError::positive("norm_clip", self.norm_clip)?;
        if let Some(c) = self.clip_return {
            ConfigError::positive("clip_return", c)?;
        }
        Ok(())
    }

    /// How often the `steps` schedule trains, and how many gradient steps each time.
    fn validate_train_freq(&self) -> Result<(), ConfigError> {
        ConfigError::count("train_freq", self.train_freq as u64, 1 << 20)?;
        if let GradientSteps::Fixed(n) = self.gradient_steps {
            if n == 0 {
                return Err(ConfigError::new(
                    "gradient_steps",
                    "must be at least 1, or -1 for as many as the rollout's env steps",
                ));
            }
            ConfigError::count("gradient_steps", n as u64, 1 << 20)?;
        }
        Ok(())
    }

    /// What the `steps` schedule cannot do: HER (it stores single transitions) and emulated
    /// workers (it steps one env).
    fn validate_steps(&self) -> Result<(), ConfigError> {
        if self.her.strategy != HerStrategy::None {
            let sb3 = match self.preset {
                Preset::Sb3 => Some("sb3 (Stable-Baselines3's DDPG)"),
                Preset::Sb3V1 => Some("sb3_1x (Stable-Baselines3 1.4's DDPG)"),
                Preset::Baselines => None,
            };
            return Err(if let Some(sb3) = sb3 {
                ConfigError::new(
                    "preset",
                    format!(
                        "{sb3} has no HER, and {} relabels with `{}`: use type = \"ddpg\" (or \
                         set her.strategy = \"none\")",
                        V::NAME,
                        strategy_name(self.her.strategy)
                    ),
                )
            } else {
                ConfigError::new(
                    "schedule",
                    "the steps schedule stores single transitions and has no HER: set \
                     her.strategy = \"none\" or schedule = \"cycles\"",
                )
            });
        }
        if self.workers != 1 {
            return Err(ConfigError::new(
                "workers",
                format!(
                    "the steps schedule steps one env and emulates no workers; got {}",
                    self.workers
                ),
            ));
        }
        Ok(())
    }
}

/// The strategy's name as configs write it.
fn strategy_name(s: HerStrategy) -> &'static str {
    match s {
        HerStrategy::Future => "future",
        HerStrategy::Final => "final",
        HerStrategy::Episode => "episode",
        HerStrategy::None => "none",
    }
}

/// Most hidden layers a config may ask for.
pub const MAX_LAYERS: usize = 64;
/// Widest hidden layer a config may ask for.
pub const MAX_WIDTH: usize = 1 << 16;

/// The `ddpg_her` agent type.
pub type DdpgHerConfig = DdpgConfig<WithHer>;
/// The `ddpg` agent type (no HER).
pub type PlainDdpgConfig = DdpgConfig<NoHer>;

/// A [`DdpgConfig`] checked against a task by [`DdpgConfig::check`]: every field valid and the
/// action scale resolved. Only `check` makes one, so an agent built from it never checks again.
#[derive(Debug, Clone)]
pub struct CheckedDdpg<V: Variant> {
    config: DdpgConfig<V>,
    spec: gadrl_core::EnvSpec,
    max_u: f64,
}

impl<V: Variant> CheckedDdpg<V> {
    /// The config.
    pub fn config(&self) -> &DdpgConfig<V> {
        &self.config
    }

    /// The task it was checked against.
    pub fn spec(&self) -> &gadrl_core::EnvSpec {
        &self.spec
    }

    /// The actor's action scale on this task.
    pub fn max_u(&self) -> f64 {
        self.max_u
    }
}
