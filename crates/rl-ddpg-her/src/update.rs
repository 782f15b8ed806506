//! One DDPG gradient step on a sampled batch, read top to bottom: critic target, critic
//! loss, actor loss, both Adam steps — in one of two orders ([`UpdateOrder`]): both
//! gradients computed before either is applied, as baselines does, or the critic stepped
//! first and the actor's gradient taken through the updated critic, as Stable-Baselines3
//! does.

use gadrl_core::AgentError;
use gadrl_nn::{
    heads, join_halves, pack_rows_into, Adam, AdamSettings, HalvesWorkspace, HeadWorkspace, Mlp,
    Normalizer,
};

use crate::config::UpdateOrder;

/// Why an update failed: a quantity became non-finite (the run diverged), or the networks
/// were given inputs of the wrong shape.
#[derive(Debug, thiserror::Error)]
pub enum UpdateError {
    /// A loss is NaN or infinite.
    #[error("losses not finite (critic {critic}, actor {actor})")]
    Losses {
        /// The critic's loss.
        critic: f32,
        /// The actor's loss (NaN when the critic's failed first under
        /// [`UpdateOrder::CriticFirst`], which then does not compute it).
        actor: f32,
    },
    /// A critic target is NaN or infinite.
    #[error("critic target is not finite")]
    Target,
    /// A weight is NaN or infinite after the Adam step (a non-finite gradient).
    #[error("weights not finite after the Adam step")]
    Weights,
    /// Inputs of the wrong shape.
    #[error(transparent)]
    Shape(#[from] gadrl_nn::NnError),
}

impl From<UpdateError> for AgentError {
    fn from(e: UpdateError) -> Self {
        match e {
            UpdateError::Shape(e) => AgentError::Internal(Box::new(e)),
            diverged => AgentError::Diverged(diverged.to_string()),
        }
    }
}

/// The networks and optimiser states one update changes or reads.
pub struct Networks {
    /// π(o, g): `[o_n, g_n] → pre-activation`; the action is `max_u·tanh(·)`.
    pub actor: Mlp,
    /// Q(o, g, u): `[u/max_u, o_n, g_n] → 1`.
    pub critic: Mlp,
    /// Target actor.
    pub actor_target: Mlp,
    /// Target critic.
    pub critic_target: Mlp,
    /// Adam of the actor.
    pub actor_adam: Adam,
    /// Adam of the critic.
    pub critic_adam: Adam,
    /// Observation normaliser.
    pub o_norm: Normalizer,
    /// Goal normaliser.
    pub g_norm: Normalizer,
}

/// The scalars of one update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UpdateSettings {
    /// Discount.
    pub gamma: f32,
    /// Whether targets are clipped to [−clip_return, 0].
    pub clip_target: bool,
    /// The lower bound of the target clip.
    pub clip_return: f32,
    /// Action scale.
    pub max_u: f32,
    /// Weight of the action penalty.
    pub action_l2: f32,
    /// Whether the actor's gradient goes through the critic before or after its step.
    pub order: UpdateOrder,
}

/// What an update reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UpdateStats {
    /// Mean squared TD error before the step.
    pub critic_loss: f32,
    /// −mean Q(o, g, π) + action penalty before the actor's step (through the critic
    /// before its step under [`UpdateOrder::Simultaneous`], after it under
    /// [`UpdateOrder::CriticFirst`]).
    pub actor_loss: f32,
    /// Mean Q(o, g, u) of the batch's transitions before the step.
    pub q_mean: f32,
}

impl UpdateStats {
    /// The names an epoch reports these under, in the order of [`UpdateStats::values`].
    pub const NAMES: [&'static str; 3] = ["critic_loss", "actor_loss", "q_mean"];

    /// The values, in the order of [`UpdateStats::NAMES`].
    pub fn values(&self) -> [f32; 3] {
        [self.critic_loss, self.actor_loss, self.q_mean]
    }
}

/// Scratch buffers reused across updates: the normalised batch, and one part for each of
/// the two gradient computations, which may run side by side (simultaneous order) or one
/// after the other (critic first).
#[derive(Debug, Default)]
pub struct Scratch {
    o_n: Vec<f32>,
    o2_n: Vec<f32>,
    g_n: Vec<f32>,
    critic: CriticScratch,
    actor: ActorScratch,
    /// The network workspaces of the two gradient computations side by side.
    halves: HalvesWorkspace,
    /// The network workspace of the two computations one after the other.
    sequential: HeadWorkspace,
}

/// The critic gradient's buffers (targets included).
#[derive(Debug, Default)]
struct CriticScratch {
    grads: Vec<Vec<f32>>,
    actor_in: Vec<f32>,
    critic_in: Vec<f32>,
    actions: Vec<f32>,
    values: Vec<f32>,
    targets: Vec<f32>,
    /// Mean Q of the last batch, read off the critic's forward pass.
    q_mean: f32,
}

/// The actor gradient's buffers.
#[derive(Debug, Default)]
struct ActorScratch {
    grads: Vec<Vec<f32>>,
    actor_in: Vec<f32>,
}

/// One update's batch: normalised observations, next observations and goals, raw actions
/// and rewards.
struct Batch<'a> {
    o_n: &'a [f32],
    o2_n: &'a [f32],
    g_n: &'a [f32],
    actions: &'a [f32],
    rewards: &'a [f32],
}

/// The critic target `r + γ·q'`, clipped to [−clip_return, 0] when `clip_target` (no
/// terminal mask: the tasks never terminate early; an episode cut at T is not terminal).
pub fn critic_target(reward: f32, next_q: f32, s: &UpdateSettings) -> f32 {
    let y = reward + s.gamma * next_q;
    if s.clip_target {
        y.clamp(-s.clip_return, 0.0)
    } else {
        y
    }
}

impl Networks {
    /// Fresh networks around `actor` and `critic`: targets equal to them, Adam at the given
    /// learning rates with no step taken.
    pub fn new(
        actor: Mlp,
        critic: Mlp,
        (actor_lr, critic_lr): (f64, f64),
        o_norm: Normalizer,
        g_norm: Normalizer,
    ) -> Self {
        Self {
            actor_adam: Adam::new(AdamSettings::with_lr(actor_lr), &actor.param_sizes()),
            critic_adam: Adam::new(AdamSettings::with_lr(critic_lr), &critic.param_sizes()),
            actor_target: actor.clone(),
            critic_target: critic.clone(),
            actor,
            critic,
            o_norm,
            g_norm,
        }
    }

    /// Critic targets `y = r + γ·Q'(o', g, π'(o', g))` (clipped per [`critic_target`]) from
    /// normalised next observations and goals; the critic sees actions scaled by 1/max_u,
    /// so π'/max_u = tanh(·).
    pub fn critic_targets(
        &self,
        s: &UpdateSettings,
        next_obs_n: &[f32],
        goals_n: &[f32],
        rewards: &[f32],
    ) -> Result<Vec<f32>, gadrl_nn::NnError> {
        let mut scratch = CriticScratch::default();
        let mut heads = HeadWorkspace::default();
        self.critic_targets_into(s, next_obs_n, goals_n, rewards, &mut scratch, &mut heads)?;
        Ok(scratch.targets)
    }

    fn critic_targets_into(
        &self,
        s: &UpdateSettings,
        next_obs_n: &[f32],
        goals_n: &[f32],
        rewards: &[f32],
        sc: &mut CriticScratch,
        hw: &mut HeadWorkspace,
    ) -> Result<(), gadrl_nn::NnError> {
        let n = rewards.len();
        let (od, gd) = (self.o_norm.dim(), self.g_norm.dim());
        let ad = self.actor.output_dim();
        pack_rows_into(&mut sc.actor_in, &[(next_obs_n, od), (goals_n, gd)], n);
        heads::deterministic_action_into(
            &self.actor_target,
            &sc.actor_in,
            n,
            1.0,
            &mut sc.actions,
            hw,
        )?;
        let blocks = [(&sc.actions[..], ad), (next_obs_n, od), (goals_n, gd)];
        pack_rows_into(&mut sc.critic_in, &blocks, n);
        heads::forward_into(&self.critic_target, &sc.critic_in, n, &mut sc.values, hw)?;
        sc.targets.clear();
        sc.targets.extend(
            rewards
                .iter()
                .zip(&sc.values)
                .map(|(&r, &q)| critic_target(r, q, s)),
        );
        Ok(())
    }

    /// One gradient step of critic and actor on a batch (observations, next observations,
    /// goals, actions, rewards, packed), in the order of `s.order`. Fails with the quantity
    /// that became non-finite.
    ///
    /// [`UpdateOrder::Simultaneous`]: the two gradients are independent (both read the
    /// networks before either changes), so they are computed side by side
    /// ([`gadrl_nn::join_halves`]): on an idle second core a lone training run updates
    /// faster; inside a busy pool (parallel evaluations) the actor's half is not stolen and
    /// runs after the critic's on the calling thread, in the same workspace. The numbers do
    /// not depend on which. [`UpdateOrder::CriticFirst`]: the critic's gradient and Adam
    /// step, then the actor's gradient through the stepped critic and its Adam step.
    #[allow(clippy::too_many_arguments)]
    pub fn update(
        &mut self,
        s: &UpdateSettings,
        obs: &[f32],
        next_obs: &[f32],
        goals: &[f32],
        actions: &[f32],
        rewards: &[f32],
        scratch: &mut Scratch,
    ) -> Result<UpdateStats, UpdateError> {
        // Normalised inputs.
        scratch.o_n.resize(obs.len(), 0.0);
        scratch.o2_n.resize(next_obs.len(), 0.0);
        scratch.g_n.resize(goals.len(), 0.0);
        self.o_norm.normalize_into(obs, &mut scratch.o_n);
        self.o_norm.normalize_into(next_obs, &mut scratch.o2_n);
        self.g_norm.normalize_into(goals, &mut scratch.g_n);

        let Scratch {
            o_n,
            o2_n,
            g_n,
            critic,
            actor,
            halves,
            sequential,
        } = scratch;
        let batch = Batch {
            o_n,
            o2_n,
            g_n,
            actions,
            rewards,
        };
        if s.order == UpdateOrder::CriticFirst {
            return self.update_critic_first(s, &batch, critic, actor, sequential);
        }
        let nets = &*self;
        // The critic's and the actor's gradients, side by side when a second thread is free.
        let (critic_loss, actor_loss) = join_halves(
            halves,
            |hw| {
                let loss = nets.critic_gradients(s, &batch, critic, hw);
                critic.q_mean = hw.first_output_mean();
                loss
            },
            |hw| nets.actor_gradients(s, &batch, actor, hw),
        );
        let (critic_loss, actor_loss) = (critic_loss?, actor_loss?);
        if !critic_loss.is_finite() || !actor_loss.is_finite() {
            return Err(UpdateError::Losses {
                critic: critic_loss,
                actor: actor_loss,
            });
        }

        // Both Adam steps, from gradients taken before either network changed.
        let (net, adam, g) = (&mut self.critic, &mut self.critic_adam, &critic.grads);
        net.update_params(|p| adam.step(p, g));
        let (net, adam, g) = (&mut self.actor, &mut self.actor_adam, &actor.grads);
        net.update_params(|p| adam.step(p, g));
        if !self.critic.is_finite() || !self.actor.is_finite() {
            // A non-finite gradient with finite losses shows up here, one step later.
            return Err(UpdateError::Weights);
        }
        Ok(UpdateStats {
            critic_loss,
            actor_loss,
            q_mean: critic.q_mean,
        })
    }

    /// [`UpdateOrder::CriticFirst`]: the critic's gradient and Adam step, then the actor's
    /// gradient through the stepped critic and the actor's Adam step.
    fn update_critic_first(
        &mut self,
        s: &UpdateSettings,
        batch: &Batch<'_>,
        critic: &mut CriticScratch,
        actor: &mut ActorScratch,
        hw: &mut HeadWorkspace,
    ) -> Result<UpdateStats, UpdateError> {
        let critic_loss = self.critic_gradients(s, batch, critic, hw)?;
        critic.q_mean = hw.first_output_mean();
        if !critic_loss.is_finite() {
            return Err(UpdateError::Losses {
                critic: critic_loss,
                actor: f32::NAN,
            });
        }
        let (net, adam, g) = (&mut self.critic, &mut self.critic_adam, &critic.grads);
        net.update_params(|p| adam.step(p, g));
        if !self.critic.is_finite() {
            return Err(UpdateError::Weights);
        }
        // Through the critic as it is now, after its step.
        let actor_loss = self.actor_gradients(s, batch, actor, hw)?;
        if !actor_loss.is_finite() {
            return Err(UpdateError::Losses {
                critic: critic_loss,
                actor: actor_loss,
            });
        }
        let (net, adam, g) = (&mut self.actor, &mut self.actor_adam, &actor.grads);
        net.update_params(|p| adam.step(p, g));
        if !self.actor.is_finite() {
            return Err(UpdateError::Weights);
        }
        Ok(UpdateStats {
            critic_loss,
            actor_loss,
            q_mean: critic.q_mean,
        })
    }

    /// Critic targets, then the gradient of the critic loss mean (Q(o, g, u/max_u) − y)²
    /// into `sc.grads`; returns the loss.
    fn critic_gradients(
        &self,
        s: &UpdateSettings,
        b: &Batch<'_>,
        sc: &mut CriticScratch,
        hw: &mut HeadWorkspace,
    ) -> Result<f32, UpdateError> {
        let n = b.rewards.len();
        let (od, gd) = (self.o_norm.dim(), self.g_norm.dim());
        let ad = b.actions.len() / n.max(1);
        self.critic_targets_into(s, b.o2_n, b.g_n, b.rewards, sc, hw)?;
        if sc.targets.iter().any(|v| !v.is_finite()) {
            return Err(UpdateError::Target);
        }
        if sc.grads.is_empty() {
            sc.grads = self.critic.zeros_like_params();
        }
        sc.actions.clear();
        sc.actions.extend(b.actions.iter().map(|a| a / s.max_u));
        let blocks = [(&sc.actions[..], ad), (b.o_n, od), (b.g_n, gd)];
        pack_rows_into(&mut sc.critic_in, &blocks, n);
        heads::squared_error_gradients(
            &self.critic,
            &sc.critic_in,
            &sc.targets,
            n,
            &mut sc.grads,
            hw,
        )
        .map_err(UpdateError::from)
    }

    /// The gradient of the actor loss −mean Q(o, g, π(o, g)) + action_l2·mean((π/max_u)²)
    /// into `sc.grads`; returns the loss.
    fn actor_gradients(
        &self,
        s: &UpdateSettings,
        b: &Batch<'_>,
        sc: &mut ActorScratch,
        heads: &mut HeadWorkspace,
    ) -> Result<f32, UpdateError> {
        let n = b.rewards.len();
        let (od, gd) = (self.o_norm.dim(), self.g_norm.dim());
        if sc.grads.is_empty() {
            sc.grads = self.actor.zeros_like_params();
        }
        pack_rows_into(&mut sc.actor_in, &[(b.o_n, od), (b.g_n, gd)], n);
        heads::policy_gradients(
            &self.actor,
            &self.critic,
            &sc.actor_in,
            n,
            s.action_l2,
            &mut sc.grads,
            heads,
        )
        .map_err(UpdateError::from)
    }

    /// `target ← polyak·target + (1 − polyak)·main` for actor and critic.
    pub fn update_targets(&mut self, polyak: f32) {
        self.actor_target.polyak_update(&self.actor, polyak);
        self.critic_target.polyak_update(&self.critic, polyak);
    }
}
