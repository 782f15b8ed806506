//! One DDPG gradient step on a sampled batch, read top to bottom: critic target, critic
//! loss, actor loss, both Adam steps (gradients of both computed before either is applied,
//! as baselines does).

use gadrl_nn::{heads, Adam, Mlp, Normalizer};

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
    /// Targets are clipped to [−clip_return, 0].
    pub clip_return: f32,
    /// Action scale.
    pub max_u: f32,
    /// Weight of the action penalty.
    pub action_l2: f32,
}

/// What an update reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UpdateStats {
    /// Mean squared TD error before the step.
    pub critic_loss: f32,
    /// −mean Q(o, g, π) + action penalty before the step.
    pub actor_loss: f32,
}

/// Scratch buffers reused across updates.
#[derive(Debug, Clone, Default)]
pub struct Scratch {
    o_n: Vec<f32>,
    o2_n: Vec<f32>,
    g_n: Vec<f32>,
    actor_grads: Vec<Vec<f32>>,
    critic_grads: Vec<Vec<f32>>,
}

/// Packs row-wise `[a_i, b_i, …]` from blocks of the given widths.
pub fn pack_rows(blocks: &[(&[f32], usize)], rows: usize) -> Vec<f32> {
    let width: usize = blocks.iter().map(|b| b.1).sum();
    let mut out = Vec::with_capacity(rows * width);
    for r in 0..rows {
        for &(data, w) in blocks {
            out.extend_from_slice(&data[r * w..(r + 1) * w]);
        }
    }
    out
}

/// The clipped critic target `clip(r + γ·q', −clip_return, 0)` (no terminal mask: the
/// tasks never terminate early).
pub fn critic_target(reward: f32, next_q: f32, s: &UpdateSettings) -> f32 {
    (reward + s.gamma * next_q).clamp(-s.clip_return, 0.0)
}

impl Networks {
    /// Critic targets `y = clip(r + γ·Q'(o', g, π'(o', g)), −clip_return, 0)` from
    /// normalised next observations and goals; the critic sees actions scaled by 1/max_u,
    /// so π'/max_u = tanh(·).
    pub fn critic_targets(
        &self,
        s: &UpdateSettings,
        next_obs_n: &[f32],
        goals_n: &[f32],
        rewards: &[f32],
    ) -> Result<Vec<f32>, gadrl_nn::NnError> {
        let n = rewards.len();
        let (od, gd) = (self.o_norm.dim(), self.g_norm.dim());
        let ad = self.actor.output_dim();
        let x2 = pack_rows(&[(next_obs_n, od), (goals_n, gd)], n);
        let u2 = heads::deterministic_action(&self.actor_target, &x2, n, 1.0)?;
        let xq2 = pack_rows(&[(&u2, ad), (next_obs_n, od), (goals_n, gd)], n);
        let q2 = heads::forward(&self.critic_target, &xq2, n)?;
        Ok(rewards
            .iter()
            .zip(&q2)
            .map(|(&r, &q)| critic_target(r, q, s))
            .collect())
    }

    /// One gradient step of critic and actor on a batch (observations, next observations,
    /// goals, actions, rewards, packed). Fails with the quantity that became non-finite.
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
    ) -> Result<UpdateStats, String> {
        let n = rewards.len();
        let (od, gd) = (self.o_norm.dim(), self.g_norm.dim());
        let ad = actions.len() / n.max(1);
        let shape = |e: gadrl_nn::NnError| e.to_string();

        // Normalised inputs.
        scratch.o_n.resize(obs.len(), 0.0);
        scratch.o2_n.resize(next_obs.len(), 0.0);
        scratch.g_n.resize(goals.len(), 0.0);
        self.o_norm.normalize_into(obs, &mut scratch.o_n);
        self.o_norm.normalize_into(next_obs, &mut scratch.o2_n);
        self.g_norm.normalize_into(goals, &mut scratch.g_n);

        let y = self
            .critic_targets(s, &scratch.o2_n, &scratch.g_n, rewards)
            .map_err(shape)?;
        if y.iter().any(|v| !v.is_finite()) {
            return Err("critic target is not finite".into());
        }

        if scratch.critic_grads.is_empty() {
            scratch.critic_grads = self.critic.zeros_like_params();
            scratch.actor_grads = self.actor.zeros_like_params();
        }

        // Critic loss: mean (Q(o, g, u/max_u) − y)².
        let u_scaled: Vec<f32> = actions.iter().map(|a| a / s.max_u).collect();
        let xq = pack_rows(
            &[(&u_scaled, ad), (&scratch.o_n, od), (&scratch.g_n, gd)],
            n,
        );
        let critic_loss =
            heads::squared_error_gradients(&self.critic, &xq, &y, n, &mut scratch.critic_grads)
                .map_err(shape)?;

        // Actor loss: −mean Q(o, g, π(o, g)) + action_l2·mean((π/max_u)²).
        let xa = pack_rows(&[(&scratch.o_n, od), (&scratch.g_n, gd)], n);
        let actor_loss = heads::policy_gradients(
            &self.actor,
            &self.critic,
            &xa,
            n,
            s.action_l2,
            &mut scratch.actor_grads,
        )
        .map_err(shape)?;

        if !critic_loss.is_finite() || !actor_loss.is_finite() {
            return Err(format!(
                "losses not finite (critic {critic_loss}, actor {actor_loss})"
            ));
        }
        let finite = |g: &[Vec<f32>]| g.iter().flatten().all(|x| x.is_finite());
        if !finite(&scratch.critic_grads) || !finite(&scratch.actor_grads) {
            return Err("gradients not finite".into());
        }

        // Both Adam steps, from gradients taken before either network changed.
        let (critic, adam, g) = (
            &mut self.critic,
            &mut self.critic_adam,
            &scratch.critic_grads,
        );
        critic.update_params(|p| adam.step(p, g));
        let (actor, adam, g) = (&mut self.actor, &mut self.actor_adam, &scratch.actor_grads);
        actor.update_params(|p| adam.step(p, g));
        if !self.critic.is_finite() || !self.actor.is_finite() {
            return Err("weights not finite after the Adam step".into());
        }
        Ok(UpdateStats {
            critic_loss,
            actor_loss,
        })
    }

    /// `target ← polyak·target + (1 − polyak)·main` for actor and critic.
    pub fn update_targets(&mut self, polyak: f32) {
        self.actor_target.polyak_update(&self.actor, polyak);
        self.critic_target.polyak_update(&self.critic, polyak);
    }
}
