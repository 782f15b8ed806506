//! The DDPG(+HER) agent: rollouts with Gaussian noise and random actions, and one of two
//! epoch schedules — `cycles` (baselines: episode storage, the normaliser update, `n_batches`
//! updates and one target update per cycle) or `steps` (SB3: one env step at a time, each
//! transition stored as it happens, updates after every rollout of `train_freq` steps or
//! episodes once a random warm-up is over, a target update after each); save/load.

use std::path::Path;

use gadrl_core::{
    ActMode, Agent, AgentConfig, AgentError, ConfigError, EnvSpec, EpochPlan, EpochStats, Obs,
    Reset, Rollout, VecEnv,
};
use gadrl_nn::{
    heads, pack_rows_into, read_saved_agent, standard_normal, write_saved_agent, HeadWorkspace,
    Mlp, MlpSnapshot, Normalizer, NormalizerSnapshot, SavedAgentFile,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::config::{CheckedDdpg, DdpgConfig, NoHer, Schedule, TrainFreqUnit, Variant, WithHer};
use crate::replay::{Episode, EpisodeReplay, EpisodeShape, Transitions};
use crate::transition_replay::TransitionReplay;
use crate::update::{Networks, Scratch, UpdateSettings, UpdateStats};

/// What an epoch reports (means over its updates, before each step): the critic's mean
/// squared TD error, the actor's loss, the critic's mean Q of the sampled transitions.
pub const DIAGNOSTICS: [&str; 3] = UpdateStats::NAMES;

/// The `format` field of a saved agent (layout in docs/results.md).
pub const SAVE_FORMAT: &str = "gadrl-ddpg/1";

/// A DDPG(+HER) learner for one task.
pub struct DdpgAgent<V: Variant> {
    config: DdpgConfig<V>,
    spec: EnvSpec,
    nets: Networks,
    settings: UpdateSettings,
    replay: EpisodeReplay,
    recent: EpisodeReplay,
    /// The `steps` schedule's buffer.
    transitions: TransitionReplay,
    /// Env steps the `steps` schedule has taken, over all epochs (for the warm-up).
    steps_taken: u64,
    /// The `steps` schedule's current rollout: env steps and finished episodes since the
    /// last training (it may span epochs).
    rollout_steps: u64,
    rollout_episodes: u64,
    rng: ChaCha8Rng,
    scratch: Scratch,
    act: ActScratch,
    rollout: Rollout,
    batch: Transitions,
    episodes: Vec<Episode>,
}

/// Buffers of the acting path, reused every step.
#[derive(Debug, Clone, Default)]
struct ActScratch {
    o_n: Vec<f32>,
    g_n: Vec<f32>,
    input: Vec<f32>,
    actions: Vec<f32>,
    heads: HeadWorkspace,
    /// The observation and goal a `steps` transition starts from.
    obs_t: Vec<f32>,
    goal_t: Vec<f32>,
}

/// Sums of an epoch's update diagnostics.
#[derive(Debug, Clone, Copy, Default)]
struct UpdateMeans {
    sums: [f64; DIAGNOSTICS.len()],
    updates: u64,
}

impl UpdateMeans {
    fn add(&mut self, u: &UpdateStats) {
        for (sum, v) in self.sums.iter_mut().zip(u.values()) {
            *sum += f64::from(v);
        }
        self.updates += 1;
    }

    /// The means under their names (0 without updates).
    fn named(&self) -> Vec<(String, f64)> {
        let updates = self.updates.max(1) as f64;
        DIAGNOSTICS
            .iter()
            .zip(self.sums)
            .map(|(name, sum)| (name.to_string(), sum / updates))
            .collect()
    }
}

/// What a saved agent file holds.
#[derive(Serialize, Deserialize)]
#[serde(bound = "")]
struct SavedAgent<V: Variant> {
    format: String,
    agent_type: String,
    gadrl_version: String,
    config: DdpgConfig<V>,
    spec: EnvSpec,
    actor: MlpSnapshot,
    critic: MlpSnapshot,
    actor_target: MlpSnapshot,
    critic_target: MlpSnapshot,
    o_norm: NormalizerSnapshot,
    g_norm: NormalizerSnapshot,
}

impl<V: Variant> SavedAgentFile for SavedAgent<V> {
    fn format(&self) -> &str {
        &self.format
    }
    fn agent_type(&self) -> &str {
        &self.agent_type
    }
}

impl<V: Variant> DdpgAgent<V> {
    /// A fresh agent for a task of `spec`, initialised from `seed`: checks `config`
    /// ([`DdpgConfig::check`]) and builds from it.
    pub fn new(config: &DdpgConfig<V>, spec: &EnvSpec, seed: u64) -> Result<Self, AgentError> {
        Ok(Self::build(config.check(spec)?, seed))
    }

    /// A fresh agent from a checked config, initialised from `seed`.
    pub fn build(checked: CheckedDdpg<V>, seed: u64) -> Self {
        let (config, spec, max_u) = (checked.config(), checked.spec(), checked.max_u());
        let (od, gd, ad) = (spec.obs_dim, spec.goal_dim, spec.action_dim);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let dev = gadrl_nn::Device::seed_from_u64(seed);
        let layers = |input: usize, output: usize| {
            let mut sizes = vec![input];
            sizes.extend(&config.hidden);
            sizes.push(output);
            sizes
        };
        let (activation, init) = (config.activation, config.init);
        let actor = Mlp::with_init(&dev, &layers(od + gd, ad), activation, init, &mut rng);
        let critic = Mlp::with_init(&dev, &layers(ad + od + gd, 1), activation, init, &mut rng);
        let (clip_obs, eps, clip) = (
            config.clip_obs as f32,
            config.norm_eps,
            config.norm_clip as f32,
        );
        let normalizer = |dim: usize| {
            if config.normalize {
                Normalizer::new(dim, eps, clip_obs, clip)
            } else {
                // Never updated and clipping nothing: the identity ((x − 0)/1, exactly).
                Normalizer::new(dim, eps, f32::INFINITY, f32::INFINITY)
            }
        };
        let nets = Networks::new(
            actor,
            critic,
            (config.actor_lr, config.critic_lr),
            normalizer(od),
            normalizer(gd),
        );
        let shape = EpisodeShape {
            steps: spec.max_episode_steps,
            obs: od,
            goal: gd,
            action: ad,
        };
        Self {
            settings: UpdateSettings {
                gamma: config.gamma as f32,
                clip_target: config.clip_target,
                clip_return: config.effective_clip_return() as f32,
                max_u: max_u as f32,
                action_l2: config.action_l2 as f32,
                order: config.update_order,
            },
            replay: EpisodeReplay::new(shape, config.buffer_size / spec.max_episode_steps),
            recent: EpisodeReplay::new(shape, config.episodes_per_cycle()),
            transitions: TransitionReplay::new(od, gd, ad, config.buffer_size),
            steps_taken: 0,
            rollout_steps: 0,
            rollout_episodes: 0,
            config: config.clone(),
            spec: spec.clone(),
            nets,
            rng,
            scratch: Scratch::default(),
            act: ActScratch::default(),
            rollout: Rollout::new(),
            batch: Transitions::default(),
            episodes: vec![Episode::default(); config.episodes_per_cycle()],
        }
    }

    /// The networks (for inspection and tests).
    pub fn networks(&self) -> &Networks {
        &self.nets
    }

    /// The networks, mutable (for tests that fix weights).
    pub fn networks_mut(&mut self) -> &mut Networks {
        &mut self.nets
    }

    /// The scalars of an update (gamma, the target clip in use, max_u, action_l2).
    pub fn update_settings(&self) -> UpdateSettings {
        self.settings
    }

    /// The replay buffer of the `cycles` schedule.
    pub fn replay(&self) -> &EpisodeReplay {
        &self.replay
    }

    /// The replay buffer of the `steps` schedule.
    pub fn transition_replay(&self) -> &TransitionReplay {
        &self.transitions
    }

    /// Env steps the `steps` schedule has taken so far.
    pub fn steps_taken(&self) -> u64 {
        self.steps_taken
    }

    /// The batch the last gradient step was made on, as it stands after an epoch (for
    /// inspection and tests: its `len` is the batch size in use).
    pub fn last_batch(&self) -> &Transitions {
        &self.batch
    }

    /// One gradient step, in the config's [`crate::UpdateOrder`], on `batch` (its
    /// observations, next observations, goals, actions and rewards); no target update. The
    /// schedules' own updates go through the same path (for tests on fixed weights).
    pub fn update_on(&mut self, batch: &Transitions) -> Result<UpdateStats, AgentError> {
        update_networks(&mut self.nets, &self.settings, batch, &mut self.scratch)
    }

    /// Greedy actions `max_u·tanh(π(o_n, g_n))` for packed rows of observations and goals.
    pub fn greedy_actions(
        &self,
        obs: &[f32],
        goals: &[f32],
        rows: usize,
    ) -> Result<Vec<f32>, AgentError> {
        let mut scratch = ActScratch::default();
        self.policy(obs, goals, rows, &mut scratch)?;
        Ok(scratch.actions)
    }

    /// Greedy actions for packed rows of observations and goals, into `s.actions`, reusing
    /// the scratch buffers (the rollout calls this every step).
    fn policy(
        &self,
        obs: &[f32],
        goals: &[f32],
        rows: usize,
        s: &mut ActScratch,
    ) -> Result<(), AgentError> {
        let (od, gd) = (self.spec.obs_dim, self.spec.goal_dim);
        s.o_n.resize(obs.len(), 0.0);
        s.g_n.resize(goals.len(), 0.0);
        self.nets.o_norm.normalize_into(obs, &mut s.o_n);
        self.nets.g_norm.normalize_into(goals, &mut s.g_n);
        pack_rows_into(&mut s.input, &[(&s.o_n, od), (&s.g_n, gd)], rows);
        heads::deterministic_action_into(
            &self.nets.actor,
            &s.input,
            rows,
            self.settings.max_u,
            &mut s.actions,
            &mut s.heads,
        )
        .map_err(|e| AgentError::Internal(Box::new(e)))
    }

    /// Baselines' exploration: Gaussian noise of std `noise_eps·max_u`, clipped to ±max_u,
    /// then with probability `random_eps` the whole action uniform in ±max_u.
    fn explore(&mut self, u: &mut [f32]) {
        let max_u = self.settings.max_u;
        let sigma = (self.config.noise_eps as f32) * max_u;
        for a in u.iter_mut() {
            *a = (*a + sigma * standard_normal(&mut self.rng)).clamp(-max_u, max_u);
        }
        if self.rng.gen::<f64>() < self.config.random_eps {
            for a in u.iter_mut() {
                *a = self.rng.gen_range(-max_u..=max_u);
            }
        }
    }

    /// Collects `rollout_batch_size` episodes of exactly T exploring steps.
    fn rollout(&mut self, envs: &mut VecEnv) -> Result<u64, AgentError> {
        let mut rollout = std::mem::take(&mut self.rollout);
        let collected = self.rollout_into(envs, &mut rollout);
        self.rollout = rollout;
        collected
    }

    fn rollout_into(
        &mut self,
        envs: &mut VecEnv,
        rollout: &mut Rollout,
    ) -> Result<u64, AgentError> {
        let ad = self.spec.action_dim;
        let t_max = self.spec.max_episode_steps;
        let mut act = std::mem::take(&mut self.act);
        let mut done = 0;
        let mut steps = 0u64;
        while done < self.episodes.len() {
            let m = (self.episodes.len() - done).min(envs.len());
            rollout.start(envs, m)?;
            for (i, ep) in self.episodes[done..done + m].iter_mut().enumerate() {
                ep.clear();
                ep.obs.extend_from_slice(rollout.current().observation(i));
                ep.achieved
                    .extend_from_slice(rollout.current().achieved_goal(i));
            }
            for _ in 0..t_max {
                let now = rollout.current();
                let policy = self.policy(&now.observation, &now.desired_goal, m, &mut act);
                if let Err(e) = policy {
                    self.act = act;
                    return Err(e);
                }
                for row in act.actions.chunks_exact_mut(ad) {
                    self.explore(row);
                }
                rollout.actions_mut().copy_from_slice(&act.actions);
                for (i, ep) in self.episodes[done..done + m].iter_mut().enumerate() {
                    ep.goals
                        .extend_from_slice(rollout.current().desired_goal(i));
                    ep.actions
                        .extend_from_slice(&act.actions[i * ad..(i + 1) * ad]);
                }
                let step = rollout.step(envs, Reset::Never)?;
                for (i, ep) in self.episodes[done..done + m].iter_mut().enumerate() {
                    ep.obs.extend_from_slice(step.next.observation(i));
                    ep.achieved.extend_from_slice(step.next.achieved_goal(i));
                    if step.terminated[i] && ep.actions.len() < t_max * ad {
                        self.act = act;
                        return Err(AgentError::EpisodeLength {
                            agent: V::NAME,
                            steps: t_max,
                        });
                    }
                }
                steps += m as u64;
            }
            done += m;
        }
        self.act = act;
        Ok(steps)
    }

    /// Stores the new episodes and updates the normaliser (with `normalize`) from
    /// transitions sampled (with relabelling) from them alone, as baselines does.
    fn store_episodes(&mut self, envs: &VecEnv) {
        self.recent.clear();
        for ep in &self.episodes {
            self.replay.store(ep, &mut self.rng);
            self.recent.store(ep, &mut self.rng);
        }
        if !self.config.normalize {
            return;
        }
        let n = self.spec.max_episode_steps * self.episodes.len();
        self.recent.sample(
            n,
            &self.config.her,
            envs.first(),
            &mut self.rng,
            &mut self.batch,
        );
        self.nets.o_norm.update(&self.batch.obs);
        self.nets.g_norm.update(&self.batch.goals);
    }

    /// One gradient step on a batch sampled from the episode replay buffer; its losses.
    fn train_batch(&mut self, envs: &VecEnv) -> Result<UpdateStats, AgentError> {
        self.replay.sample(
            self.config.transitions_per_update(),
            &self.config.her,
            envs.first(),
            &mut self.rng,
            &mut self.batch,
        );
        self.update_on_batch()
    }

    /// One gradient step on the sampled batch in `self.batch`; its losses.
    fn update_on_batch(&mut self) -> Result<UpdateStats, AgentError> {
        update_networks(
            &mut self.nets,
            &self.settings,
            &self.batch,
            &mut self.scratch,
        )
    }

    /// The `steps` schedule's end of a rollout: once more than `learning_starts` env steps
    /// have been taken in all, `gradient_steps` gradient steps in a row (as many as the
    /// rollout's env steps for `-1`), each on a fresh batch and followed by a target update;
    /// then a new rollout begins.
    fn train_after_rollout(&mut self, means: &mut UpdateMeans) -> Result<(), AgentError> {
        let collected = self.rollout_steps;
        self.rollout_steps = 0;
        self.rollout_episodes = 0;
        if self.steps_taken <= self.config.learning_starts as u64 {
            return Ok(());
        }
        for _ in 0..self.config.gradient_steps.after(collected) {
            self.transitions
                .sample(self.config.batch_size, &mut self.rng, &mut self.batch);
            means.add(&self.update_on_batch()?);
            self.nets.update_targets(self.config.polyak as f32);
        }
        Ok(())
    }
}

/// One gradient step of `nets` on `batch`.
fn update_networks(
    nets: &mut Networks,
    settings: &UpdateSettings,
    batch: &Transitions,
    scratch: &mut Scratch,
) -> Result<UpdateStats, AgentError> {
    nets.update(
        settings,
        &batch.obs,
        &batch.next_obs,
        &batch.goals,
        &batch.actions,
        &batch.rewards,
        scratch,
    )
    .map_err(AgentError::from)
}

/// The two epoch schedules.
impl<V: Variant> DdpgAgent<V> {
    /// Baselines: `cycles_per_epoch` cycles of rollout → store → `n_batches` updates → one
    /// target update.
    fn train_cycles(
        &mut self,
        envs: &mut VecEnv,
        plan: &EpochPlan,
        stats: &mut EpochStats,
        means: &mut UpdateMeans,
    ) -> Result<(), AgentError> {
        for _ in 0..self.config.cycles_per_epoch(plan.episodes) {
            stats.env_steps += self.rollout(envs)?;
            stats.episodes += self.episodes.len() as u64;
            self.store_episodes(envs);
            for _ in 0..self.config.n_batches {
                means.add(&self.train_batch(envs)?);
            }
            self.nets.update_targets(self.config.polyak as f32);
        }
        Ok(())
    }

    /// SB3: `episodes` episodes of exactly T steps on the first env, one step at a time;
    /// training after every rollout of `train_freq` steps (checked after each step) or
    /// episodes (checked after each episode).
    fn train_steps(
        &mut self,
        envs: &mut VecEnv,
        episodes: usize,
        stats: &mut EpochStats,
        means: &mut UpdateMeans,
    ) -> Result<(), AgentError> {
        let mut rollout = std::mem::take(&mut self.rollout);
        let mut act = std::mem::take(&mut self.act);
        let result = self.steps_into(envs, episodes, &mut rollout, &mut act, stats, means);
        self.rollout = rollout;
        self.act = act;
        result
    }

    fn steps_into(
        &mut self,
        envs: &mut VecEnv,
        episodes: usize,
        rollout: &mut Rollout,
        act: &mut ActScratch,
        stats: &mut EpochStats,
        means: &mut UpdateMeans,
    ) -> Result<(), AgentError> {
        let t_max = self.spec.max_episode_steps;
        let learning_starts = self.config.learning_starts as u64;
        let (train_freq, unit) = (
            self.config.train_freq.max(1) as u64,
            self.config.train_freq_unit,
        );
        for _ in 0..episodes {
            rollout.start(envs, 1)?;
            for t in 0..t_max {
                let now = rollout.current();
                if self.steps_taken < learning_starts {
                    self.warmup_action(&mut act.actions);
                } else {
                    self.policy(&now.observation, &now.desired_goal, 1, act)?;
                    self.explore(&mut act.actions);
                }
                act.obs_t.clear();
                act.obs_t.extend_from_slice(now.observation(0));
                act.goal_t.clear();
                act.goal_t.extend_from_slice(now.desired_goal(0));
                rollout.actions_mut().copy_from_slice(&act.actions);
                let step = rollout.step(envs, Reset::Never)?;
                if step.terminated[0] && t + 1 < t_max {
                    return Err(AgentError::EpisodeLength {
                        agent: V::NAME,
                        steps: t_max,
                    });
                }
                self.transitions.push(
                    &act.obs_t,
                    &act.goal_t,
                    &act.actions,
                    step.reward[0],
                    step.next.observation(0),
                );
                if self.config.normalize {
                    self.nets.o_norm.update(&act.obs_t);
                    self.nets.g_norm.update(&act.goal_t);
                }
                self.steps_taken += 1;
                self.rollout_steps += 1;
                stats.env_steps += 1;
                if unit == TrainFreqUnit::Step && self.rollout_steps == train_freq {
                    self.train_after_rollout(means)?;
                }
            }
            stats.episodes += 1;
            self.rollout_episodes += 1;
            if unit == TrainFreqUnit::Episode && self.rollout_episodes == train_freq {
                self.train_after_rollout(means)?;
            }
        }
        Ok(())
    }

    /// SB3's warm-up action: uniform in the task's action bounds (±max_u where a bound is
    /// not finite).
    fn warmup_action(&mut self, action: &mut Vec<f32>) {
        let max_u = self.settings.max_u;
        action.clear();
        for (&low, &high) in self.spec.action_low.iter().zip(&self.spec.action_high) {
            let (low, high) = if low.is_finite() && high.is_finite() && low <= high {
                (low, high)
            } else {
                (-max_u, max_u)
            };
            action.push(if high > low {
                self.rng.gen_range(low..=high)
            } else {
                low
            });
        }
    }
}

impl<V: Variant> Agent for DdpgAgent<V> {
    fn act(&mut self, obs: &Obs, mode: ActMode, action: &mut [f32]) -> Result<(), AgentError> {
        let mut act = std::mem::take(&mut self.act);
        let policy = self.policy(&obs.observation, &obs.desired_goal, 1, &mut act);
        let fits = act.actions.len() == action.len();
        if fits {
            action.copy_from_slice(&act.actions);
        }
        self.act = act;
        policy?;
        if !fits {
            return Err(AgentError::ActionBuffer {
                expected: self.spec.action_dim,
                got: action.len(),
            });
        }
        if mode == ActMode::Explore {
            self.explore(action);
        }
        Ok(())
    }

    fn train_epoch(
        &mut self,
        envs: &mut VecEnv,
        plan: &EpochPlan,
    ) -> Result<EpochStats, AgentError> {
        let mut stats = EpochStats::default();
        let mut means = UpdateMeans::default();
        match self.config.schedule {
            Schedule::Cycles => self.train_cycles(envs, plan, &mut stats, &mut means)?,
            Schedule::Steps => self.train_steps(envs, plan.episodes, &mut stats, &mut means)?,
        }
        stats.gradient_steps = means.updates;
        stats.diagnostics = means.named();
        Ok(stats)
    }

    fn save(&self, path: &Path) -> Result<(), AgentError> {
        let saved = SavedAgent::<V> {
            format: SAVE_FORMAT.into(),
            agent_type: V::NAME.into(),
            gadrl_version: gadrl_core::VERSION.into(),
            config: self.config.clone(),
            spec: self.spec.clone(),
            actor: self.nets.actor.snapshot(),
            critic: self.nets.critic.snapshot(),
            actor_target: self.nets.actor_target.snapshot(),
            critic_target: self.nets.critic_target.snapshot(),
            o_norm: self.nets.o_norm.snapshot(),
            g_norm: self.nets.g_norm.snapshot(),
        };
        write_saved_agent(path, &saved)
    }

    fn load(&mut self, path: &Path) -> Result<(), AgentError> {
        let saved: SavedAgent<V> = read_saved_agent(path, SAVE_FORMAT, V::NAME)?;
        let unfit = |reason: String| AgentError::SavedAgent {
            path: path.to_path_buf(),
            reason,
        };
        let dims = |s: &EnvSpec| (s.obs_dim, s.goal_dim, s.action_dim);
        if dims(&saved.spec) != dims(&self.spec) {
            return Err(unfit(format!(
                "saved for (obs, goal, action) = {:?}, this task has {:?}",
                dims(&saved.spec),
                dims(&self.spec)
            )));
        }
        let shape = |e: gadrl_nn::NnError| unfit(e.to_string());
        let mut fresh = Self::build(saved.config.check(&self.spec)?, 0);
        fresh.nets.actor.restore(&saved.actor).map_err(shape)?;
        fresh.nets.critic.restore(&saved.critic).map_err(shape)?;
        fresh
            .nets
            .actor_target
            .restore(&saved.actor_target)
            .map_err(shape)?;
        fresh
            .nets
            .critic_target
            .restore(&saved.critic_target)
            .map_err(shape)?;
        fresh.nets.o_norm.restore(&saved.o_norm).map_err(shape)?;
        fresh.nets.g_norm.restore(&saved.g_norm).map_err(shape)?;
        *self = fresh;
        Ok(())
    }
}

/// Registers `DdpgConfig<$variant>` as the agent type `$name` (typetag needs a literal).
macro_rules! register_agent_type {
    ($name:literal, $variant:ty) => {
        #[typetag::serde(name = $name)]
        impl AgentConfig for DdpgConfig<$variant> {
            fn build(&self, spec: &EnvSpec, seed: u64) -> Result<Box<dyn Agent>, AgentError> {
                Ok(Box::new(DdpgAgent::build(self.check(spec)?, seed)))
            }
            fn n_envs(&self) -> usize {
                DdpgConfig::n_envs(self)
            }
            fn workers(&self) -> usize {
                self.workers
            }
            fn diagnostic_names(&self) -> Vec<&'static str> {
                DIAGNOSTICS.to_vec()
            }
            fn validate(&self) -> Result<(), ConfigError> {
                DdpgConfig::validate(self)
            }
            fn validate_for(&self, spec: &EnvSpec) -> Result<(), ConfigError> {
                self.check(spec).map(drop)
            }
        }
    };
}

register_agent_type!("ddpg_her", WithHer);
register_agent_type!("ddpg", NoHer);
