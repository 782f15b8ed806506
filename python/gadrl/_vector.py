"""Many envs of one task as a ``gymnasium.vector.VectorEnv``, stepped in Rust on threads."""

from __future__ import annotations

import json
from typing import Any, Optional, Sequence, Union

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _gadrl
from ._envs import Obs, action_space, as_obs, check_seed, fields_json, goal_rewards, goal_spaces
from ._registry import task_of


class GadrlVectorEnv(VectorEnv):
    """``num_envs`` envs of a gadrl task, stepped together in Rust on ``threads`` threads
    (default one per core) with the interpreter's lock released; results arrive as one NumPy
    array per quantity.

    Autoreset is Gymnasium 1.x's default, ``AutoresetMode.NEXT_STEP``: the step after an
    env's episode ends resets that env (its action is ignored, its reward 0, its flags
    false) and returns the new episode's first observation. ``infos["is_success"]`` (with
    its mask ``infos["_is_success"]``) holds each stepped env's success.
    """

    metadata: dict[str, Any] = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        task: str,
        num_envs: int,
        threads: Optional[int] = None,
        render_mode: Optional[str] = None,
        max_episode_steps: Optional[int] = None,
        **fields: Any,
    ) -> None:
        if render_mode is not None:
            raise ValueError("gadrl's vector envs do not render; render a single env instead")
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)):
            raise TypeError(f"num_envs must be an int, got {type(num_envs).__name__}")
        if threads is not None and (isinstance(threads, bool) or int(threads) < 1):
            raise ValueError(f"threads must be at least 1, got {threads}")
        self.task = task_of(task)
        self._envs = _gadrl.VecEnv(self.task, fields_json(fields), int(num_envs), 0, threads)
        self.task_spec: dict[str, Any] = json.loads(self._envs.spec_json())
        # gymnasium.make_vec passes the registered limit; the envs truncate there themselves.
        limit = self.task_spec["max_episode_steps"]
        if max_episode_steps is not None and max_episode_steps != limit:
            raise ValueError(
                f"{self.task} truncates its episodes at {limit} steps; max_episode_steps="
                f"{max_episode_steps} is not supported by its vector env"
            )
        self.num_envs = int(num_envs)
        self.single_observation_space = goal_spaces(self.task_spec)
        self.single_action_space = action_space(self.task_spec)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.render_mode = None
        self._action_shape = (self.num_envs, *self.single_action_space.shape)

    @property
    def threads(self) -> int:
        """The threads that step the envs."""
        return self._envs.threads

    def reset(
        self,
        *,
        seed: Optional[Union[int, Sequence[Optional[int]]]] = None,
        options: Optional[dict[str, Any]] = None,
    ) -> tuple[Obs, dict[str, Any]]:
        """Resets every env: ``seed`` an int seeds env ``i`` with ``seed + i``, a list gives
        each env its own (``None``: continue its stream)."""
        if options:
            raise ValueError(f"{self.task} takes no reset options, got {sorted(options)}")
        if seed is None:
            seeds: list[Optional[int]] = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            seeds = [check_seed(int(seed) + i) for i in range(self.num_envs)]
        else:
            seeds = [check_seed(s) for s in seed]
            if len(seeds) != self.num_envs:
                raise ValueError(f"reset got {len(seeds)} seeds for {self.num_envs} envs")
        if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
            self._np_random, self._np_random_seed = np.random.default_rng(int(seed)), int(seed)
        return as_obs(self._envs.reset(seeds), (self.num_envs,)), {}

    def step(
        self, actions: Any
    ) -> tuple[Obs, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Steps every env (a ``(num_envs, action_dim)`` array; a wrong shape or a NaN raises
        ``ValueError`` before any env moves)."""
        with np.errstate(over="ignore"):  # beyond float32 becomes inf, which Rust refuses
            a = np.asarray(actions, dtype=np.float32)
        if a.shape != self._action_shape:
            raise ValueError(f"actions must have shape {self._action_shape}, got {np.shape(actions)}")
        parts, rewards, terminated, truncated, success, reset = self._envs.step(
            np.ascontiguousarray(a).tobytes()
        )
        stepped = ~np.frombuffer(reset, dtype=np.bool_)
        infos = {
            "is_success": np.frombuffer(success, dtype=np.bool_).astype(np.float64),
            "_is_success": stepped,
        }
        return (
            as_obs(parts, (self.num_envs,)),
            np.frombuffer(rewards, dtype=np.float64),
            np.frombuffer(terminated, dtype=np.bool_),
            np.frombuffer(truncated, dtype=np.bool_),
            infos,
        )

    def compute_reward(self, achieved_goal: Any, desired_goal: Any, info: Any = None) -> Any:
        """The task's reward over goals of any leading shape (as :meth:`GadrlEnv.compute_reward`)."""
        return goal_rewards(self._envs, self.task_spec["goal_dim"], achieved_goal, desired_goal)

    def close_extras(self, **kwargs: Any) -> None:
        """Nothing to release beyond the Rust envs, which go with this object."""


def make_vec(task: str, num_envs: int, *, threads: Optional[int] = None, **fields: Any) -> GadrlVectorEnv:
    """``num_envs`` envs of a task (name or ``gadrl/…`` id) stepped together in Rust."""
    return GadrlVectorEnv(task, num_envs, threads=threads, **fields)
