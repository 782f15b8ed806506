"""One env called from two Python threads: each call finishes or raises RuntimeError, never a
deadlock. (A Rust lock was held while the interpreter's lock was released, so a second
thread blocked in it holding the interpreter's lock, and the first could never return: the
whole interpreter hung, so each case runs in a child process that a timeout can end.)"""

import json
import subprocess
import sys

import pytest

HAMMER = """
import json, threading
import gadrl
import numpy as np

def hammer(calls, n_threads=2, rounds=300):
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
            ended[k] = ["done", contended]
        except BaseException as e:
            ended[k] = ["error", repr(e)]

    threads = [threading.Thread(target=work, args=(k,)) for k in range(n_threads)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return ended

if CASE == "env":
    raw = gadrl.make("rapier.fetch_reach").unwrapped._env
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
else:
    venv = gadrl.make_vec("rapier.fetch_reach", 3, threads=2)
    venv.reset(seed=1)
    actions = np.zeros((3, 4), np.float32)

    def calls():
        venv.step(actions)
        assert venv._envs.num_envs == 3

print(json.dumps(hammer(calls)))
"""


@pytest.mark.parametrize("case", ["env", "vector env"])
def test_two_threads_on_one_env_finish_or_get_runtime_error(case):
    script = f"CASE = {case!r}\n" + HAMMER
    try:
        # An upper bound only: a deadlock never ends.
        done = subprocess.run(
            [sys.executable, "-c", script], capture_output=True, text=True, timeout=180
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"two threads on one {case} deadlocked")
    assert done.returncode == 0, done.stderr
    ended = json.loads(done.stdout.strip().splitlines()[-1])
    assert all(e[0] == "done" for e in ended), ended
