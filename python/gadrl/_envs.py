"""One gadrl task as a ``gymnasium.Env`` with gymnasium-robotics' goal interface."""

from __future__ import annotations

import json
from typing import Any, Callable, Optional, SupportsFloat

import gymnasium
import numpy as np
from gymnasium import spaces

from . import _gadrl
from ._registry import config_error, task_list, task_of

Obs = dict[str, np.ndarray]


def tasks() -> list[dict[str, Any]]:
    """The tasks ``make`` builds: each a dict of ``name``, ``gym_id``, ``summary``,
    ``max_episode_steps``, ``renders`` and ``fields`` (the keyword fields with defaults)."""
    from ._registry import gym_id

    return [{**t, "gym_id": gym_id(t["name"])} for t in task_list()]


def check_seed(seed: Optional[int]) -> Optional[int]:
    """A seed as Rust takes it: None or an int in [0, 2**64)."""
    if seed is None:
        return None
    if isinstance(seed, (bool, float)) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"seed must be an int or None, got {type(seed).__name__}")
    seed = int(seed)
    if not 0 <= seed < 2**64:
        raise ValueError(f"seed must be in [0, 2**64), got {seed}")
    return seed


def fields_json(fields: dict[str, Any]) -> str:
    """Task fields as JSON; values must be numbers, strings, booleans or lists of them."""

    def plain(v: Any) -> Any:
        if isinstance(v, np.generic):
            return v.item()
        if isinstance(v, (np.ndarray, tuple)):
            return [plain(x) for x in list(v)]
        if isinstance(v, list):
            return [plain(x) for x in v]
        return v

    try:
        return json.dumps({k: plain(v) for k, v in fields.items()}, allow_nan=False)
    except (TypeError, ValueError) as e:
        raise config_error(None, f"task fields: {e}") from None


def goal_spaces(spec: dict[str, Any]) -> spaces.Dict:
    """The observation space of a task's spec: float64 boxes, unbounded."""

    def box(n: int) -> spaces.Box:
        return spaces.Box(-np.inf, np.inf, shape=(n,), dtype=np.float64)

    return spaces.Dict(
        {
            "observation": box(spec["obs_dim"]),
            "achieved_goal": box(spec["goal_dim"]),
            "desired_goal": box(spec["goal_dim"]),
        }
    )


def action_space(spec: dict[str, Any]) -> spaces.Box:
    """The action space of a task's spec (float32, the task's bounds)."""
    return spaces.Box(
        low=np.asarray(spec["action_low"], dtype=np.float32),
        high=np.asarray(spec["action_high"], dtype=np.float32),
        dtype=np.float32,
    )


def as_obs(parts: tuple[bytearray, bytearray, bytearray], shape: tuple[int, ...] = ()) -> Obs:
    """Observation arrays over the bytes Rust filled (no copy)."""
    o, a, d = (np.frombuffer(p, dtype=np.float64) for p in parts)
    if shape:
        o, a, d = (x.reshape(*shape, -1) for x in (o, a, d))
    return {"observation": o, "achieved_goal": a, "desired_goal": d}


def goal_rewards(rust: Any, goal_dim: int, achieved: Any, desired: Any) -> Any:
    """``compute_reward`` over goals of any leading shape: a float for one goal pair, an array
    of the leading shape otherwise."""
    a = np.asarray(achieved, dtype=np.float64)
    d = np.asarray(desired, dtype=np.float64)
    if a.shape != d.shape or a.ndim == 0 or a.shape[-1] != goal_dim:
        raise ValueError(
            f"achieved_goal and desired_goal must have the same shape (..., {goal_dim}), "
            f"got {a.shape} and {d.shape}"
        )
    out = np.frombuffer(
        rust.compute_rewards(
            np.ascontiguousarray(a, dtype=np.float32).tobytes(),
            np.ascontiguousarray(d, dtype=np.float32).tobytes(),
        ),
        dtype=np.float64,
    )
    if a.ndim == 1:
        return float(out[0])
    return out.reshape(a.shape[:-1])


class GadrlEnv(gymnasium.Env):
    """A gadrl task (``rapier.fetch_push``, ``aubo_reach``, …) stepped in Rust.

    The interface is gymnasium-robotics' goal-conditioned one: a dict observation of
    ``observation``, ``achieved_goal`` and ``desired_goal`` (float64), actions in the task's
    box (float32; (-1, 1)^4 on the Fetch tasks), ``info["is_success"]``, truncation at the
    task's step limit, and a vectorised :meth:`compute_reward` for relabelling (HER).
    ``render_mode="rgb_array"`` draws the world from above, the front and the side (tasks with
    a world only). Keyword ``fields`` set the task's config (``gadrl.tasks()`` lists them);
    a bad one raises :class:`gadrl.ConfigError` naming it.
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 25}

    def __init__(self, task: str, render_mode: Optional[str] = None, **fields: Any) -> None:
        self.task = task_of(task)
        self._env = _gadrl.Env(self.task, fields_json(fields), 0)
        self.task_spec: dict[str, Any] = json.loads(self._env.spec_json())
        renders = self._env.has_scene()
        self.metadata = {
            "render_modes": ["rgb_array"] if renders else [],
            "render_fps": max(1, round(1.0 / self.task_spec["dt"])),
        }
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode {render_mode!r} is not supported by {self.task}; it supports "
                f"{self.metadata['render_modes'] or 'none'}"
            )
        self.render_mode = render_mode
        self.observation_space = goal_spaces(self.task_spec)
        self.action_space = action_space(self.task_spec)
        self._action_shape = self.action_space.shape

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[dict[str, Any]] = None
    ) -> tuple[Obs, dict[str, Any]]:
        """Starts an episode; ``seed`` reseeds the task (``None`` continues its stream)."""
        super().reset(seed=check_seed(seed))
        if options:
            raise ValueError(f"{self.task} takes no reset options, got {sorted(options)}")
        return as_obs(self._env.reset(check_seed(seed))), {}

    def step(self, action: Any) -> tuple[Obs, SupportsFloat, bool, bool, dict[str, Any]]:
        """One control step; the action is clipped to the task's bounds, a wrong shape or a
        NaN raises ``ValueError``."""
        with np.errstate(over="ignore"):  # beyond float32 becomes inf, which Rust refuses
            a = np.asarray(action, dtype=np.float32)
        if a.shape != self._action_shape:
            raise ValueError(
                f"action must have shape {self._action_shape}, got {np.shape(action)}"
            )
        parts, reward, terminated, truncated, success = self._env.step(a.tobytes())
        return as_obs(parts), reward, terminated, truncated, {"is_success": float(success)}

    def compute_reward(self, achieved_goal: Any, desired_goal: Any, info: Any = None) -> Any:
        """The reward for reaching ``achieved_goal`` when ``desired_goal`` was asked, over any
        leading batch shape (what HER relabelling calls); ``info`` is unused."""
        return goal_rewards(self._env, self.task_spec["goal_dim"], achieved_goal, desired_goal)

    def compute_terminated(self, achieved_goal: Any, desired_goal: Any, info: Any = None) -> bool:
        """Episodes of these tasks end only by truncation."""
        return False

    def compute_truncated(self, achieved_goal: Any, desired_goal: Any, info: Any = None) -> bool:
        """Truncation depends on the step count, not the goals."""
        return False

    def render(self) -> Optional[np.ndarray]:  # type: ignore[override]
        """An RGB array ``(height, width, 3)`` of the current state in ``rgb_array`` mode."""
        if self.render_mode != "rgb_array":
            return None
        drawn = self._env.render()
        if drawn is None:
            return None
        w, h, rgb = drawn
        return np.frombuffer(rgb, dtype=np.uint8).reshape(h, w, 3)


def expert(task: str) -> Callable[[Obs], np.ndarray]:
    """The task's scripted expert (the one ``gadrl render`` and the tests use): a function
    from an observation dict to an action."""
    name = task_of(task)
    spec = next((t for t in task_list() if t["name"] == name), None)
    if spec is None:
        raise config_error("task", f"unknown task `{task}`")
    dims = {
        "observation": spec["obs_dim"],
        "achieved_goal": spec["goal_dim"],
        "desired_goal": spec["goal_dim"],
    }

    def act(obs: Obs) -> np.ndarray:
        parts = []
        for k, n in dims.items():
            v = np.asarray(obs[k], dtype=np.float32)
            if v.shape != (n,):
                raise ValueError(f"obs[{k!r}] must have shape ({n},), got {v.shape}")
            parts.append(v.tobytes())
        return np.asarray(_gadrl.expert_action(name, *parts), dtype=np.float32)

    # Fail now, not at the first call, for a task without an expert.
    _gadrl.expert_action(name, *(np.zeros(n, np.float32).tobytes() for n in dims.values()))
    return act


def make(task: str, render_mode: Optional[str] = None, **fields: Any) -> GadrlEnv:
    """A task by name (``"rapier.fetch_push"``) or Gymnasium id (``"gadrl/FetchPush-v0"``)
    as a :class:`GadrlEnv`, its config's ``fields`` given as keywords."""
    return GadrlEnv(task, render_mode=render_mode, **fields)
