//! The `steps` schedule (the `sb3` preset): env steps, gradient steps and target updates
//! counted as Stable-Baselines3 counts them, and the random warm-up.

use gadrl_core::{Agent, EnvConfig, EpochPlan, EpochStats, VecEnv};
use gadrl_ddpg_her::{DdpgAgent, GradientSteps, NoHer, PlainDdpgConfig};
use gadrl_tasks::PointReachConfig;

fn small(learning_starts: usize, train_freq: usize, gradient_steps: usize) -> PlainDdpgConfig {
    PlainDdpgConfig {
        hidden: vec![16, 16],
        batch_size: 32,
        learning_starts,
        train_freq,
        gradient_steps: GradientSteps::Fixed(gradient_steps),
        ..PlainDdpgConfig::sb3()
    }
}

fn build(config: &PlainDdpgConfig) -> (DdpgAgent<NoHer>, VecEnv) {
    let task = PointReachConfig::default();
    let spec = task.build(0).expect("task").spec().clone();
    let agent = DdpgAgent::<NoHer>::new(config, &spec, 3).expect("agent");
    let envs =
        VecEnv::from_config(&task, gadrl_core::AgentConfig::n_envs(config), 5).expect("envs");
    (agent, envs)
}

fn epoch(agent: &mut DdpgAgent<NoHer>, envs: &mut VecEnv, episodes: usize) -> EpochStats {
    agent
        .train_epoch(envs, &EpochPlan { epoch: 1, episodes })
        .expect("epoch")
}

#[test]
fn an_epoch_of_4_episodes_takes_200_steps_and_updates_after_the_first_100() {
    let (mut agent, mut envs) = build(&small(100, 1, 1));
    assert_eq!(envs.len(), 1, "one env, as SB3's default");
    let stats = epoch(&mut agent, &mut envs, 4);
    assert_eq!(stats.episodes, 4);
    assert_eq!(stats.env_steps, 200, "4 × T = 50");
    assert_eq!(stats.gradient_steps, 100, "steps 101..=200");
    assert_eq!(agent.transition_replay().len(), 200);
    let names: Vec<&str> = stats.diagnostics.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["critic_loss", "actor_loss", "q_mean"]);
    assert!(
        stats
            .diagnostics
            .iter()
            .all(|(_, v)| v.is_finite() && *v != 0.0),
        "{:?}",
        stats.diagnostics
    );
    // The step count carries over: the next epoch updates after every step.
    let stats = epoch(&mut agent, &mut envs, 1);
    assert_eq!((stats.env_steps, stats.gradient_steps), (50, 50));
    assert_eq!(agent.steps_taken(), 250);
}

#[test]
fn train_freq_and_gradient_steps_follow_the_total_step_count() {
    // Updates at the multiples of 4 above 10 among steps 1..=100: 12, 16, …, 100 (23 times),
    // 3 gradient steps each.
    let (mut agent, mut envs) = build(&small(10, 4, 3));
    let stats = epoch(&mut agent, &mut envs, 2);
    assert_eq!((stats.env_steps, stats.gradient_steps), (100, 69));
    // No update before the warm-up ends: diagnostics are 0.
    let (mut agent, mut envs) = build(&small(100, 1, 1));
    let stats = epoch(&mut agent, &mut envs, 2);
    assert_eq!(stats.gradient_steps, 0);
    assert!(stats.diagnostics.iter().all(|(_, v)| *v == 0.0));
}

#[test]
fn targets_move_by_the_polyak_formula_after_each_gradient_step() {
    // One gradient step: after step 50, the last of the first episode.
    let config = small(49, 1, 1);
    let (mut agent, mut envs) = build(&config);
    let nets = agent.networks();
    assert_eq!(
        nets.actor_target.params(),
        nets.actor.params(),
        "targets start as copies"
    );
    assert_eq!(nets.critic_target.params(), nets.critic.params());
    let before = (nets.actor.params().to_vec(), nets.critic.params().to_vec());
    let stats = epoch(&mut agent, &mut envs, 1);
    assert_eq!(stats.gradient_steps, 1);
    let nets = agent.networks();
    let p = config.polyak as f32;
    for (name, main, target, was) in [
        (
            "actor",
            nets.actor.params(),
            nets.actor_target.params(),
            &before.0,
        ),
        (
            "critic",
            nets.critic.params(),
            nets.critic_target.params(),
            &before.1,
        ),
    ] {
        let mut moved = 0;
        for ((m, t), w) in main
            .iter()
            .flatten()
            .zip(target.iter().flatten())
            .zip(was.iter().flatten())
        {
            let want = p * w + (1.0 - p) * m;
            assert!(
                (t - want).abs() <= 1e-7 * (1.0 + want.abs()),
                "{name}: {t} vs {want}"
            );
            moved += usize::from(m != w);
        }
        assert!(moved > 0, "{name}: the gradient step changed nothing");
    }
}

#[test]
fn warm_up_actions_are_uniform_in_the_action_bounds() {
    let (mut agent, mut envs) = build(&small(100, 1, 1));
    epoch(&mut agent, &mut envs, 2);
    let replay = agent.transition_replay();
    let actions: Vec<f32> = (0..replay.len())
        .flat_map(|i| replay.get(i).map(|t| t.action.to_vec()).unwrap_or_default())
        .collect();
    assert_eq!(actions.len(), 300);
    assert!(actions.iter().all(|a| (-1.0..=1.0).contains(a)));
    let n = actions.len() as f32;
    let mean = actions.iter().sum::<f32>() / n;
    let var = actions.iter().map(|a| (a - mean).powi(2)).sum::<f32>() / n;
    // U(−1, 1): mean 0, variance 1/3.
    assert!(
        mean.abs() < 0.1 && (0.26..0.41).contains(&var),
        "mean {mean}, var {var}"
    );
}

#[test]
fn a_saved_sb3_agent_loads_with_its_config_and_acts_the_same() {
    let config = small(50, 1, 1);
    let (mut trained, mut envs) = build(&config);
    epoch(&mut trained, &mut envs, 2);
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("agent.json");
    trained.save(&path).expect("saved");
    // Loaded into an agent of the baselines preset: the saved config (raw inputs) wins.
    let (mut loaded, _) = build(&PlainDdpgConfig::default());
    loaded.load(&path).expect("loaded");
    let (mut a, mut b) = ([0.0f32; 3], [0.0f32; 3]);
    for i in 0..50 {
        let x = i as f32 / 10.0 - 2.5;
        let obs = gadrl_core::Obs {
            observation: vec![x, 0.3 * x, -x],
            achieved_goal: vec![x, 0.3 * x, -x],
            desired_goal: vec![0.2, -x, 0.5 * x],
        };
        trained
            .act(&obs, gadrl_core::ActMode::Greedy, &mut a)
            .expect("acts");
        loaded
            .act(&obs, gadrl_core::ActMode::Greedy, &mut b)
            .expect("acts");
        assert_eq!(a, b, "observation {i}");
    }
}
