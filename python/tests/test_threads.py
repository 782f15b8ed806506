"""One env called from two Python threads: each call finishes or raises RuntimeError, never a
deadlock (a Rust lock was held while the interpreter's lock was released, so a second thread
blocked in it holding the interpreter's lock, and the first could never return)."""

import threading

import gadrl
import numpy as np


def hammer(calls, n_threads=2, rounds=300):
    """Runs `calls` on `n_threads` threads at once; returns what each thread ended with."""
    ended = [None] * n_threads
    start = threading.Barrier(n_threads)

    def work(k):
        start.wait()
        contended = 0
        try:
            for _ in range(rounds):
                try:
                    calls()
                except RuntimeError as e:
                    assert "in use by another thread" in str(e), e
                    contended += 1
            ended[k] = ("done", contended)
        except BaseException as e:  # noqa: BLE001 - reported below
            ended[k] = ("error", repr(e))

    threads = [threading.Thread(target=work, args=(k,), daemon=True) for k in range(n_threads)]
    for t in threads:
        t.start()
    for t in threads:
        # An upper bound only: a deadlock never ends.
        t.join(timeout=120)
    assert not any(t.is_alive() for t in threads), "two threads on one env deadlocked"
    return ended


def test_two_threads_on_one_env_finish_or_get_runtime_error():
    env = gadrl.make("rapier.fetch_reach").unwrapped
    raw = env._env
    raw.reset(1)
    action = np.zeros(4, np.float32).tobytes()

    goals = np.zeros((8, 3), np.float32).tobytes()

    def calls():
        # A step past the episode's end raises ResetNeeded; reset then, as a user would.
        try:
            raw.step(action)
        except gadrl.ResetNeeded:
            raw.reset(None)
        raw.compute_rewards(goals, goals)

    ended = hammer(calls)
    assert all(e[0] == "done" for e in ended), ended


def test_two_threads_on_one_vector_env_finish_or_get_runtime_error():
    venv = gadrl.make_vec("rapier.fetch_reach", 3, threads=2)
    venv.reset(seed=1)
    actions = np.zeros((3, 4), np.float32)

    def calls():
        venv.step(actions)
        assert venv._envs.num_envs == 3

    ended = hammer(calls)
    assert all(e[0] == "done" for e in ended), ended
