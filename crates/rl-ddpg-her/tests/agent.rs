//! The agent's pieces on fixed weights: critic targets, the once-per-cycle target update,
//! save/load, divergence.

use gadrl_core::{
    ActMode, Agent, AgentError, EnvConfig, EnvSpec, EpochPlan, Obs, StopRule, TrainError, Trainer,
    TrainerConfig, VecEnv,
};
use gadrl_ddpg_her::{DdpgAgent, DdpgHerConfig, WithHer};
use gadrl_tasks::PointReachConfig;

fn spec() -> EnvSpec {
    PointReachConfig::default().build(0).unwrap().spec().clone()
}

/// One training epoch of `agent` on point_reach (2 envs, seed 5).
fn train_one_epoch(agent: &mut DdpgAgent<WithHer>) -> gadrl_core::EpochStats {
    let mut envs = VecEnv::from_config(&PointReachConfig::default(), 2, 5).unwrap();
    agent
        .train_epoch(
            &mut envs,
            &EpochPlan {
                epoch: 1,
                episodes: 20,
            },
        )
        .unwrap()
}

fn small(hidden: Vec<usize>) -> DdpgHerConfig {
    DdpgHerConfig {
        hidden,
        batch_size: 32,
        n_batches: 3,
        ..DdpgHerConfig::default()
    }
}

/// Sets the target critic to `Q'(·) = w·relu(g_n[0]) + c` (hidden [1]; critic input is
/// `[u/max_u (3), o_n (3), g_n (3)]`).
fn fix_target_critic(agent: &mut DdpgAgent<WithHer>, w: f32, c: f32) {
    agent.networks_mut().critic_target.update_params(|p| {
        p[0].iter_mut().for_each(|x| *x = 0.0);
        p[0][6] = 1.0;
        p[1][0] = 0.0;
        p[2][0] = w;
        p[3][0] = c;
    });
}

#[test]
fn critic_target_equals_the_hand_value_and_its_clip_follows_gamma() {
    let mut agent = DdpgAgent::<WithHer>::new(&small(vec![1]), &spec(), 0).unwrap();
    fix_target_critic(&mut agent, 2.0, -3.0);
    let s = agent.update_settings();
    assert_eq!(s.clip_return, 50.0, "1/(1 − 0.98)");
    // Normaliser untouched: o_n = o, g_n = g (inside the clip).
    let next_obs = [0.1, 0.2, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let goals = [0.5, 0.0, 0.0, -0.4, 0.0, 0.0, 0.2, 0.0, 0.0];
    let rewards = [-1.0, -1.0, 0.0];
    let y = agent
        .networks()
        .critic_targets(&s, &next_obs, &goals, &rewards)
        .unwrap();
    // Q' = 2·relu(g0) − 3: 0.5 → −2, −0.4 → −3, 0.2 → −2.6.
    let hand = [-1.0 + 0.98 * -2.0, -1.0 + 0.98 * -3.0, 0.98 * -2.6];
    for (a, b) in y.iter().zip(hand) {
        assert!((a - b).abs() < 1e-5, "{y:?} vs {hand:?}");
    }
    // Clipped below at −clip_return, above at 0.
    fix_target_critic(&mut agent, 0.0, -100.0);
    let y = agent
        .networks()
        .critic_targets(&s, &next_obs, &goals, &rewards)
        .unwrap();
    assert_eq!(y, vec![-50.0, -50.0, -50.0]);
    fix_target_critic(&mut agent, 0.0, 3.0);
    let y = agent
        .networks()
        .critic_targets(&s, &next_obs, &goals, &rewards)
        .unwrap();
    assert_eq!(y, vec![0.0, 0.0, 0.0]);
    // A tuned gamma moves the clip: gamma 0.9 → clip_return 10.
    let cfg = DdpgHerConfig {
        gamma: 0.9,
        ..small(vec![1])
    };
    let mut agent = DdpgAgent::<WithHer>::new(&cfg, &spec(), 0).unwrap();
    fix_target_critic(&mut agent, 0.0, -100.0);
    let s = agent.update_settings();
    assert_eq!(s.clip_return, 10.0);
    let y = agent
        .networks()
        .critic_targets(&s, &next_obs, &goals, &rewards)
        .unwrap();
    assert_eq!(y, vec![-10.0, -10.0, -10.0]);
}

#[test]
fn target_networks_change_once_per_cycle_by_the_polyak_formula() {
    let cfg = DdpgHerConfig {
        n_cycles: Some(1),
        ..small(vec![16])
    };
    let mut agent = DdpgAgent::<WithHer>::new(&cfg, &spec(), 1).unwrap();
    let before = agent.networks().critic_target.params().to_vec();
    let before_actor = agent.networks().actor_target.params().to_vec();
    let stats = train_one_epoch(&mut agent);
    assert_eq!(stats.gradient_steps, 3);
    let n = agent.networks();
    let check = |target: &[Vec<f32>], before: &[Vec<f32>], main: &[Vec<f32>]| {
        let mut moved = false;
        for ((t, b), m) in target
            .iter()
            .flatten()
            .zip(before.iter().flatten())
            .zip(main.iter().flatten())
        {
            let want = 0.95 * b + 0.05 * m;
            assert!(
                (t - want).abs() < 1e-6,
                "target {t} vs polyak formula {want}"
            );
            moved |= (t - b).abs() > 1e-9;
        }
        assert!(moved, "the target moved");
    };
    check(n.critic_target.params(), &before, n.critic.params());
    check(n.actor_target.params(), &before_actor, n.actor.params());
}

#[test]
fn save_then_load_gives_identical_greedy_actions() {
    let cfg = small(vec![32, 32]);
    let mut trained = DdpgAgent::<WithHer>::new(&cfg, &spec(), 3).unwrap();
    train_one_epoch(&mut trained);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("agent.json");
    trained.save(&path).unwrap();
    let mut loaded = DdpgAgent::<WithHer>::new(&DdpgHerConfig::default(), &spec(), 99).unwrap();
    loaded.load(&path).unwrap();
    let (mut a, mut b) = ([0.0f32; 3], [0.0f32; 3]);
    for i in 0..100 {
        let x = i as f32 / 100.0;
        let obs = Obs {
            observation: vec![x - 0.5, 0.3 * x, -x],
            achieved_goal: vec![x - 0.5, 0.3 * x, -x],
            desired_goal: vec![0.2, -x, 0.5 * x],
        };
        trained.act(&obs, ActMode::Greedy, &mut a).unwrap();
        loaded.act(&obs, ActMode::Greedy, &mut b).unwrap();
        assert_eq!(a, b, "observation {i}");
    }
    // A file that is not a saved agent is an error naming the file, not a panic.
    std::fs::write(&path, b"{\"format\": 3}").unwrap();
    let err = loaded.load(&path).unwrap_err();
    assert!(
        matches!(&err, AgentError::SavedAgent { path: p, .. } if *p == path),
        "{err}"
    );
    // A saved agent of another task's shapes is refused the same way.
    trained.save(&path).unwrap();
    let mut wider = spec();
    wider.obs_dim = 4;
    let mut other = DdpgAgent::<WithHer>::new(&cfg, &wider, 0).unwrap();
    assert!(matches!(
        other.load(&path),
        Err(AgentError::SavedAgent { .. })
    ));
    // A wrong action buffer is its own error.
    let obs = Obs {
        observation: vec![0.0; 3],
        achieved_goal: vec![0.0; 3],
        desired_goal: vec![0.0; 3],
    };
    let err = loaded
        .act(&obs, ActMode::Greedy, &mut [0.0; 2])
        .unwrap_err();
    assert!(
        matches!(
            err,
            AgentError::ActionBuffer {
                expected: 3,
                got: 2
            }
        ),
        "{err}"
    );
}

#[test]
fn an_absurd_learning_rate_ends_the_run_with_diverged() {
    let cfg = DdpgHerConfig {
        critic_lr: 1e30,
        actor_lr: 1e30,
        ..small(vec![16])
    };
    let trainer = Trainer::new(TrainerConfig {
        max_epochs: 3,
        stop: StopRule::FirstReach { threshold: 0.85 },
        ..TrainerConfig::default()
    });
    let err = trainer
        .run(&PointReachConfig::default(), &cfg, 0, None, &mut |_| {})
        .unwrap_err();
    assert!(
        matches!(err, TrainError::Agent(AgentError::Diverged(_))),
        "{err}"
    );
}

#[test]
fn acting_with_reused_buffers_equals_a_fresh_forward_pass() {
    let mut agent = DdpgAgent::<WithHer>::new(&small(vec![32, 32]), &spec(), 3).unwrap();
    train_one_epoch(&mut agent);
    let mut a = [0.0f32; 3];
    for i in 0..50 {
        let x = i as f32 / 50.0;
        let obs = Obs {
            observation: vec![x, -x, 0.1],
            achieved_goal: vec![x, -x, 0.1],
            desired_goal: vec![0.3 - x, x, -0.2],
        };
        agent.act(&obs, ActMode::Greedy, &mut a).unwrap();
        let fresh = agent
            .greedy_actions(&obs.observation, &obs.desired_goal, 1)
            .unwrap();
        assert_eq!(a.to_vec(), fresh, "observation {i}");
        // A two-row batch in between must not leave anything behind.
        let two = agent
            .greedy_actions(
                &[x, 0.0, 0.0, 0.0, x, 0.0],
                &[0.1, 0.1, 0.1, -0.1, 0.0, 0.2],
                2,
            )
            .unwrap();
        assert_eq!(two.len(), 6);
    }
}

#[test]
fn training_gives_the_same_networks_on_one_thread_and_on_two() {
    // The critic and actor gradients run side by side when the pool has a second thread.
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut agent = DdpgAgent::<WithHer>::new(&small(vec![16, 16]), &spec(), 4).unwrap();
            train_one_epoch(&mut agent);
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("agent.json");
            agent.save(&path).unwrap();
            std::fs::read_to_string(path).unwrap()
        })
    };
    let (one, two) = (run(1), run(2));
    assert!(one.len() > 1000);
    assert!(one == two, "the networks differ between 1 and 2 threads");
}

#[test]
fn max_u_follows_the_tasks_symmetric_bound_and_asymmetric_bounds_need_it_set() {
    let aubo = gadrl_tasks::AuboReachConfig::default()
        .build(0)
        .unwrap()
        .spec()
        .clone();
    let agent = DdpgAgent::<WithHer>::new(&small(vec![8]), &aubo, 0).unwrap();
    assert!((agent.update_settings().max_u - 1.7).abs() < 1e-6);
    let agent = DdpgAgent::<WithHer>::new(&small(vec![8]), &spec(), 0).unwrap();
    assert_eq!(agent.update_settings().max_u, 1.0);

    let mut lopsided = spec();
    lopsided.action_low = vec![-1.0, -1.0, 0.0];
    let err = DdpgAgent::<WithHer>::new(&small(vec![8]), &lopsided, 0)
        .err()
        .expect("asymmetric bounds are refused without max_u");
    assert!(err.to_string().contains("max_u"), "{err}");
    let mut unequal = spec();
    unequal.action_low = vec![-1.0, -2.0, -1.0];
    unequal.action_high = vec![1.0, 2.0, 1.0];
    assert!(DdpgAgent::<WithHer>::new(&small(vec![8]), &unequal, 0).is_err());
    let set = DdpgHerConfig {
        max_u: Some(0.5),
        ..small(vec![8])
    };
    let agent = DdpgAgent::<WithHer>::new(&set, &lopsided, 0).unwrap();
    assert_eq!(agent.update_settings().max_u, 0.5);
}

#[test]
fn workers_multiply_the_episodes_and_the_batch_of_every_cycle() {
    let one = small(vec![8]);
    let four = DdpgHerConfig {
        workers: 4,
        ..small(vec![8])
    };
    // The trainer asks a `workers = 4` agent for 4 × the task's 20 epoch episodes.
    let run = |config: &DdpgHerConfig, episodes: usize| {
        let mut agent = DdpgAgent::<WithHer>::new(config, &spec(), 0).unwrap();
        let mut envs = VecEnv::from_config(
            &PointReachConfig::default(),
            gadrl_core::AgentConfig::n_envs(config),
            5,
        )
        .unwrap();
        let stats = agent
            .train_epoch(&mut envs, &EpochPlan { epoch: 1, episodes })
            .unwrap();
        (stats, agent.replay().len())
    };
    let (s1, stored1) = run(&one, 20);
    let (s4, stored4) = run(&four, 80);
    assert_eq!((s1.episodes, s4.episodes), (20, 80));
    assert_eq!((stored1, stored4), (20, 80));
    assert_eq!(s1.env_steps * 4, s4.env_steps);
    // The same 10 cycles × 3 updates, each update on 4 × 32 transitions.
    assert_eq!((s1.gradient_steps, s4.gradient_steps), (30, 30));
    assert_eq!(four.transitions_per_update(), 128);
    assert_eq!(gadrl_core::AgentConfig::workers(&four), 4);
}

#[test]
fn the_trainer_runs_workers_times_the_test_episodes() {
    let config = DdpgHerConfig {
        workers: 3,
        n_batches: 1,
        ..small(vec![8])
    };
    let trainer = Trainer::new(TrainerConfig {
        max_epochs: 1,
        n_test_episodes: 4,
        ..TrainerConfig::default()
    });
    let outcome = trainer
        .run(&PointReachConfig::default(), &config, 0, None, &mut |_| {})
        .unwrap();
    let r = &outcome.records[0];
    assert_eq!(r.episodes, 60, "3 × the 20 epoch episodes");
    // 12 test episodes: every success rate is a multiple of 1/12.
    let twelfths = r.test_success_rate * 12.0;
    assert!(
        (twelfths - twelfths.round()).abs() < 1e-9,
        "{}",
        r.test_success_rate
    );
    assert!(outcome.setup_s >= 0.0 && r.wall_s >= 0.0);
}

#[test]
fn a_learning_rate_of_zero_is_valid_and_trains_nothing() {
    let frozen = DdpgHerConfig {
        actor_lr: 0.0,
        critic_lr: 0.0,
        ..small(vec![8])
    };
    assert!(frozen.validate().is_ok());
    let mut agent = DdpgAgent::<WithHer>::new(&frozen, &spec(), 0).unwrap();
    let before = agent.networks().actor.snapshot();
    train_one_epoch(&mut agent);
    assert_eq!(agent.networks().actor.snapshot().params, before.params);
    assert!(DdpgHerConfig {
        actor_lr: -1e-3,
        ..small(vec![8])
    }
    .validate()
    .is_err());
}

#[test]
fn an_epoch_reports_its_losses_and_mean_q_under_fixed_names() {
    let mut agent = DdpgAgent::<WithHer>::new(&small(vec![8]), &spec(), 0).unwrap();
    let stats = train_one_epoch(&mut agent);
    let names: Vec<&str> = stats.diagnostics.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, gadrl_ddpg_her::DIAGNOSTICS);
    assert_eq!(
        gadrl_core::AgentConfig::diagnostic_names(&small(vec![8])),
        gadrl_ddpg_her::DIAGNOSTICS
    );
    let value = |name: &str| stats.diagnostics.iter().find(|(n, _)| n == name).unwrap().1;
    assert!(value("critic_loss") >= 0.0 && value("critic_loss").is_finite());
    // Sparse rewards in {−1, 0}: after a few updates the critic's Q is near its targets,
    // within the clip [−1/(1 − γ), 0] up to the untrained start.
    assert!(value("q_mean").is_finite() && value("q_mean") > -50.0 && value("q_mean") < 5.0);
    assert!(value("actor_loss").is_finite());
}
