//! The `sb3_1x` preset: Stable-Baselines3 1.4's DDPG as Sehgal et al. ran their plain-DDPG
//! baseline — its values and round trip; its schedule (no update inside an episode, and
//! after each finished episode as many updates of batch 100 as the episode's env steps,
//! once more than `learning_starts` steps were taken); and, by hand on fixed weights, the
//! order inside one update (the critic's Adam step before the actor's gradient, which goes
//! through the updated critic).

use gadrl_core::{ActMode, Agent, AgentConfig, EnvConfig, EnvSpec, EpochPlan, Hyperparams, VecEnv};
use gadrl_ddpg_her::{
    DdpgAgent, DdpgHerConfig, GradientSteps, HerStrategy, NoHer, PlainDdpgConfig, Preset, Schedule,
    TrainFreqUnit, Transitions, UpdateOrder,
};
use gadrl_nn::Init;

// ---------------------------------------------------------------------------------------
// The preset's values, serde and validation.
// ---------------------------------------------------------------------------------------

#[test]
fn preset_sb3_1x_is_sb3_with_batch_100_and_updates_per_finished_episode() {
    let c: PlainDdpgConfig = toml::from_str(r#"preset = "sb3_1x""#).expect("parses");
    assert_eq!(c, PlainDdpgConfig::sb3_1x());
    assert_eq!(c.preset, Preset::Sb3V1);
    assert_eq!(c.batch_size, 100);
    assert_eq!(c.schedule, Schedule::Steps);
    assert_eq!(
        (c.train_freq, c.train_freq_unit, c.gradient_steps),
        (1, TrainFreqUnit::Episode, GradientSteps::Collected)
    );
    assert_eq!(c.learning_starts, 100);
    assert_eq!(c.update_order, UpdateOrder::CriticFirst);
    // The rest is SB3's DDPG as the sb3 preset has it.
    assert_eq!(c.hidden, vec![400, 300]);
    assert_eq!((c.actor_lr, c.critic_lr), (1e-3, 1e-3));
    assert_eq!((c.gamma, c.polyak), (0.99, 0.995));
    assert_eq!(c.buffer_size, 1_000_000);
    assert_eq!((c.noise_eps, c.random_eps, c.action_l2), (0.1, 0.0, 0.0));
    assert!(!c.normalize && !c.clip_target);
    assert_eq!(c.init, Init::Torch {});
    assert_eq!(c.her.strategy, HerStrategy::None);
    c.validate().expect("the sb3_1x preset of ddpg is valid");
    assert_eq!(AgentConfig::n_envs(&c), 1);

    // Exactly these keys differ from sb3 (SB3 2.x changed DDPG's batch_size, train_freq and
    // gradient_steps defaults; everything else is the same).
    let (a, b) = (
        serde_json::to_value(PlainDdpgConfig::sb3()).expect("json"),
        serde_json::to_value(&c).expect("json"),
    );
    let (a, b) = (a.as_object().expect("table"), b.as_object().expect("table"));
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "same fields"
    );
    let mut differing: Vec<&str> = a
        .iter()
        .filter(|(k, v)| b[k.as_str()] != **v)
        .map(|(k, _)| k.as_str())
        .collect();
    differing.sort_unstable();
    assert_eq!(
        differing,
        ["batch_size", "gradient_steps", "preset", "train_freq_unit"]
    );
    // Written as SB3 writes them.
    assert_eq!(b["preset"], "sb3_1x");
    assert_eq!(b["gradient_steps"], -1);
    assert_eq!(b["train_freq_unit"], "episode");
    assert_eq!(b["update_order"], "critic_first");
    assert_eq!(a["gradient_steps"], 1);
    assert_eq!(a["train_freq_unit"], "step");
}

#[test]
fn sb3_1x_round_trips_exactly_and_its_new_fields_parse_and_set_by_key_path() {
    let changed = PlainDdpgConfig {
        batch_size: 64,
        train_freq: 3,
        gradient_steps: GradientSteps::Fixed(7),
        update_order: UpdateOrder::Simultaneous,
        ..PlainDdpgConfig::sb3_1x()
    };
    for config in [PlainDdpgConfig::sb3_1x(), changed] {
        let json = serde_json::to_string(&config).expect("serialises");
        let back: PlainDdpgConfig = serde_json::from_str(&json).expect("deserialises");
        assert_eq!(back, config);
        assert_eq!(serde_json::to_string(&back).expect("serialises"), json);
        let text = toml::to_string(&config).expect("toml");
        let back: PlainDdpgConfig = toml::from_str(&text).expect("toml back");
        assert_eq!(back, config, "{text}");
    }
    // Through the registry, as a config file's [agent] table.
    #[derive(serde::Deserialize)]
    struct File {
        agent: Box<dyn AgentConfig>,
    }
    let file: File =
        toml::from_str("[agent]\ntype = \"ddpg\"\npreset = \"sb3_1x\"\n").expect("file");
    let mut want = serde_json::to_value(PlainDdpgConfig::sb3_1x()).expect("json");
    want["type"] = "ddpg".into();
    assert_eq!(serde_json::to_value(&file.agent).expect("json"), want);

    // Beside another preset, the new fields take SB3's spelling.
    let c: PlainDdpgConfig = toml::from_str(
        "preset = \"sb3\"\ntrain_freq_unit = \"episode\"\ngradient_steps = -1\nbatch_size = 100",
    )
    .expect("parses");
    assert_eq!(
        c,
        PlainDdpgConfig {
            preset: Preset::Sb3,
            ..PlainDdpgConfig::sb3_1x()
        }
    );
    let hp: Hyperparams = [
        ("gradient_steps", serde_json::json!(-1)),
        ("train_freq_unit", serde_json::json!("episode")),
        ("update_order", serde_json::json!("simultaneous")),
    ]
    .into_iter()
    .collect();
    let set = hp.apply(&PlainDdpgConfig::sb3()).expect("applies");
    assert_eq!(
        (set.gradient_steps, set.train_freq_unit, set.update_order),
        (
            GradientSteps::Collected,
            TrainFreqUnit::Episode,
            UpdateOrder::Simultaneous
        )
    );
    let set = Hyperparams::from_iter([("gradient_steps", serde_json::json!(4))])
        .apply(&PlainDdpgConfig::sb3_1x())
        .expect("applies");
    assert_eq!(set.gradient_steps, GradientSteps::Fixed(4));
}

#[test]
fn bad_values_of_the_new_fields_are_errors_naming_the_field() {
    let parse = |text: &str| {
        toml::from_str::<PlainDdpgConfig>(text)
            .expect_err(text)
            .to_string()
    };
    let err = parse("preset = \"sb3_1x\"\ngradient_steps = -2");
    assert!(
        err.contains("`gradient_steps`") && err.contains("-1"),
        "{err}"
    );
    let err = parse("preset = \"sb3_1x\"\ngradient_steps = \"all\"");
    assert!(err.contains("`gradient_steps`"), "{err}");
    let err = parse("preset = \"sb3_1x\"\ntrain_freq_unit = \"epoch\"");
    assert!(
        err.contains("`train_freq_unit`") && err.contains("epoch"),
        "{err}"
    );
    let err = parse("preset = \"sb3_1x\"\nupdate_order = \"actor_first\"");
    assert!(err.contains("`update_order`"), "{err}");
    let err = parse("preset = \"sb3_2x\"");
    assert!(err.contains("`preset`") && err.contains("sb3_1x"), "{err}");

    // 0 gradient steps parses (it is an integer) and fails validation at the field.
    let c: PlainDdpgConfig =
        toml::from_str("preset = \"sb3_1x\"\ngradient_steps = 0").expect("parses");
    let err = c.validate().expect_err("0 gradient steps");
    assert_eq!(err.path, "gradient_steps");
    assert!(err.message.contains("-1"), "{}", err.message);
    let c = PlainDdpgConfig {
        train_freq: 0,
        ..PlainDdpgConfig::sb3_1x()
    };
    assert_eq!(c.validate().map_err(|e| e.path), Err("train_freq".into()));
}

#[test]
fn ddpg_her_with_the_sb3_1x_preset_is_a_config_error_at_preset() {
    let c: DdpgHerConfig = toml::from_str(r#"preset = "sb3_1x""#).expect("parses");
    assert_eq!(c.her.strategy, HerStrategy::Future);
    let err = c.validate().expect_err("sb3_1x has no HER");
    assert_eq!(err.path, "preset");
    assert!(
        err.message.contains("sb3_1x") && err.message.contains("type = \"ddpg\""),
        "{}",
        err.message
    );
    assert_eq!(
        DdpgHerConfig::sb3_1x().validate().map_err(|e| e.path),
        Err("preset".into())
    );
    let c: DdpgHerConfig =
        toml::from_str("preset = \"sb3_1x\"\nher = { strategy = \"none\", k = 4.0 }")
            .expect("parses");
    c.validate().expect("no HER, valid");
}

// ---------------------------------------------------------------------------------------
// The schedule: updates only between episodes, as many as the episode's steps, batch 100.
// ---------------------------------------------------------------------------------------

/// sb3_1x with small networks (the batch stays 100).
fn small_1x(learning_starts: usize) -> PlainDdpgConfig {
    PlainDdpgConfig {
        hidden: vec![16, 16],
        learning_starts,
        ..PlainDdpgConfig::sb3_1x()
    }
}

fn build(config: &PlainDdpgConfig, seed: u64) -> (DdpgAgent<NoHer>, VecEnv) {
    let task = gadrl_tasks::PointReachConfig::default();
    let spec = task.build(0).expect("task").spec().clone();
    let agent = DdpgAgent::<NoHer>::new(config, &spec, seed).expect("agent");
    let envs = VecEnv::from_config(&task, AgentConfig::n_envs(config), 5).expect("envs");
    (agent, envs)
}

/// Gradient steps of each of `n` one-episode epochs (point_reach: T = 50).
fn updates_per_episode(agent: &mut DdpgAgent<NoHer>, envs: &mut VecEnv, n: usize) -> Vec<u64> {
    (1..=n)
        .map(|epoch| {
            let stats = agent
                .train_epoch(
                    envs,
                    &EpochPlan {
                        epoch: epoch as u32,
                        episodes: 1,
                    },
                )
                .expect("epoch");
            assert_eq!((stats.episodes, stats.env_steps), (1, 50));
            stats.gradient_steps
        })
        .collect()
}

#[test]
fn after_each_episode_as_many_updates_of_batch_100_as_its_env_steps() {
    // learning_starts 100: after episode 2 the count is 100, not > 100 — no update yet;
    // from episode 3 on, 50 after each.
    let (mut agent, mut envs) = build(&small_1x(100), 1);
    assert_eq!(
        envs.len(),
        1,
        "one env, as SB3 1.x's episodic training requires"
    );
    assert_eq!(
        updates_per_episode(&mut agent, &mut envs, 5),
        [0, 0, 50, 50, 50]
    );
    assert_eq!(agent.steps_taken(), 250);
    let batch = agent.last_batch();
    assert_eq!(batch.len, 100, "batch_size 100");
    assert_eq!(
        (batch.obs.len(), batch.actions.len(), batch.rewards.len()),
        (300, 300, 100)
    );

    // The warm-up ends inside episode 3 (120): all of its 50 steps are trained on after it,
    // not the 30 beyond the warm-up (SB3 checks num_timesteps > learning_starts after the
    // rollout and then trains rollout.episode_timesteps).
    let (mut agent, mut envs) = build(&small_1x(120), 1);
    assert_eq!(updates_per_episode(&mut agent, &mut envs, 3), [0, 0, 50]);
    let (mut agent, mut envs) = build(&small_1x(99), 1);
    assert_eq!(updates_per_episode(&mut agent, &mut envs, 3), [0, 50, 50]);
    let (mut agent, mut envs) = build(&small_1x(0), 1);
    assert_eq!(updates_per_episode(&mut agent, &mut envs, 2), [50, 50]);

    // An epoch of 4 episodes: 200 env steps, updates after episodes 3 and 4.
    let (mut agent, mut envs) = build(&small_1x(100), 1);
    let stats = agent
        .train_epoch(
            &mut envs,
            &EpochPlan {
                epoch: 1,
                episodes: 4,
            },
        )
        .expect("epoch");
    assert_eq!((stats.env_steps, stats.gradient_steps), (200, 100));
    assert_eq!(agent.last_batch().len, 100);

    // train_freq = 2 episodes: a rollout of 2 episodes (100 steps) then 100 updates, the
    // rollout spanning epochs.
    let config = PlainDdpgConfig {
        train_freq: 2,
        ..small_1x(0)
    };
    let (mut agent, mut envs) = build(&config, 1);
    assert_eq!(
        updates_per_episode(&mut agent, &mut envs, 4),
        [0, 100, 0, 100]
    );
}

/// The stored actions of the `steps` schedule's episode `episode` (0-based, T = 50) and
/// whether each equals the greedy action of `reference` at its observation.
fn matches_greedy(
    trained: &DdpgAgent<NoHer>,
    reference: &DdpgAgent<NoHer>,
    episode: usize,
) -> Vec<bool> {
    let replay = trained.transition_replay();
    (episode * 50..(episode + 1) * 50)
        .map(|i| {
            let t = replay.get(i).expect("stored");
            let greedy = reference
                .greedy_actions(t.obs, t.goal, 1)
                .expect("greedy action");
            greedy == t.action
        })
        .collect()
}

#[test]
fn no_update_happens_inside_an_episode() {
    // Noise 0 and no warm-up: every stored action is the greedy action of the weights at the
    // time it was taken.
    let config = PlainDdpgConfig {
        noise_eps: 0.0,
        ..small_1x(0)
    };
    let dir = tempfile::tempdir().expect("tempdir");
    let (mut agent, mut envs) = build(&config, 2);
    for episode in 0..3 {
        // The weights as the episode begins, kept in a second agent.
        let path = dir.path().join(format!("before_{episode}.json"));
        agent.save(&path).expect("saved");
        let (mut before, _) = build(&config, 9);
        before.load(&path).expect("loaded");
        let stats = agent
            .train_epoch(
                &mut envs,
                &EpochPlan {
                    epoch: episode as u32 + 1,
                    episodes: 1,
                },
            )
            .expect("epoch");
        assert_eq!(stats.gradient_steps, 50, "episode {episode}");
        // Every action of the episode came from the weights it began with...
        let same = matches_greedy(&agent, &before, episode);
        assert!(same.iter().all(|&s| s), "episode {episode}: {same:?}");
        // ...and the 50 updates after it changed the policy.
        let changed = matches_greedy(&agent, &agent, episode);
        assert!(
            changed.iter().filter(|&&s| !s).count() > 40,
            "episode {episode}: the updates changed no action: {changed:?}"
        );
    }

    // The contrast: SB3 2.x's per-step schedule changes the policy inside the episode, and
    // the same check sees it.
    let per_step = PlainDdpgConfig {
        train_freq_unit: TrainFreqUnit::Step,
        gradient_steps: GradientSteps::Fixed(1),
        ..config
    };
    let (mut agent, mut envs) = build(&per_step, 2);
    let path = dir.path().join("before_per_step.json");
    agent.save(&path).expect("saved");
    let (mut before, _) = build(&per_step, 9);
    before.load(&path).expect("loaded");
    let stats = agent
        .train_epoch(
            &mut envs,
            &EpochPlan {
                epoch: 1,
                episodes: 1,
            },
        )
        .expect("epoch");
    assert_eq!(stats.gradient_steps, 50);
    let same = matches_greedy(&agent, &before, 0);
    assert!(same[0], "the first action precedes every update");
    assert!(
        same.iter().filter(|&&s| !s).count() > 40,
        "per-step updates change the actions inside the episode: {same:?}"
    );
}

// ---------------------------------------------------------------------------------------
// One update by hand: critic step, then the actor's gradient through the updated critic.
// ---------------------------------------------------------------------------------------

/// An independent f64 MLP: parameters `[w0, b0, w1, b1, …]`, `w` row-major (input, output)
/// as gadrl-nn lays them out; ReLU hidden layers, linear output.
#[derive(Clone, Debug)]
struct Net {
    sizes: Vec<usize>,
    p: Vec<Vec<f64>>,
}

impl Net {
    fn from(mlp: &gadrl_nn::Mlp) -> Self {
        Net {
            sizes: mlp.sizes().to_vec(),
            p: mlp
                .params()
                .iter()
                .map(|b| b.iter().map(|&x| f64::from(x)).collect())
                .collect(),
        }
    }

    /// Every layer's input (the last entry is the output).
    fn forward(&self, x: &[f64]) -> Vec<Vec<f64>> {
        let layers = self.sizes.len() - 1;
        let mut acts = vec![x.to_vec()];
        for l in 0..layers {
            let (i, o) = (self.sizes[l], self.sizes[l + 1]);
            let (w, b) = (&self.p[2 * l], &self.p[2 * l + 1]);
            let h = &acts[l];
            let mut out: Vec<f64> = (0..o)
                .map(|j| b[j] + (0..i).map(|k| h[k] * w[k * o + j]).sum::<f64>())
                .collect();
            if l + 1 < layers {
                out.iter_mut().for_each(|v| *v = v.max(0.0));
            }
            acts.push(out);
        }
        acts
    }

    /// Adds d(loss)/d(params) into `grads` for a row whose output gradient is `d_out`;
    /// returns d(loss)/d(input).
    fn backward(&self, acts: &[Vec<f64>], d_out: &[f64], grads: &mut [Vec<f64>]) -> Vec<f64> {
        let layers = self.sizes.len() - 1;
        let mut d = d_out.to_vec();
        for l in (0..layers).rev() {
            let (i, o) = (self.sizes[l], self.sizes[l + 1]);
            if l + 1 < layers {
                for (dj, a) in d.iter_mut().zip(&acts[l + 1]) {
                    if *a <= 0.0 {
                        *dj = 0.0;
                    }
                }
            }
            let w = &self.p[2 * l];
            for k in 0..i {
                for j in 0..o {
                    grads[2 * l][k * o + j] += acts[l][k] * d[j];
                }
            }
            for j in 0..o {
                grads[2 * l + 1][j] += d[j];
            }
            d = (0..i)
                .map(|k| (0..o).map(|j| w[k * o + j] * d[j]).sum())
                .collect();
        }
        d
    }

    fn zeros(&self) -> Vec<Vec<f64>> {
        self.p.iter().map(|b| vec![0.0; b.len()]).collect()
    }

    /// PyTorch's Adam, first step from zero moments: `p −= lr·m̂/(√v̂ + eps)`.
    fn adam_first_step(&mut self, grads: &[Vec<f64>], lr: f64) {
        let (b1, b2, eps) = (0.9f64, 0.999f64, 1e-8);
        for (p, g) in self.p.iter_mut().zip(grads) {
            for (x, &g) in p.iter_mut().zip(g) {
                let (m, v) = ((1.0 - b1) * g, (1.0 - b2) * g * g);
                let (m_hat, v_hat) = (m / (1.0 - b1), v / (1.0 - b2));
                *x -= lr * m_hat / (v_hat.sqrt() + eps);
            }
        }
    }
}

/// One row of a batch: observation, goal, action, reward, next observation (1-D each).
type Row = (f64, f64, f64, f64, f64);

/// The critic's gradient of mean (Q(u, o, g) − y)², y = r + γ·Q'(tanh(π'(o', g)), o', g).
fn critic_gradient(critic: &Net, targets: (&Net, &Net), gamma: f64, rows: &[Row]) -> Vec<Vec<f64>> {
    let (actor_t, critic_t) = targets;
    let n = rows.len() as f64;
    let mut grads = critic.zeros();
    for &(o, g, u, r, o2) in rows {
        let u2 = actor_t.forward(&[o2, g]).last().expect("out")[0].tanh();
        let y = r + gamma * critic_t.forward(&[u2, o2, g]).last().expect("out")[0];
        let acts = critic.forward(&[u, o, g]);
        let q = acts.last().expect("out")[0];
        critic.backward(&acts, &[2.0 * (q - y) / n], &mut grads);
    }
    grads
}

/// The actor's gradient of −mean Q(tanh(π(o, g)), o, g) through `critic`.
fn actor_gradient(actor: &Net, critic: &Net, rows: &[Row]) -> Vec<Vec<f64>> {
    let n = rows.len() as f64;
    let mut grads = actor.zeros();
    let mut unused = critic.zeros();
    for &(o, g, ..) in rows {
        let a_acts = actor.forward(&[o, g]);
        let u = a_acts.last().expect("out")[0].tanh();
        let c_acts = critic.forward(&[u, o, g]);
        let d_in = critic.backward(&c_acts, &[-1.0 / n], &mut unused);
        actor.backward(&a_acts, &[d_in[0] * (1.0 - u * u)], &mut grads);
    }
    grads
}

fn set(mlp: &mut gadrl_nn::Mlp, values: &[&[f32]]) {
    mlp.update_params(|p| {
        assert_eq!(p.len(), values.len());
        for (b, v) in p.iter_mut().zip(values) {
            assert_eq!(b.len(), v.len());
            b.copy_from_slice(v);
        }
    });
}

fn max_difference(a: &[Vec<f32>], b: &Net) -> f64 {
    a.iter()
        .flatten()
        .zip(b.p.iter().flatten())
        .map(|(&x, &y)| (f64::from(x) - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn one_update_steps_the_critic_before_the_actor_gradient_through_it() {
    // 1-D point_reach: o, g, u of one dimension each; hidden [1]. Critic
    // Q = w·relu(a·u + b·o + c·g + d) + e, actor π = tanh(v·relu(p·o + q·g + r) + s).
    let task = gadrl_tasks::PointReachConfig {
        dim: 1,
        ..Default::default()
    };
    let spec: EnvSpec = task.build(0).expect("task").spec().clone();
    assert_eq!((spec.obs_dim, spec.goal_dim, spec.action_dim), (1, 1, 1));
    // A critic step of 1 (Adam's first step is lr·sign(gradient)) flips the sign of
    // ∂Q/∂u = w·a from 2·0.5 to 1·(−0.5): the actor's gradient through the updated critic
    // points the other way than through the old one.
    let agent_with = |order: UpdateOrder| {
        let config = PlainDdpgConfig {
            hidden: vec![1],
            critic_lr: 1.0,
            actor_lr: 0.1,
            update_order: order,
            ..PlainDdpgConfig::sb3_1x()
        };
        let mut agent = DdpgAgent::<NoHer>::new(&config, &spec, 0).expect("agent");
        let nets = agent.networks_mut();
        let critic: [&[f32]; 4] = [&[0.5, 0.1, 0.1], &[2.0], &[2.0], &[0.0]];
        let actor: [&[f32]; 4] = [&[0.3, 0.3], &[0.1], &[1.0], &[0.0]];
        for net in [&mut nets.critic, &mut nets.critic_target] {
            set(net, &critic);
        }
        for net in [&mut nets.actor, &mut nets.actor_target] {
            set(net, &actor);
        }
        agent
    };
    let rows: [Row; 2] = [(0.5, 0.2, 0.5, -1.0, 0.6), (0.3, -0.1, 0.4, -1.0, 0.4)];
    let batch = Transitions {
        len: 2,
        obs: rows.iter().map(|r| r.0 as f32).collect(),
        goals: rows.iter().map(|r| r.1 as f32).collect(),
        actions: rows.iter().map(|r| r.2 as f32).collect(),
        rewards: rows.iter().map(|r| r.3 as f32).collect(),
        next_obs: rows.iter().map(|r| r.4 as f32).collect(),
        ..Transitions::default()
    };

    // By hand, in f64.
    let mut agent = agent_with(UpdateOrder::CriticFirst);
    let (actor0, critic0) = (
        Net::from(&agent.networks().actor),
        Net::from(&agent.networks().critic),
    );
    let gamma = 0.99;
    let mut critic1 = critic0.clone();
    critic1.adam_first_step(
        &critic_gradient(&critic0, (&actor0, &critic0), gamma, &rows),
        1.0,
    );
    let mut actor_first = actor0.clone(); // SB3: through the updated critic
    actor_first.adam_first_step(&actor_gradient(&actor0, &critic1, &rows), 0.1);
    let mut actor_joint = actor0.clone(); // through the critic before its step
    actor_joint.adam_first_step(&actor_gradient(&actor0, &critic0, &rows), 0.1);
    let apart = actor_first
        .p
        .iter()
        .flatten()
        .zip(actor_joint.p.iter().flatten())
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(apart > 0.19, "the two orders must differ here: {apart}");
    assert!(
        critic1.p[0][0] < 0.0 && critic1.p[2][0] > 0.0,
        "∂Q/∂u flipped sign: {:?}",
        critic1.p
    );

    // The agent (sb3_1x: critic first) gives the former, not the latter.
    agent.update_on(&batch).expect("update");
    let nets = agent.networks();
    let tol = 1e-5;
    assert!(max_difference(nets.critic.params(), &critic1) < tol);
    let to_first = max_difference(nets.actor.params(), &actor_first);
    let to_joint = max_difference(nets.actor.params(), &actor_joint);
    assert!(
        to_first < tol,
        "actor {:?} vs by hand {:?}",
        nets.actor.params(),
        actor_first.p
    );
    assert!(to_joint > 0.19, "{to_joint}");
    // No target update inside a gradient step.
    assert!(max_difference(nets.critic_target.params(), &critic0) == 0.0);
    assert!(max_difference(nets.actor_target.params(), &actor0) == 0.0);

    // The same agent with baselines' simultaneous order gives the latter, so the check above
    // tells the two orders apart.
    let mut agent = agent_with(UpdateOrder::Simultaneous);
    agent.update_on(&batch).expect("update");
    let nets = agent.networks();
    assert!(max_difference(nets.critic.params(), &critic1) < tol);
    assert!(max_difference(nets.actor.params(), &actor_joint) < tol);
    assert!(max_difference(nets.actor.params(), &actor_first) > 0.19);

    // And the acting path reads the stepped actor.
    let mut agent = agent_with(UpdateOrder::CriticFirst);
    agent.update_on(&batch).expect("update");
    let obs = gadrl_core::Obs {
        observation: vec![0.5],
        achieved_goal: vec![0.5],
        desired_goal: vec![0.2],
    };
    let mut u = [0.0f32];
    agent.act(&obs, ActMode::Greedy, &mut u).expect("acts");
    let want = actor_first.forward(&[0.5, 0.2]).last().expect("out")[0].tanh();
    assert!((f64::from(u[0]) - want).abs() < 1e-5, "{} vs {want}", u[0]);
}

#[test]
fn the_sb3_presets_share_the_critic_first_update_and_baselines_keeps_its_own() {
    assert_eq!(
        PlainDdpgConfig::sb3().update_order,
        UpdateOrder::CriticFirst
    );
    assert_eq!(
        PlainDdpgConfig::sb3_1x().update_order,
        UpdateOrder::CriticFirst
    );
    assert_eq!(
        PlainDdpgConfig::default().update_order,
        UpdateOrder::Simultaneous
    );
    assert_eq!(
        DdpgHerConfig::default().update_order,
        UpdateOrder::Simultaneous
    );
    let (agent, _) = build(&small_1x(100), 0);
    assert_eq!(agent.update_settings().order, UpdateOrder::CriticFirst);
}
