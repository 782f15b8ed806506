//! Time spent inside environments: the share of a training run the simulator takes, measured
//! where it happens (every `reset` and `step` of the envs a clock wraps).

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Instant;

use crate::{Env, EnvError, EnvSpec, Obs, Scene, Step};

/// Seconds spent in the `reset`, `reset_to`, `step` and `step_into` calls of every env it
/// wrapped ([`EnvClock::wrap`]); clones share one total. Reward computation
/// (`compute_reward`, HER's relabelling) is the agent's work and is not counted.
#[derive(Debug, Clone, Default)]
pub struct EnvClock(Arc<AtomicU64>);

impl EnvClock {
    /// `env`, timed by this clock; it behaves exactly as `env`.
    pub fn wrap(&self, env: Box<dyn Env>) -> Box<dyn Env> {
        Box::new(Timed {
            inner: env,
            clock: self.clone(),
        })
    }

    /// Seconds counted so far.
    pub fn seconds(&self) -> f64 {
        self.0.load(Ordering::Relaxed) as f64 * 1e-9
    }

    fn time<T>(&self, f: impl FnOnce() -> T) -> T {
        let start = Instant::now();
        let out = f();
        let nanos = u64::try_from(start.elapsed().as_nanos()).unwrap_or(u64::MAX);
        self.0.fetch_add(nanos, Ordering::Relaxed);
        out
    }
}

/// An env whose simulation calls an [`EnvClock`] times; every other call passes through.
struct Timed {
    inner: Box<dyn Env>,
    clock: EnvClock,
}

impl Env for Timed {
    fn spec(&self) -> &EnvSpec {
        self.inner.spec()
    }
    fn reset(&mut self, seed: Option<u64>) -> Result<Obs, EnvError> {
        let inner = &mut self.inner;
        self.clock.time(|| inner.reset(seed))
    }
    fn step(&mut self, action: &[f32]) -> Result<Step, EnvError> {
        let inner = &mut self.inner;
        self.clock.time(|| inner.step(action))
    }
    fn step_into(&mut self, action: &[f32], out: &mut Step) -> Result<(), EnvError> {
        let inner = &mut self.inner;
        self.clock.time(|| inner.step_into(action, out))
    }
    fn reset_to(&mut self, recorded: &Obs) -> Result<Obs, EnvError> {
        let inner = &mut self.inner;
        self.clock.time(|| inner.reset_to(recorded))
    }
    fn scene(&self) -> Option<Scene> {
        self.inner.scene()
    }
    fn compute_reward(&self, achieved: &[f32], desired: &[f32]) -> f32 {
        self.inner.compute_reward(achieved, desired)
    }
    fn compute_rewards(&self, achieved: &[f32], desired: &[f32], out: &mut [f32]) {
        self.inner.compute_rewards(achieved, desired, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A goal env that sleeps 2 ms per step and counts its calls.
    struct Slow {
        spec: EnvSpec,
        steps: usize,
    }

    impl Env for Slow {
        fn spec(&self) -> &EnvSpec {
            &self.spec
        }
        fn reset(&mut self, _: Option<u64>) -> Result<Obs, EnvError> {
            Ok(Obs::default())
        }
        fn step(&mut self, _: &[f32]) -> Result<Step, EnvError> {
            self.steps += 1;
            std::thread::sleep(std::time::Duration::from_millis(2));
            Ok(Step {
                reward: self.steps as f32,
                ..Step::default()
            })
        }
        fn compute_reward(&self, a: &[f32], d: &[f32]) -> f32 {
            a[0] - d[0]
        }
    }

    fn spec() -> EnvSpec {
        EnvSpec {
            name: "slow".into(),
            obs_dim: 1,
            goal_dim: 1,
            action_dim: 1,
            action_low: vec![-1.0],
            action_high: vec![1.0],
            max_episode_steps: 5,
            dt: 0.1,
            epoch_episodes: 1,
        }
    }

    #[test]
    fn counts_the_steps_of_every_wrapped_env_and_passes_everything_through() {
        let clock = EnvClock::default();
        let mut a = clock.wrap(Box::new(Slow {
            spec: spec(),
            steps: 0,
        }));
        let mut b = clock.clone().wrap(Box::new(Slow {
            spec: spec(),
            steps: 0,
        }));
        assert_eq!(a.spec().name, "slow");
        assert_eq!(a.compute_reward(&[3.0], &[1.0]), 2.0);
        a.reset(None).unwrap();
        let mut out = Step::default();
        for _ in 0..3 {
            a.step_into(&[0.0], &mut out).unwrap();
        }
        assert_eq!(out.reward, 3.0, "step_into reached the inner env");
        assert_eq!(b.step(&[0.0]).unwrap().reward, 1.0);
        // Four steps of at least 2 ms, and little else.
        let s = clock.seconds();
        assert!((0.008..0.5).contains(&s), "{s} s");
        // Reward computation is not simulation.
        let before = clock.seconds();
        for _ in 0..1000 {
            a.compute_reward(&[1.0], &[0.0]);
        }
        assert_eq!(clock.seconds(), before);
    }
}
