//! The on-policy rollout PPO and A2C share: `n_steps` steps of every env, acting with the
//! sampled Gaussian policy, stored with their log-probabilities and values, then generalised
//! advantages ([`gadrl_core::gae`]) with a value bootstrap at time limits — what
//! Stable-Baselines3's `RolloutBuffer` and `collect_rollouts` do. The rollout runs through
//! episode ends (ended envs are reset at once) and is carried across epochs.

use gadrl_core::{gae, AgentError, GaeStep, Reset, Rollout, VecEnv};
use rand::Rng;

use crate::{pack_rows_into, ActorCritic, ActorCriticWorkspace};

/// The stored steps of one rollout, step-major: sample `t·n_envs + e` is env `e`'s step `t`.
#[derive(Debug, Clone, Default)]
pub struct OnPolicyBuffer {
    /// Steps per env that fill the buffer.
    pub n_steps: usize,
    /// Envs stepped together.
    pub n_envs: usize,
    /// Network input width (observation + goal).
    pub input_dim: usize,
    /// Action width.
    pub action_dim: usize,
    /// Steps per env stored so far.
    pub len: usize,
    /// Network inputs `[observation, desired goal]`, one row per sample.
    pub inputs: Vec<f32>,
    /// The sampled (unclipped) actions.
    pub actions: Vec<f32>,
    /// Their log-probabilities under the policy that acted.
    pub log_probs: Vec<f32>,
    /// V(s) of the state each step left.
    pub values: Vec<f32>,
    /// Rewards.
    pub rewards: Vec<f32>,
    /// The value the step reached, for GAE: 0 after termination, V(final observation) after
    /// a time limit, otherwise filled in by [`OnPolicyRollout::finish`].
    next_values: Vec<f32>,
    /// Whether the step ended its episode.
    ends: Vec<bool>,
    /// Advantages, after [`OnPolicyRollout::finish`].
    pub advantages: Vec<f32>,
    /// Value targets (advantage + value), after [`OnPolicyRollout::finish`].
    pub returns: Vec<f32>,
    gae_steps: Vec<GaeStep>,
    env_advantages: Vec<f32>,
    env_returns: Vec<f32>,
}

impl OnPolicyBuffer {
    /// Samples stored.
    pub fn samples(&self) -> usize {
        self.len * self.n_envs
    }

    /// Whether `n_steps` steps of every env are stored.
    pub fn is_full(&self) -> bool {
        self.len >= self.n_steps
    }

    fn clear(&mut self) {
        self.len = 0;
        for v in [
            &mut self.inputs,
            &mut self.actions,
            &mut self.log_probs,
            &mut self.values,
            &mut self.rewards,
            &mut self.next_values,
        ] {
            v.clear();
        }
        self.ends.clear();
    }

    /// The fraction of the returns' variance the values explain, `1 − Var(R − V)/Var(R)`
    /// (Stable-Baselines3's `explained_variance`; NaN when the returns do not vary).
    pub fn explained_variance(&self) -> f64 {
        let var = |x: &mut dyn Iterator<Item = f64>| {
            let v: Vec<f64> = x.collect();
            let n = v.len().max(1) as f64;
            let mean = v.iter().sum::<f64>() / n;
            v.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / n
        };
        let var_r = var(&mut self.returns.iter().map(|&r| f64::from(r)));
        let var_d = var(&mut self
            .returns
            .iter()
            .zip(&self.values)
            .map(|(&r, &v)| f64::from(r - v)));
        if var_r == 0.0 {
            f64::NAN
        } else {
            1.0 - var_d / var_r
        }
    }
}

/// Episodes that ended during some steps of a rollout.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Collected {
    /// Env steps taken.
    pub env_steps: u64,
    /// Episodes that ended.
    pub episodes: u64,
}

/// The rollout state an on-policy agent carries across epochs.
#[derive(Debug, Clone, Default)]
pub struct OnPolicyRollout {
    rollout: Rollout,
    /// The stored steps.
    pub buffer: OnPolicyBuffer,
    ws: ActorCriticWorkspace,
    input: Vec<f32>,
    actions: Vec<f32>,
    log_probs: Vec<f32>,
}

impl OnPolicyRollout {
    /// A rollout of `n_steps` per env over `n_envs` envs for networks of these widths.
    pub fn new(n_steps: usize, n_envs: usize, input_dim: usize, action_dim: usize) -> Self {
        Self {
            buffer: OnPolicyBuffer {
                n_steps,
                n_envs,
                input_dim,
                action_dim,
                ..OnPolicyBuffer::default()
            },
            ..Self::default()
        }
    }

    fn pack(input: &mut Vec<f32>, obs: &gadrl_core::ObsBatch) {
        let blocks = [
            (&obs.observation[..], obs.obs_dim),
            (&obs.desired_goal[..], obs.goal_dim),
        ];
        pack_rows_into(input, &blocks, obs.rows);
    }

    /// One step of every env with actions sampled from `ac`, stored. Starts the rollout
    /// (resets the envs) on first use. Episodes that end are reset at once; a time limit's
    /// final observation is valued for the bootstrap.
    pub fn step(
        &mut self,
        ac: &ActorCritic,
        envs: &mut VecEnv,
        rng: &mut impl Rng,
    ) -> Result<Collected, AgentError> {
        let n = self.buffer.n_envs;
        if !self.rollout.is_started() {
            self.rollout.start(envs, n)?;
        }
        let internal = |e: crate::NnError| AgentError::Internal(Box::new(e));
        Self::pack(&mut self.input, self.rollout.current());
        ac.forward(&self.input, n, &mut self.ws).map_err(internal)?;
        ac.actions_into(&self.ws, true, rng, &mut self.actions, &mut self.log_probs);
        let b = &mut self.buffer;
        b.inputs.extend_from_slice(&self.input);
        b.actions.extend_from_slice(&self.actions);
        b.log_probs.extend_from_slice(&self.log_probs);
        b.values.extend_from_slice(self.ws.values());
        // The env clips the action to its bounds; the sample is stored unclipped.
        self.rollout.actions_mut().copy_from_slice(&self.actions);
        let step = self.rollout.step(envs, Reset::Done)?;
        let mut episodes = 0;
        let mut truncated_rows = false;
        for e in 0..n {
            b.rewards.push(step.reward[e]);
            b.ends.push(step.done(e));
            b.next_values.push(0.0);
            episodes += u64::from(step.done(e));
            truncated_rows |= step.truncated[e] && !step.terminated[e];
        }
        if truncated_rows {
            // V(final observation) of the rows a time limit ended.
            Self::pack(&mut self.input, &step.next);
            ac.forward(&self.input, n, &mut self.ws).map_err(internal)?;
            let base = b.len * n;
            for e in 0..n {
                if step.truncated[e] && !step.terminated[e] {
                    b.next_values[base + e] = self.ws.values()[e];
                }
            }
        }
        b.len += 1;
        Ok(Collected {
            env_steps: n as u64,
            episodes,
        })
    }

    /// Completes the stored rollout: next values from the following step (or, for the last,
    /// V of the current observations), then per-env GAE into the buffer's advantages and
    /// returns.
    pub fn finish(&mut self, ac: &ActorCritic, gamma: f32, lambda: f32) -> Result<(), AgentError> {
        let n = self.buffer.n_envs;
        Self::pack(&mut self.input, self.rollout.current());
        ac.forward(&self.input, n, &mut self.ws)
            .map_err(|e| AgentError::Internal(Box::new(e)))?;
        let b = &mut self.buffer;
        let steps = b.len;
        b.advantages.clear();
        b.advantages.resize(steps * n, 0.0);
        b.returns.clear();
        b.returns.resize(steps * n, 0.0);
        for e in 0..n {
            b.gae_steps.clear();
            for t in 0..steps {
                let i = t * n + e;
                let next_value = if b.ends[i] {
                    b.next_values[i]
                } else if t + 1 < steps {
                    b.values[i + n]
                } else {
                    self.ws.values()[e]
                };
                b.gae_steps.push(GaeStep {
                    reward: b.rewards[i],
                    value: b.values[i],
                    next_value,
                    episode_end: b.ends[i],
                });
            }
            gae(
                &b.gae_steps,
                gamma,
                lambda,
                &mut b.env_advantages,
                &mut b.env_returns,
            );
            for t in 0..steps {
                b.advantages[t * n + e] = b.env_advantages[t];
                b.returns[t * n + e] = b.env_returns[t];
            }
        }
        Ok(())
    }

    /// Empties the buffer for the next rollout (the envs' episodes go on).
    pub fn clear(&mut self) {
        self.buffer.clear();
    }
}

impl OnPolicyBuffer {
    /// A full buffer of standard-normal inputs, actions, advantages and returns, with the
    /// log-probabilities and values `ac` gives them — for benchmarks and tests of an update
    /// without an env.
    pub fn synthetic(ac: &ActorCritic, n_steps: usize, n_envs: usize, rng: &mut impl Rng) -> Self {
        let (id, ad, n) = (ac.input_dim(), ac.action_dim(), n_steps * n_envs);
        let mut normal =
            |k: usize| -> Vec<f32> { (0..k).map(|_| crate::standard_normal(rng)).collect() };
        let inputs = normal(n * id);
        let actions = normal(n * ad);
        let advantages = normal(n);
        let returns = normal(n);
        let rewards = normal(n);
        let mut ws = ActorCriticWorkspace::default();
        let (mut values, mut log_probs) = (Vec::new(), Vec::new());
        if ac.forward(&inputs, n, &mut ws).is_ok() {
            values = ws.values().to_vec();
            log_probs = ws
                .means()
                .chunks_exact(ad)
                .zip(actions.chunks_exact(ad))
                .map(|(m, a)| crate::gaussian::log_prob(m, &ac.log_std, a))
                .collect();
        }
        Self {
            n_steps,
            n_envs,
            input_dim: id,
            action_dim: ad,
            len: n_steps,
            inputs,
            actions,
            log_probs,
            values,
            rewards,
            next_values: vec![0.0; n],
            ends: vec![false; n],
            advantages,
            returns,
            ..Self::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Activation, ActorCriticShape};
    use gadrl_core::{Env, EnvError, EnvSpec, Obs, Step};
    use rand::SeedableRng;

    /// Observation = [step count]; reward 1 per step; episodes truncated after 3 steps.
    struct Clock {
        spec: EnvSpec,
        t: usize,
    }

    impl Env for Clock {
        fn spec(&self) -> &EnvSpec {
            &self.spec
        }
        fn reset(&mut self, _: Option<u64>) -> Result<Obs, EnvError> {
            self.t = 0;
            Ok(self.obs())
        }
        fn step(&mut self, _: &[f32]) -> Result<Step, EnvError> {
            self.t += 1;
            Ok(Step {
                obs: self.obs(),
                reward: 1.0,
                terminated: false,
                truncated: self.t == 3,
                is_success: false,
            })
        }
        fn compute_reward(&self, _: &[f32], _: &[f32]) -> f32 {
            0.0
        }
    }

    impl Clock {
        fn obs(&self) -> Obs {
            Obs {
                observation: vec![self.t as f32],
                achieved_goal: vec![],
                desired_goal: vec![],
            }
        }
    }

    fn value_of(ac: &ActorCritic, t: f32) -> f32 {
        let mut ws = ActorCriticWorkspace::default();
        ac.forward(&[t], 1, &mut ws).unwrap();
        ws.values()[0]
    }

    #[test]
    fn a_time_limit_bootstraps_with_the_final_observations_value_and_cuts_the_advantage() {
        let spec = EnvSpec {
            name: "clock".into(),
            obs_dim: 1,
            goal_dim: 0,
            action_dim: 1,
            action_low: vec![-1.0],
            action_high: vec![1.0],
            max_episode_steps: 3,
            dt: 1.0,
            epoch_episodes: 1,
        };
        let env = Box::new(Clock { spec, t: 0 }) as Box<dyn Env>;
        let mut envs = VecEnv::new(vec![env]).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        let shape = ActorCriticShape {
            input: 1,
            action: 1,
            hidden: vec![4],
            activation: Activation::Tanh,
        };
        let ac = ActorCritic::new(&shape, 0.0, &mut rng);
        let mut r = OnPolicyRollout::new(5, 1, 1, 1);
        let mut episodes = 0;
        for _ in 0..5 {
            episodes += r.step(&ac, &mut envs, &mut rng).unwrap().episodes;
        }
        assert!(r.buffer.is_full());
        assert_eq!(episodes, 1);
        // Inputs: steps 0, 1, 2 of the first episode, then 0, 1 of the second.
        assert_eq!(r.buffer.inputs, vec![0.0, 1.0, 2.0, 0.0, 1.0]);
        let (gamma, lambda) = (0.9f32, 0.8f32);
        r.finish(&ac, gamma, lambda).unwrap();
        let v = |t: f32| value_of(&ac, t);
        // Hand GAE: the first episode ends at its time limit, bootstrapped with V(3) (the
        // final observation, never an input); the second with V(2), the current observation.
        let deltas = [
            1.0 + gamma * v(1.0) - v(0.0),
            1.0 + gamma * v(2.0) - v(1.0),
            1.0 + gamma * v(3.0) - v(2.0),
            1.0 + gamma * v(1.0) - v(0.0),
            1.0 + gamma * v(2.0) - v(1.0),
        ];
        let gl = gamma * lambda;
        let a2 = deltas[2];
        let a1 = deltas[1] + gl * a2;
        let a0 = deltas[0] + gl * a1;
        let a4 = deltas[4];
        let a3 = deltas[3] + gl * a4;
        for (got, want) in r.buffer.advantages.iter().zip([a0, a1, a2, a3, a4]) {
            assert!((got - want).abs() < 1e-5, "{:?}", r.buffer.advantages);
        }
        let inputs = [0.0, 1.0, 2.0, 0.0, 1.0];
        for ((ret, adv), t) in r
            .buffer
            .returns
            .iter()
            .zip(&r.buffer.advantages)
            .zip(inputs)
        {
            assert!((ret - (adv + v(t))).abs() < 1e-5);
        }
        r.clear();
        assert_eq!(r.buffer.samples(), 0);
    }
}
