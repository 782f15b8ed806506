"""Gymnasium ids for gadrl's tasks: ``rapier.fetch_push`` is ``gadrl/FetchPush-v0``."""

from __future__ import annotations

import json
from functools import lru_cache
from typing import Any

import gymnasium

from . import _gadrl

NAMESPACE = "gadrl"

# Raised from Rust with its `key` set; the class default covers those raised without one.
_gadrl.ConfigError.key = None


def config_error(key: str | None, message: str) -> _gadrl.ConfigError:
    """A ConfigError at `key` (a dotted path; None: no one key), as Rust raises them."""
    e = _gadrl.ConfigError(f"`{key}`: {message}" if key else message)
    e.key = key
    return e


@lru_cache(maxsize=1)
def task_list() -> tuple[dict[str, Any], ...]:
    """Every task this package offers: name, one-line summary and fields with defaults."""
    return tuple(json.loads(_gadrl.tasks()))


def gym_id(task: str) -> str:
    """The Gymnasium id of a gadrl task name (``rapier.door_open`` → ``gadrl/DoorOpen-v0``)."""
    bare = task.rsplit(".", 1)[-1]
    return f"{NAMESPACE}/{''.join(w.capitalize() for w in bare.split('_'))}-v0"


def task_of(name: str) -> str:
    """The task name behind a task name or a gadrl Gymnasium id."""
    if name.startswith(NAMESPACE + "/"):
        for t in task_list():
            if gym_id(t["name"]) == name:
                return t["name"]
        raise config_error("task", f"unknown id `{name}`; gadrl.tasks() lists the tasks")
    return name


def register_envs() -> None:
    """Registers every task with Gymnasium (done on import; calling it again does nothing)."""
    for t in task_list():
        env_id = gym_id(t["name"])
        if env_id in gymnasium.registry:
            continue
        gymnasium.register(
            id=env_id,
            entry_point="gadrl._envs:GadrlEnv",
            vector_entry_point="gadrl._vector:GadrlVectorEnv",
            kwargs={"task": t["name"]},
            max_episode_steps=t["max_episode_steps"],
        )
