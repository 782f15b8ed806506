//! rapier against MuJoCo where contact makes single trajectories chaotic: statistics over
//! paired episodes (rapier starts from MuJoCo's recorded reset, both take the same actions),
//! and policies trained on one backend tested on the other. Needs the `mujoco` feature (on in
//! the README's test command).
#![cfg(feature = "mujoco")]

use gadrl::core::{ActMode, AgentConfig, Env, EnvConfig, StopRule, Trainer, TrainerConfig};
use gadrl::tasks::{expert, FetchKind};
use rand::{Rng, SeedableRng};
use serde_json::json;

fn task(name: &str) -> Box<dyn Env> {
    let config: Box<dyn EnvConfig> = serde_json::from_value(json!({ "type": name })).unwrap();
    config.build(0).unwrap()
}

fn both(kind: FetchKind) -> (Box<dyn Env>, Box<dyn Env>) {
    (
        task(&format!("mujoco.{}", kind.name())),
        task(&format!("rapier.{}", kind.name())),
    )
}

/// Runs the rest of an episode with `policy` from `obs`; success at its last step.
fn finish(
    env: &mut dyn Env,
    mut obs: gadrl::core::Obs,
    policy: &mut dyn FnMut(&gadrl::core::Obs) -> Vec<f32>,
) -> (bool, gadrl::core::Obs) {
    let mut success = false;
    for _ in 0..env.spec().max_episode_steps {
        let step = env.step(&policy(&obs)).unwrap();
        success = step.is_success;
        obs = step.obs;
        if step.truncated || step.terminated {
            break;
        }
    }
    (success, obs)
}

/// Each scripted expert's success rate on rapier within 0.1 of MuJoCo's over `episodes`
/// paired episodes from seed `first` (held out from the seeds rapier's puck restitution was
/// fitted on: 1000–1049, 5000–5049, 7000–7049); `name` is the task without its backend
/// prefix.
fn experts_match(tasks: &[&str], first: u64, episodes: u64) {
    for &name in tasks {
        let expert = expert::for_task(name).unwrap();
        let (mut mj, mut rp) = (
            task(&format!("mujoco.{name}")),
            task(&format!("rapier.{name}")),
        );
        let (mut on_mj, mut on_rp) = (0, 0);
        for seed in first..first + episodes {
            let start = mj.reset(Some(seed)).unwrap();
            let rstart = rp.reset_to(&start).unwrap();
            on_mj += usize::from(finish(mj.as_mut(), start, &mut |o| expert(o)).0);
            on_rp += usize::from(finish(rp.as_mut(), rstart, &mut |o| expert(o)).0);
        }
        let (m, r) = (
            on_mj as f64 / episodes as f64,
            on_rp as f64 / episodes as f64,
        );
        println!("{name}: expert success MuJoCo {m:.2}, rapier {r:.2}");
        assert!((m - r).abs() <= 0.1, "{name}: MuJoCo {m}, rapier {r}");
    }
}

/// Mean and standard deviation.
fn moments(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt())
}

#[test]
fn random_actions_move_the_object_as_far_as_on_mujoco() {
    for kind in [FetchKind::Push, FetchKind::PickAndPlace] {
        let (mut mj, mut rp) = both(kind);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let (mut d_mj, mut d_rp) = (Vec::new(), Vec::new());
        for seed in 0..100 {
            let start = mj.reset(Some(2000 + seed)).unwrap();
            let rstart = rp.reset_to(&start).unwrap();
            let actions: Vec<Vec<f32>> = (0..50)
                .map(|_| (0..4).map(|_| rng.gen_range(-1.0f32..1.0)).collect())
                .collect();
            for (env, s0, out) in [(&mut mj, start, &mut d_mj), (&mut rp, rstart, &mut d_rp)] {
                let mut t = 0;
                let (_, end) = finish(env.as_mut(), s0.clone(), &mut |_| {
                    t += 1;
                    actions[t - 1].clone()
                });
                let d: f64 = (3..6)
                    .map(|k| f64::from(end.observation[k] - s0.observation[k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                out.push(d);
            }
        }
        let ((m_mean, m_std), (r_mean, r_std)) = (moments(&d_mj), moments(&d_rp));
        println!(
            "{}: object displacement under random actions: MuJoCo {m_mean:.4} ± {m_std:.4} m, rapier {r_mean:.4} ± {r_std:.4} m",
            kind.name()
        );
        assert!(
            (r_mean / m_mean - 1.0).abs() <= 0.25,
            "{}: mean {r_mean} vs {m_mean}",
            kind.name()
        );
        assert!(
            (r_std / m_std - 1.0).abs() <= 0.25,
            "{}: std {r_std} vs {m_std}",
            kind.name()
        );
    }
}

/// Default DDPG+HER trained on `train_on` for `epochs` epochs (it must reach test success
/// 0.85 there), then its greedy success over 50 episodes on `test_on`.
fn transfer(train_on: &str, test_on: &str, epochs: u32) -> f64 {
    let task: Box<dyn EnvConfig> = serde_json::from_value(json!({ "type": train_on })).unwrap();
    let agent: Box<dyn AgentConfig> =
        serde_json::from_value(json!({ "type": "ddpg_her" })).unwrap();
    let trainer = Trainer::new(TrainerConfig {
        max_epochs: epochs,
        stop: StopRule::default(),
        run_to_cap: true,
        ..TrainerConfig::default()
    });
    let (outcome, mut agent) = trainer
        .run_keeping_agent(task.as_ref(), agent.as_ref(), 0, None, &mut |_| {})
        .unwrap();
    assert!(
        outcome.epochs_to_target.is_some(),
        "{train_on}: not learnt in {epochs} epochs"
    );
    let mut env = self::task(test_on);
    let mut action = vec![0.0f32; env.spec().action_dim];
    let mut ok = 0;
    for seed in 0..50 {
        let obs = env.reset(Some(5000 + seed)).unwrap();
        let (s, _) = finish(env.as_mut(), obs, &mut |o| {
            agent.act(o, ActMode::Greedy, &mut action).unwrap();
            action.clone()
        });
        ok += usize::from(s);
    }
    ok as f64 / 50.0
}

#[test]
fn reach_policies_transfer_between_backends() {
    let mj_to_rp = transfer("mujoco.fetch_reach", "rapier.fetch_reach", 5);
    let rp_to_mj = transfer("rapier.fetch_reach", "mujoco.fetch_reach", 5);
    println!("fetch_reach transfer: MuJoCo → rapier {mj_to_rp:.2}, rapier → MuJoCo {rp_to_mj:.2}");
    assert!(mj_to_rp >= 0.8 && rp_to_mj >= 0.8, "{mj_to_rp} {rp_to_mj}");
}

#[test]
fn scripted_experts_succeed_as_often_as_on_mujoco() {
    experts_match(
        &[
            "fetch_reach",
            "fetch_push",
            "fetch_pick_and_place",
            "door_reach",
            "door_open",
            "aubo_reach_dynamic",
        ],
        3000,
        50,
    );
}

/// Slide's success rate (≈ 0.3) is a coin with 50 flips per backend: two identical
/// simulators would differ by more than 0.1 in about a quarter of 50-episode comparisons
/// (the difference of two binomial rates has σ ≈ 0.09), and did on MuJoCo's own seed sets
/// (0.22–0.32). The same bound over 200 fresh paired episodes (σ ≈ 0.045) tests the physics
/// rather than the draw.
#[test]
fn the_slide_expert_succeeds_as_often_as_on_mujoco() {
    experts_match(&["fetch_slide"], 9000, 200);
}
