//! One DDPG gradient step on a sampled batch, read top to bottom: critic target, critic
//! loss, actor loss, both Adam steps (gradients of both computed before either is applied,
//! as baselines does).

use gadrl_nn::{heads, Adam, HeadWorkspace, Mlp, Normalizer};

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
    actor_in: Vec<f32>,
    critic_in: Vec<f32>,
    actions: Vec<f32>,
    values: Vec<f32>,
    targets: Vec<f32>,
    heads: HeadWorkspace,
}

/// Packs row-wise `[a_i, b_i, …]` from blocks of the given widths.
pub fn pack_rows(blocks: &[(&[f32], usize)], rows: usize) -> Vec<f32> {
    let mut out = Vec::new();
    pack_rows_into(&mut out, blocks, rows);
    out
}

/// [`pack_rows`] into `out`, reusing its allocation.
pub fn pack_rows_into(out: &mut Vec<f32>, blocks: &[(&[f32], usize)], rows: usize) {
    out.clear();
    for r in 0..rows {
        for &(data, w) in blocks {
            out.extend_from_slice(&data[r * w..(r + 1) * w]);
        }
    }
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
        let mut scratch = Scratch::default();
        self.critic_targets_into(s, next_obs_n, goals_n, rewards, &mut scratch)?;
        Ok(scratch.targets)
    }

    fn critic_targets_into(
        &self,
        s: &UpdateSettings,
        next_obs_n: &[f32],
        goals_n: &[f32],
        rewards: &[f32],
        sc: &mut Scratch,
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
            &mut sc.heads,
        )?;
        let blocks = [(&sc.actions[..], ad), (next_obs_n, od), (goals_n, gd)];
        pack_rows_into(&mut sc.critic_in, &blocks, n);
        heads::forward_into(
            &self.critic_target,
            &sc.critic_in,
            n,
            &mut sc.values,
            &mut sc.heads,
        )?;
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

        let (o2_n, g_n) = (
            std::mem::take(&mut scratch.o2_n),
            std::mem::take(&mut scratch.g_n),
        );
        let targets = self.critic_targets_into(s, &o2_n, &g_n, rewards, scratch);
        (scratch.o2_n, scratch.g_n) = (o2_n, g_n);
        targets.map_err(shape)?;
        if scratch.targets.iter().any(|v| !v.is_finite()) {
            return Err("critic target is not finite".into());
        }

        if scratch.critic_grads.is_empty() {
            scratch.critic_grads = self.critic.zeros_like_params();
            scratch.actor_grads = self.actor.zeros_like_params();
        }

        // Critic loss: mean (Q(o, g, u/max_u) − y)².
        scratch.actions.clear();
        scratch.actions.extend(actions.iter().map(|a| a / s.max_u));
        let blocks = [
            (&scratch.actions[..], ad),
            (&scratch.o_n[..], od),
            (&scratch.g_n[..], gd),
        ];
        pack_rows_into(&mut scratch.critic_in, &blocks, n);
        let critic_loss = heads::squared_error_gradients(
            &self.critic,
            &scratch.critic_in,
            &scratch.targets,
            n,
            &mut scratch.critic_grads,
            &mut scratch.heads,
        )
        .map_err(shape)?;

        // Actor loss: −mean Q(o, g, π(o, g)) + action_l2·mean((π/max_u)²).
        pack_rows_into(
            &mut scratch.actor_in,
            &[(&scratch.o_n, od), (&scratch.g_n, gd)],
            n,
        );
        let actor_loss = heads::policy_gradients(
            &self.actor,
            &self.critic,
            &scratch.actor_in,
            n,
            s.action_l2,
            &mut scratch.actor_grads,
            &mut scratch.heads,
        )
        .map_err(shape)?;

        if !critic_loss.is_finite() || !actor_loss.is_finite() {
            return Err(format!(
                "losses not finite (critic {critic_loss}, actor {actor_loss})"
            ));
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
            // A non-finite gradient with finite losses shows up here, one step later.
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
