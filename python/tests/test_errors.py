"""Bad input raises the named Python exception, never crashes the interpreter."""

import math

import gadrl
import numpy as np
import pytest


def fetch_push():
    env = gadrl.make("rapier.fetch_push")
    env.reset(seed=0)
    return env


CONFIG_CASES = [
    # (what, call, key the ConfigError names)
    ("unknown task", lambda: gadrl.make("rapier.fetch_pushh"), "task"),
    ("MuJoCo task", lambda: gadrl.make("mujoco.fetch_push"), "task"),
    ("unknown gym id", lambda: gadrl.make("gadrl/FetchPush-v9"), "task"),
    ("unknown field", lambda: gadrl.make("rapier.fetch_push", rewrd="dense"), "rewrd"),
    ("bad value", lambda: gadrl.make("rapier.fetch_push", reward="denser"), "reward"),
    ("wrong type", lambda: gadrl.make("rapier.fetch_push", reward=3), "reward"),
    ("NaN field", lambda: gadrl.make("point_reach", distance_threshold=float("nan")), None),
    ("vector unknown field", lambda: gadrl.make_vec("rapier.fetch_push", 2, rewrd=1), "rewrd"),
    ("GA population 0", lambda: gadrl.GA(population=0), "population"),
    ("GA mutation rate 2", lambda: gadrl.GA(mutation_rate=2.0), "mutation_rate"),
    ("GA unknown scheme", lambda: gadrl.GA(scheme="nope"), "scheme"),
    ("GA unknown field", lambda: gadrl.GA(populaton=8), None),
    ("unknown space", lambda: gadrl.GA("paper7"), "space"),
    ("empty range", lambda: gadrl.GA([{"key": "gamma", "low": 1.0, "high": 0.5}]), "space[0].high"),
    ("unknown optimizer", lambda: gadrl.Optimizer("hyperband"), None),
    ("unknown encoding", lambda: gadrl.GA(encoding="gray"), "encoding"),
    ("keep 0", lambda: gadrl.GA(keep=0), "keep"),
]


@pytest.mark.parametrize("what,call,key", CONFIG_CASES, ids=[c[0] for c in CONFIG_CASES])
def test_bad_configs_raise_config_error_naming_the_key(what, call, key):
    with pytest.raises(gadrl.ConfigError) as e:
        call()
    assert isinstance(e.value, ValueError)
    if key is not None:
        assert e.value.key == key, (str(e.value), e.value.key)
        assert f"`{key}`" in str(e.value)


def told_twice():
    ga = gadrl.GA(population=4, generations=1, seed=0)
    c = ga.ask()[0]
    ga.tell(c, 0.5)
    ga.tell(c, 0.5)


def tell_nan():
    ga = gadrl.GA(population=4, generations=1, seed=0)
    ga.tell(ga.ask()[0], math.nan)


def vector_nan():
    v = gadrl.make_vec("rapier.fetch_push", 2)
    v.reset(seed=0)
    v.step(np.array([[0, 0, 0, 0], [0, math.inf, 0, 0]]))


CASES = [
    ("action of wrong shape", lambda: fetch_push().step(np.zeros(3)), ValueError, "shape"),
    ("action with NaN", lambda: fetch_push().step(np.array([0, math.nan, 0, 0])), ValueError, "non-finite"),
    ("action too large for float32", lambda: fetch_push().step(np.array([1e300, 0, 0, 0])), ValueError, "non-finite"),
    ("action of strings", lambda: fetch_push().step(["a", "b", "c", "d"]), ValueError, ""),
    ("step before reset", lambda: gadrl.make("rapier.fetch_push").step(np.zeros(4)), gadrl.ResetNeeded, "reset"),
    ("negative seed", lambda: gadrl.make("point_reach").reset(seed=-1), ValueError, "seed"),
    ("seed of 2**64", lambda: gadrl.make("point_reach").reset(seed=2**64), ValueError, "seed"),
    ("string seed", lambda: gadrl.make("point_reach").reset(seed="1"), TypeError, "seed"),
    ("reset options", lambda: gadrl.make("point_reach").reset(options={"x": 1}), ValueError, "options"),
    ("goal shapes differ", lambda: fetch_push().compute_reward(np.zeros((2, 3)), np.zeros((3, 3)), None), ValueError, "shape"),
    ("goal of wrong width", lambda: fetch_push().compute_reward(np.zeros(4), np.zeros(4), None), ValueError, "shape"),
    ("render mode human", lambda: gadrl.make("rapier.fetch_push", render_mode="human"), ValueError, "render_mode"),
    ("no envs", lambda: gadrl.make_vec("point_reach", 0), ValueError, "num_envs"),
    ("vector action of wrong shape", lambda: gadrl.make_vec("point_reach", 2).step(np.zeros((2, 2))), ValueError, "shape"),
    ("vector action with inf", vector_nan, ValueError, "env 1"),
    ("vector seeds of wrong count", lambda: gadrl.make_vec("point_reach", 2).reset(seed=[1, 2, 3]), ValueError, "seeds"),
    ("expert of a task without one", lambda: gadrl.expert("rapier.aubo_reach_dynamic2"), gadrl.ConfigError, "unknown"),
    ("expert given a wrong observation", lambda: gadrl.expert("rapier.fetch_push")({"observation": np.zeros(3), "achieved_goal": np.zeros(3), "desired_goal": np.zeros(3)}), ValueError, "shape"),
    ("tell an unasked index", lambda: gadrl.GA(population=4, generations=1).tell(99, 0.5), ValueError, "#99"),
    ("tell twice", told_twice, ValueError, "#"),
    ("tell NaN", tell_nan, ValueError, "finite"),
    ("state that is not one", lambda: gadrl.Optimizer.from_state("{}"), gadrl.GadrlError, "state"),
    ("state that is not JSON", lambda: gadrl.Optimizer.from_state("{"), gadrl.GadrlError, "state"),
    ("missing study file", lambda: gadrl.run_study("/nonexistent/study.toml", out="/tmp/x"), gadrl.ConfigError, "cannot read"),
    ("report of an empty directory", lambda: gadrl.read_report("/"), FileNotFoundError, "report.md"),
    ("unknown CLI flag", lambda: gadrl._gadrl.run_cli(["run", "--frobnicate"]), ValueError, "frobnicate"),
]


@pytest.mark.parametrize("what,call,exc,words", CASES, ids=[c[0] for c in CASES])
def test_bad_input_raises_the_named_exception(what, call, exc, words):
    with pytest.raises(exc) as e:
        call()
    assert words in str(e.value)
