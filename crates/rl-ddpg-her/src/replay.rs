//! Episode replay with hindsight relabelling, as baselines' `ReplayBuffer` +
//! `make_sample_her_transitions`: whole episodes stored (FIFO until full, then random
//! slots), transitions sampled uniformly over (episode, t), goals relabelled, rewards
//! recomputed with the task's `compute_reward`.

use gadrl_core::Env;
use rand::Rng;

use crate::config::{HerConfig, HerStrategy};

/// Dimensions of one episode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EpisodeShape {
    /// Steps per episode (T).
    pub steps: usize,
    /// Observation width.
    pub obs: usize,
    /// Goal width.
    pub goal: usize,
    /// Action width.
    pub action: usize,
}

/// One episode being recorded: T+1 observations and achieved goals, T goals and actions.
#[derive(Debug, Clone, Default)]
pub struct Episode {
    /// `T+1` observations, packed.
    pub obs: Vec<f32>,
    /// `T+1` achieved goals, packed.
    pub achieved: Vec<f32>,
    /// `T` desired goals, packed.
    pub goals: Vec<f32>,
    /// `T` actions, packed.
    pub actions: Vec<f32>,
}

impl Episode {
    /// Empties it for the next episode, keeping the allocations.
    pub fn clear(&mut self) {
        self.obs.clear();
        self.achieved.clear();
        self.goals.clear();
        self.actions.clear();
    }
}

/// A sampled batch of transitions, packed row-major, plus where each came from.
#[derive(Debug, Clone, Default)]
pub struct Transitions {
    /// Rows sampled.
    pub len: usize,
    /// Observations at t.
    pub obs: Vec<f32>,
    /// Observations at t+1.
    pub next_obs: Vec<f32>,
    /// Goals (after relabelling).
    pub goals: Vec<f32>,
    /// Actions at t.
    pub actions: Vec<f32>,
    /// Rewards `compute_reward(achieved at t+1, goal)`.
    pub rewards: Vec<f32>,
    /// Achieved goals at t+1 (what the rewards were computed from).
    pub next_achieved: Vec<f32>,
    /// Source episode slot per row.
    pub episode: Vec<usize>,
    /// Step per row.
    pub t: Vec<usize>,
    /// The achieved-goal index (in 0..=T) whose value became the goal, if relabelled.
    pub goal_from: Vec<Option<usize>>,
}

/// An empty vector with room for `n` values, reserved once: the operating system maps its
/// pages as they are first written, so a short run costs only what it stores, and a full
/// buffer costs its raw size — where growing by doubling left the allocator's copies and
/// holes behind (a FetchPush buffer of 10⁶ transitions peaked at 1.23× its raw size). If the
/// reservation fails (more than the address space allows), the vector grows as it fills.
pub(crate) fn reserved(n: usize) -> Vec<f32> {
    let mut v = Vec::new();
    // A failed reservation is not an error here: storing fails later only if memory runs out.
    let _ = v.try_reserve_exact(n);
    v
}

/// The replay buffer: `capacity` episodes of one shape.
#[derive(Debug, Clone)]
pub struct EpisodeReplay {
    shape: EpisodeShape,
    capacity: usize,
    size: usize,
    obs: Vec<f32>,
    achieved: Vec<f32>,
    goals: Vec<f32>,
    actions: Vec<f32>,
}

impl EpisodeReplay {
    /// Room for `capacity` episodes (at least one), reserved at once.
    pub fn new(shape: EpisodeShape, capacity: usize) -> Self {
        let capacity = capacity.max(1);
        let s = shape;
        Self {
            shape,
            capacity,
            size: 0,
            obs: reserved(capacity * (s.steps + 1) * s.obs),
            achieved: reserved(capacity * (s.steps + 1) * s.goal),
            goals: reserved(capacity * s.steps * s.goal),
            actions: reserved(capacity * s.steps * s.action),
        }
    }

    /// Forgets every episode, keeping the allocations.
    pub fn clear(&mut self) {
        self.size = 0;
        self.obs.clear();
        self.achieved.clear();
        self.goals.clear();
        self.actions.clear();
    }

    /// Episodes stored.
    pub fn len(&self) -> usize {
        self.size
    }

    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.size == 0
    }

    /// The episode shape.
    pub fn shape(&self) -> EpisodeShape {
        self.shape
    }

    /// Stores one episode: in the next free slot, or a uniformly random one when full.
    pub fn store(&mut self, ep: &Episode, rng: &mut impl Rng) {
        let s = self.shape;
        debug_assert_eq!(ep.obs.len(), (s.steps + 1) * s.obs);
        if self.size < self.capacity {
            self.size += 1;
            self.obs.extend_from_slice(&ep.obs);
            self.achieved.extend_from_slice(&ep.achieved);
            self.goals.extend_from_slice(&ep.goals);
            self.actions.extend_from_slice(&ep.actions);
            return;
        }
        let slot = rng.gen_range(0..self.capacity);
        let put = |dst: &mut Vec<f32>, src: &[f32]| {
            let n = src.len();
            dst[slot * n..(slot + 1) * n].copy_from_slice(src);
        };
        put(&mut self.obs, &ep.obs);
        put(&mut self.achieved, &ep.achieved);
        put(&mut self.goals, &ep.goals);
        put(&mut self.actions, &ep.actions);
    }

    /// Samples `n` transitions into `out` (reusing its allocations), relabelling goals per
    /// `her` and recomputing rewards with `env`.
    pub fn sample(
        &self,
        n: usize,
        her: &HerConfig,
        env: &dyn Env,
        rng: &mut impl Rng,
        out: &mut Transitions,
    ) {
        let s = self.shape;
        let (t_max, od, gd, ad) = (s.steps, s.obs, s.goal, s.action);
        let p = her.relabel_probability();
        let n = if self.size == 0 || t_max == 0 { 0 } else { n };
        out.len = n;
        for v in [&mut out.obs, &mut out.next_obs] {
            v.clear();
        }
        out.goals.clear();
        out.actions.clear();
        out.episode.clear();
        out.t.clear();
        out.goal_from.clear();
        out.next_achieved.clear();
        for _ in 0..n {
            let e = rng.gen_range(0..self.size);
            let t = rng.gen_range(0..t_max);
            let obs_at = |k: usize| &self.obs[(e * (t_max + 1) + k) * od..][..od];
            let ag_at = |k: usize| &self.achieved[(e * (t_max + 1) + k) * gd..][..gd];
            out.obs.extend_from_slice(obs_at(t));
            out.next_obs.extend_from_slice(obs_at(t + 1));
            out.actions
                .extend_from_slice(&self.actions[(e * t_max + t) * ad..][..ad]);
            out.next_achieved.extend_from_slice(ag_at(t + 1));
            let from = if p > 0.0 && rng.gen::<f64>() < p {
                match her.strategy {
                    // Baselines: t + 1 + floor(U·(T − t)), a later step in (t, T].
                    HerStrategy::Future => Some(t + 1 + rng.gen_range(0..t_max - t)),
                    HerStrategy::Final => Some(t_max),
                    HerStrategy::Episode => Some(rng.gen_range(1..=t_max)),
                    HerStrategy::None => None,
                }
            } else {
                None
            };
            match from {
                Some(k) => out.goals.extend_from_slice(ag_at(k)),
                None => out
                    .goals
                    .extend_from_slice(&self.goals[(e * t_max + t) * gd..][..gd]),
            }
            out.episode.push(e);
            out.t.push(t);
            out.goal_from.push(from);
        }
        out.rewards.clear();
        out.rewards.resize(n, 0.0);
        env.compute_rewards(&out.next_achieved, &out.goals, &mut out.rewards);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// Storage is reserved once: filling the buffer (and replacing into it) never moves it,
    /// so the allocator never holds an old copy beside a new one.
    #[test]
    fn filling_the_buffer_never_moves_its_storage() {
        let shape = EpisodeShape {
            steps: 5,
            obs: 4,
            goal: 2,
            action: 3,
        };
        let mut replay = EpisodeReplay::new(shape, 100);
        let ptrs = |r: &EpisodeReplay| {
            [
                r.obs.as_ptr(),
                r.achieved.as_ptr(),
                r.goals.as_ptr(),
                r.actions.as_ptr(),
            ]
        };
        let before = ptrs(&replay);
        let ep = Episode {
            obs: vec![1.0; 6 * 4],
            achieved: vec![2.0; 6 * 2],
            goals: vec![3.0; 5 * 2],
            actions: vec![4.0; 5 * 3],
        };
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        for _ in 0..150 {
            replay.store(&ep, &mut rng);
        }
        assert_eq!(replay.len(), 100);
        assert_eq!(ptrs(&replay), before);
        assert_eq!(replay.obs.len(), 100 * 6 * 4);
    }
}
