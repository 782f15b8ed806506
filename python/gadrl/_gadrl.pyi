"""Types of gadrl's extension module (Rust). Use the package's wrappers (gadrl.make,
gadrl.make_vec, gadrl.GA, ...) rather than these directly."""

from typing import Callable, Optional

__version__: str

class GadrlError(RuntimeError):
    """A failure inside gadrl that is not the caller's input (a backend, a file, a run)."""

class ConfigError(ValueError):
    """A bad configuration value; ``key`` names it (a dotted path), or is None."""

    key: Optional[str]

class ResetNeeded(RuntimeError):
    """An env was stepped before its first reset or after its episode ended."""

_Obs = tuple[bytearray, bytearray, bytearray]

class Env:
    """One env of a registered task; observations are float64 bytes, actions float32 bytes."""

    task: str
    def __init__(self, task: str, fields_json: str, seed: int) -> None: ...
    def spec_json(self) -> str: ...
    def reset(self, seed: Optional[int] = None) -> _Obs: ...
    def step(self, action: bytes) -> tuple[_Obs, float, bool, bool, bool]: ...
    def compute_rewards(self, achieved: bytes, desired: bytes) -> bytearray: ...
    def has_scene(self) -> bool: ...
    def render(self) -> Optional[tuple[int, int, bytearray]]: ...

class VecEnv:
    """``num_envs`` envs of one task stepped on threads; one packed array per quantity."""

    num_envs: int
    threads: int
    def __init__(
        self, task: str, fields_json: str, num_envs: int, seed: int, threads: Optional[int] = None
    ) -> None: ...
    def spec_json(self) -> str: ...
    def reset(self, seeds: list[Optional[int]]) -> _Obs: ...
    def step(
        self, actions: bytes
    ) -> tuple[_Obs, bytearray, bytearray, bytearray, bytearray, bytearray]: ...
    def compute_rewards(self, achieved: bytes, desired: bytes) -> bytearray: ...

class Optimizer:
    """An optimizer by ask/tell; candidates are (index, genome, hyperparameters JSON,
    must_beat, duplicate_of)."""

    asynchronous: bool
    def __init__(
        self,
        config_json: str,
        space_json: str,
        encoding_json: str,
        seed: int,
        keep: int,
        initial_json: str,
    ) -> None: ...
    @staticmethod
    def from_state(state_json: str) -> "Optimizer": ...
    def ask(
        self, n: Optional[int] = None
    ) -> list[tuple[int, Optional[str], str, Optional[float], Optional[int]]]: ...
    def tell(self, index: int, fitness: Optional[float], pruned: bool = False) -> None: ...
    def is_finished(self) -> bool: ...
    def pending(self) -> list[int]: ...
    def best(self) -> Optional[tuple[int, Optional[str], str, float]]: ...
    def state(self) -> str: ...

def tasks() -> str:
    """The offered tasks as JSON."""

def expert_action(
    task: str, observation: bytes, achieved_goal: bytes, desired_goal: bytes
) -> list[float]:
    """The scripted expert's action for an observation (float32 bytes)."""

def epoch_bound(must_beat: float, max_epochs: int) -> Optional[int]:
    """The epochs after which a run cannot beat ``must_beat`` (1 / epochs fitness)."""

def run_cli(args: list[str], on_progress: Optional[Callable[[str], object]] = None) -> None:
    """Runs ``gadrl <args>`` in this process; ``on_progress`` sees each progress line."""
