//! The flat replay buffer of the `steps` schedule (as Stable-Baselines3's `ReplayBuffer`):
//! single transitions stored as they happen, first in first out once full, sampled uniformly
//! with replacement. No hindsight relabelling: the reward is the one the env returned.

use rand::Rng;

use crate::replay::{reserved, Transitions};

/// One stored transition, borrowed from the buffer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transition<'a> {
    /// Observation at t.
    pub obs: &'a [f32],
    /// Desired goal at t.
    pub goal: &'a [f32],
    /// Action at t.
    pub action: &'a [f32],
    /// The env's reward for the step.
    pub reward: f32,
    /// Observation at t+1.
    pub next_obs: &'a [f32],
}

/// Up to `capacity` transitions `(o, g, u, r, o')`, each of fixed widths.
#[derive(Debug, Clone)]
pub struct TransitionReplay {
    obs_dim: usize,
    goal_dim: usize,
    action_dim: usize,
    capacity: usize,
    len: usize,
    /// The slot the next transition goes to once full (the oldest one).
    next: usize,
    obs: Vec<f32>,
    next_obs: Vec<f32>,
    goals: Vec<f32>,
    actions: Vec<f32>,
    rewards: Vec<f32>,
}

impl TransitionReplay {
    /// Room for `capacity` transitions (at least one) of observations, goals and actions of
    /// the given widths, reserved at once (pages are mapped as they are written).
    pub fn new(obs_dim: usize, goal_dim: usize, action_dim: usize, capacity: usize) -> Self {
        let capacity = capacity.max(1);
        Self {
            obs_dim,
            goal_dim,
            action_dim,
            capacity,
            len: 0,
            next: 0,
            obs: reserved(capacity * obs_dim),
            next_obs: reserved(capacity * obs_dim),
            goals: reserved(capacity * goal_dim),
            actions: reserved(capacity * action_dim),
            rewards: reserved(capacity),
        }
    }

    /// Transitions stored.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Most transitions it holds.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Stores one transition: appended while there is room, else over the oldest. The slices
    /// must have the buffer's widths.
    pub fn push(&mut self, obs: &[f32], goal: &[f32], action: &[f32], reward: f32, next: &[f32]) {
        debug_assert_eq!(obs.len(), self.obs_dim);
        debug_assert_eq!(next.len(), self.obs_dim);
        debug_assert_eq!(goal.len(), self.goal_dim);
        debug_assert_eq!(action.len(), self.action_dim);
        if self.len < self.capacity {
            self.obs.extend_from_slice(obs);
            self.next_obs.extend_from_slice(next);
            self.goals.extend_from_slice(goal);
            self.actions.extend_from_slice(action);
            self.rewards.push(reward);
            self.len += 1;
            return;
        }
        let i = self.next;
        let put = |dst: &mut Vec<f32>, src: &[f32]| {
            let n = src.len();
            dst[i * n..(i + 1) * n].copy_from_slice(src);
        };
        put(&mut self.obs, obs);
        put(&mut self.next_obs, next);
        put(&mut self.goals, goal);
        put(&mut self.actions, action);
        self.rewards[i] = reward;
        self.next = (i + 1) % self.capacity;
    }

    /// The transition in slot `i` (slots fill in order; once full, the oldest slot is
    /// overwritten first).
    pub fn get(&self, i: usize) -> Option<Transition<'_>> {
        if i >= self.len {
            return None;
        }
        let (od, gd, ad) = (self.obs_dim, self.goal_dim, self.action_dim);
        Some(Transition {
            obs: &self.obs[i * od..(i + 1) * od],
            goal: &self.goals[i * gd..(i + 1) * gd],
            action: &self.actions[i * ad..(i + 1) * ad],
            reward: self.rewards[i],
            next_obs: &self.next_obs[i * od..(i + 1) * od],
        })
    }

    /// Samples `n` transitions uniformly with replacement into `out` (reusing its
    /// allocations): `obs`, `next_obs`, `goals`, `actions`, `rewards`; the slot of each row in
    /// `episode` (and `t` = 0); `next_achieved` and `goal_from` are left empty. Nothing is
    /// sampled from an empty buffer.
    pub fn sample(&self, n: usize, rng: &mut impl Rng, out: &mut Transitions) {
        let n = if self.len == 0 { 0 } else { n };
        let (od, gd, ad) = (self.obs_dim, self.goal_dim, self.action_dim);
        out.len = n;
        out.obs.clear();
        out.next_obs.clear();
        out.goals.clear();
        out.actions.clear();
        out.rewards.clear();
        out.next_achieved.clear();
        out.episode.clear();
        out.t.clear();
        out.goal_from.clear();
        for _ in 0..n {
            let i = rng.gen_range(0..self.len);
            out.obs.extend_from_slice(&self.obs[i * od..(i + 1) * od]);
            out.next_obs
                .extend_from_slice(&self.next_obs[i * od..(i + 1) * od]);
            out.goals
                .extend_from_slice(&self.goals[i * gd..(i + 1) * gd]);
            out.actions
                .extend_from_slice(&self.actions[i * ad..(i + 1) * ad]);
            out.rewards.push(self.rewards[i]);
            out.episode.push(i);
            out.t.push(0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn push_n(buf: &mut TransitionReplay, from: usize, to: usize) {
        for k in from..to {
            let x = k as f32;
            buf.push(&[x, x], &[-x], &[x / 10.0], -x, &[x + 1.0, x + 1.0]);
        }
    }

    #[test]
    fn a_full_buffer_overwrites_the_oldest_transition_first() {
        let mut buf = TransitionReplay::new(2, 1, 1, 3);
        push_n(&mut buf, 0, 3);
        assert_eq!(buf.len(), 3);
        push_n(&mut buf, 3, 5);
        assert_eq!(buf.len(), 3);
        // Slots 0 and 1 hold transitions 3 and 4; slot 2 still transition 2.
        let rewards: Vec<f32> = (0..3)
            .map(|i| buf.get(i).map_or(f32::NAN, |t| t.reward))
            .collect();
        assert_eq!(rewards, vec![-3.0, -4.0, -2.0]);
        let t = buf.get(1).expect("slot 1");
        assert_eq!(
            (t.obs, t.goal, t.action, t.next_obs),
            (&[4.0, 4.0][..], &[-4.0][..], &[0.4][..], &[5.0, 5.0][..])
        );
        assert!(buf.get(3).is_none());
    }

    #[test]
    fn samples_are_whole_stored_transitions_from_every_slot() {
        let mut buf = TransitionReplay::new(2, 1, 1, 4);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        let mut out = Transitions::default();
        buf.sample(8, &mut rng, &mut out);
        assert_eq!(out.len, 0, "an empty buffer samples nothing");
        push_n(&mut buf, 0, 4);
        buf.sample(400, &mut rng, &mut out);
        assert_eq!(out.len, 400);
        let mut seen = [false; 4];
        for r in 0..out.len {
            let x = -out.rewards[r];
            assert_eq!(out.obs[2 * r..2 * r + 2], [x, x]);
            assert_eq!(out.next_obs[2 * r..2 * r + 2], [x + 1.0, x + 1.0]);
            assert_eq!(out.goals[r], -x);
            assert_eq!(out.actions[r], x / 10.0);
            seen[x as usize] = true;
        }
        assert!(seen.iter().all(|&s| s), "{seen:?}");
    }
}
