//! Generalised advantage estimation (Schulman et al. 2016) over a rollout of one env, as the
//! on-policy agents (PPO, A2C) use it.

/// One rollout step as GAE needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaeStep {
    /// The reward of the step.
    pub reward: f32,
    /// V(s_t), the value of the state the step left.
    pub value: f32,
    /// V(s_{t+1}) of the state the step reached: 0 if the episode terminated there; the value
    /// of the final observation if it was truncated there (a time limit is not an end of the
    /// task, so the return is bootstrapped, as Stable-Baselines3 does).
    pub next_value: f32,
    /// The episode ended after this step (terminated or truncated): advantages of later
    /// steps belong to the next episode and do not flow back.
    pub episode_end: bool,
}

/// Advantages `A_t = δ_t + γλ·(1 − end_t)·A_{t+1}` with `δ_t = r_t + γ·V(s_{t+1}) − V(s_t)`,
/// written into `advantages`, and the value targets `A_t + V(s_t)` into `returns`. The last
/// step's `next_value` bootstraps the rollout's unfinished episode.
pub fn gae(
    steps: &[GaeStep],
    gamma: f32,
    lambda: f32,
    advantages: &mut Vec<f32>,
    returns: &mut Vec<f32>,
) {
    advantages.clear();
    advantages.resize(steps.len(), 0.0);
    let mut next_advantage = 0.0f32;
    for (t, s) in steps.iter().enumerate().rev() {
        let delta = s.reward + gamma * s.next_value - s.value;
        let carry = if s.episode_end { 0.0 } else { next_advantage };
        next_advantage = delta + gamma * lambda * carry;
        advantages[t] = next_advantage;
    }
    returns.clear();
    returns.extend(advantages.iter().zip(steps).map(|(a, s)| a + s.value));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(reward: f32, value: f32, next_value: f32, episode_end: bool) -> GaeStep {
        GaeStep {
            reward,
            value,
            next_value,
            episode_end,
        }
    }

    /// Five steps: an episode truncated after step 1 (bootstrapped with the value of its
    /// final observation, 0.5), then one running past the rollout's end (bootstrapped 0.8).
    #[test]
    fn a_five_step_rollout_with_a_truncation_matches_the_hand_values() {
        let (gamma, lambda) = (0.9f32, 0.8f32);
        let steps = [
            step(1.0, 0.2, 0.3, false),
            step(0.0, 0.3, 0.5, true),
            step(0.5, 0.1, 0.4, false),
            step(-1.0, 0.4, 0.6, false),
            step(2.0, 0.6, 0.8, false),
        ];
        // δ: 1 + 0.27 − 0.2 = 1.07; 0.45 − 0.3 = 0.15; 0.5 + 0.36 − 0.1 = 0.76;
        //    −1 + 0.54 − 0.4 = −0.86; 2 + 0.72 − 0.6 = 2.12.  γλ = 0.72.
        let a4 = 2.12f64;
        let a3 = -0.86 + 0.72 * a4;
        let a2 = 0.76 + 0.72 * a3;
        let a1 = 0.15; // the episode ended: nothing flows back from step 2
        let a0 = 1.07 + 0.72 * a1;
        let hand = [a0, a1, a2, a3, a4];
        let (mut adv, mut ret) = (Vec::new(), Vec::new());
        gae(&steps, gamma, lambda, &mut adv, &mut ret);
        for t in 0..5 {
            assert!(
                (f64::from(adv[t]) - hand[t]).abs() < 1e-5,
                "A_{t}: {adv:?} vs {hand:?}"
            );
            let value = f64::from(steps[t].value);
            assert!((f64::from(ret[t]) - hand[t] - value).abs() < 1e-5);
        }
    }

    #[test]
    fn lambda_one_gives_discounted_returns_and_zero_gives_td_errors() {
        let steps = [step(1.0, 0.0, 0.0, false), step(1.0, 0.0, 0.0, true)];
        let (mut adv, mut ret) = (Vec::new(), Vec::new());
        gae(&steps, 0.5, 1.0, &mut adv, &mut ret);
        assert_eq!(ret, vec![1.5, 1.0]);
        gae(&steps, 0.5, 0.0, &mut adv, &mut ret);
        assert_eq!(adv, vec![1.0, 1.0]);
    }
}
