//! `Env::step_into` (what rollouts call, into a reused buffer) gives exactly what `step`
//! gives, on every physics-free task, across episode ends.

use gadrl_core::{EnvConfig, Step};
use gadrl_tasks::{AuboReachConfig, AuboReachRandomConfig, PointReachConfig};

fn compare(config: &dyn EnvConfig) {
    let (mut a, mut b) = (config.build(7).unwrap(), config.build(7).unwrap());
    let spec = a.spec().clone();
    let mut reused = Step::default();
    for episode in 0..2 {
        assert_eq!(a.reset(None).unwrap(), b.reset(None).unwrap());
        for t in 0..spec.max_episode_steps {
            // Actions beyond the bounds too, so the clipping is compared.
            let action: Vec<f32> = (0..spec.action_dim)
                .map(|i| 2.5 * ((t * 7 + i * 3 + episode) as f32).sin())
                .collect();
            let step = a.step(&action).unwrap();
            b.step_into(&action, &mut reused).unwrap();
            assert_eq!(step, reused, "{} step {t}", spec.name);
        }
        assert!(reused.truncated);
    }
}

#[test]
fn step_into_equals_step_on_every_physics_free_task() {
    compare(&PointReachConfig::default());
    compare(&AuboReachConfig::default());
    compare(&AuboReachRandomConfig::default());
}
