//! Episode bookkeeping shared by the tasks: the RNG with Gymnasium's reset semantics, the step
//! counter with truncation at T, and action checking and clipping.

use gadrl_core::{check_action, EnvError, EnvSpec};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// One environment's episode state: its RNG, the steps taken and whether an episode runs.
#[derive(Debug, Clone)]
pub struct Episode {
    rng: ChaCha8Rng,
    steps: usize,
    running: bool,
}

impl Episode {
    /// A state whose RNG is seeded with `seed` (used by resets without a seed); no episode runs.
    pub fn new(seed: u64) -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(seed),
            steps: 0,
            running: false,
        }
    }

    /// Starts an episode: `Some(seed)` reseeds the RNG, `None` continues its stream. Returns
    /// the RNG for sampling the episode's start and goal.
    pub fn begin(&mut self, seed: Option<u64>) -> &mut ChaCha8Rng {
        if let Some(seed) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(seed);
        }
        self.steps = 0;
        self.running = true;
        &mut self.rng
    }

    /// Checks that an episode runs and that `action` fits `spec`, and returns it clipped to the
    /// action bounds.
    pub fn action(&self, spec: &EnvSpec, action: &[f32]) -> Result<Vec<f32>, EnvError> {
        if !self.running {
            return Err(EnvError::NotRunning);
        }
        check_action(spec, action)?;
        Ok(clip_action(spec, action))
    }

    /// Checks that an episode runs and that `action` fits `spec` (the allocation-free form of
    /// [`Episode::action`]; clip with [`clip_component`]).
    pub fn check(&self, spec: &EnvSpec, action: &[f32]) -> Result<(), EnvError> {
        if !self.running {
            return Err(EnvError::NotRunning);
        }
        check_action(spec, action)
    }

    /// Counts one step; returns whether the episode is now truncated (T = the spec's
    /// `max_episode_steps` steps taken), which ends it.
    pub fn advance(&mut self, spec: &EnvSpec) -> bool {
        self.steps += 1;
        let truncated = self.steps >= spec.max_episode_steps;
        if truncated {
            self.running = false;
        }
        truncated
    }

    /// Steps taken in the current (or last) episode.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Whether an episode runs (reset was called and T has not been reached).
    pub fn is_running(&self) -> bool {
        self.running
    }
}

/// Component `i` of an action clipped to `spec`'s bounds.
pub fn clip_component(spec: &EnvSpec, i: usize, a: f32) -> f32 {
    a.clamp(spec.action_low[i], spec.action_high[i])
}

/// `action` clipped component-wise to `spec`'s action bounds.
pub fn clip_action(spec: &EnvSpec, action: &[f32]) -> Vec<f32> {
    action
        .iter()
        .zip(spec.action_low.iter().zip(&spec.action_high))
        .map(|(&a, (&lo, &hi))| a.clamp(lo, hi))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    fn spec() -> EnvSpec {
        EnvSpec {
            name: "test".into(),
            obs_dim: 2,
            goal_dim: 2,
            action_dim: 2,
            action_low: vec![-1.0, -2.0],
            action_high: vec![1.0, 0.5],
            max_episode_steps: 3,
            dt: 0.04,
            epoch_episodes: 1,
        }
    }

    #[test]
    fn clips_per_dimension() {
        assert_eq!(clip_action(&spec(), &[5.0, -5.0]), vec![1.0, -2.0]);
        assert_eq!(clip_action(&spec(), &[-0.5, 0.7]), vec![-0.5, 0.5]);
    }

    #[test]
    fn runs_for_t_steps_then_stops() {
        let spec = spec();
        let mut e = Episode::new(0);
        assert!(matches!(
            e.action(&spec, &[0.0, 0.0]),
            Err(EnvError::NotRunning)
        ));
        e.begin(None);
        for t in 1..=3 {
            assert!(e.action(&spec, &[0.0, 0.0]).is_ok());
            assert_eq!(e.advance(&spec), t == 3);
        }
        assert!(!e.is_running());
        assert!(matches!(
            e.action(&spec, &[0.0, 0.0]),
            Err(EnvError::NotRunning)
        ));
        e.begin(None);
        assert_eq!(e.steps(), 0);
        assert!(e.is_running());
    }

    #[test]
    fn seeds_like_gymnasium() {
        let mut a = Episode::new(7);
        let mut b = Episode::new(7);
        let x: u64 = a.begin(None).gen();
        assert_eq!(x, b.begin(None).gen::<u64>());
        assert_ne!(x, a.begin(None).gen::<u64>());
        let y: u64 = a.begin(Some(3)).gen();
        assert_eq!(y, b.begin(Some(3)).gen::<u64>());
    }
}
