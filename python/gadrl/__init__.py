"""gadrl from Python: fast Fetch-style manipulation tasks as Gymnasium envs, and gadrl's
optimizers (the paper's GA with exact pruning, random search, the grid, TPE, CMA-ES) by ask/tell.

>>> import gadrl, gymnasium
>>> env = gymnasium.make("gadrl/FetchPush-v0")          # or gadrl.make("rapier.fetch_push")
>>> obs, info = env.reset(seed=0)
>>> envs = gadrl.make_vec("gadrl/FetchPush-v0", 16)      # stepped in Rust, on threads

Importing the package registers every task with Gymnasium under ``gadrl/<Name>-v0``;
:func:`tasks` lists them.
"""

from __future__ import annotations

from ._gadrl import ConfigError, GadrlError, ResetNeeded, __version__
from ._envs import GadrlEnv, expert, make, tasks
from ._optim import CMAES, GA, TPE, Candidate, Optimizer, RandomSearch
from ._registry import gym_id, register_envs
from ._study import Report, read_report, report, run_study, tune
from ._vector import GadrlVectorEnv, make_vec

__all__ = [
    "CMAES",
    "GA",
    "TPE",
    "Candidate",
    "ConfigError",
    "GadrlEnv",
    "GadrlError",
    "GadrlVectorEnv",
    "Optimizer",
    "RandomSearch",
    "Report",
    "ResetNeeded",
    "__version__",
    "expert",
    "gym_id",
    "make",
    "make_vec",
    "read_report",
    "register_envs",
    "report",
    "run_study",
    "tasks",
    "tune",
]

register_envs()
