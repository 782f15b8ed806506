"""gadrl's optimizers by ask/tell: the same configs, spaces and seeds as ``gadrl tune``.

>>> ga = gadrl.GA("paper4", population=8, generations=4, seed=1)
>>> while not ga.is_finished():
...     for c in ga.ask():
...         epochs = train(c.hyperparams, max_epochs=c.epoch_bound(50) or 50)
...         ga.tell(c, 1.0 / epochs)
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any, Optional, Sequence, Union

from . import _gadrl
from ._registry import config_error

Space = Union[str, Sequence[dict[str, Any]]]


@dataclass(frozen=True)
class Candidate:
    """One point to evaluate.

    ``must_beat``: the candidate matters only if its fitness strictly beats this (exact
    pruning; ``None``: no bar), ``epoch_bound`` turns it into the epochs to train.
    ``duplicate_of``: an earlier candidate with the same genome whose result answers this one
    (tell it the same fitness instead of training again), or ``None``.
    """

    index: int
    hyperparams: dict[str, Any]
    genome: Optional[str]
    must_beat: Optional[float]
    duplicate_of: Optional[int]

    def epoch_bound(self, max_epochs: int) -> Optional[int]:
        """The epochs after which a run cannot matter under the paper's fitness (1 / epochs
        to the target, one seed): stop there if the target is not reached, and tell
        ``1 / (bound + 1)`` with ``pruned=True``. ``None``: train to ``max_epochs``."""
        if self.must_beat is None:
            return None
        return _gadrl.epoch_bound(self.must_beat, int(max_epochs))


class Optimizer:
    """Any registered optimizer (``type`` as in a tune file's ``optimizer = { type = ... }``)
    over a search space: a preset name (``"paper4"``, ``"paper6"``, ``"recommended"``) or a
    list of parameters (``{"key": "gamma", "low": 0.9, "high": 0.999, "scale": "linear",
    "bits": 11}``). ``seed`` is the tune's seed, ``keep`` how many of the best must be found
    exactly (a study's ``reevaluate_top``), ``initial`` sets to ask first (``[{"gamma": 0.98,
    ...}]``: put on the space's grid, counted in the budget, as Optuna's ``enqueue_trial``).
    Bad settings raise :class:`gadrl.ConfigError` naming the key.
    """

    def __init__(
        self,
        type: str,
        space: Space = "paper6",
        *,
        seed: int = 0,
        keep: int = 1,
        encoding: Optional[str] = None,
        initial: Optional[list[dict[str, Any]]] = None,
        **fields: Any,
    ) -> None:
        config = {"type": type, **fields}
        self._opt = _gadrl.Optimizer(
            _dumps(config, "optimizer"),
            _dumps(space, "space"),
            json.dumps(encoding),
            _count(seed, "seed", 2**64),
            _count(keep, "keep", 2**32),
            _dumps(initial, "initial"),
        )

    @classmethod
    def from_state(cls, state: Union[str, dict[str, Any]]) -> "Optimizer":
        """Continues from :meth:`state`: asks exactly what the original would have asked."""
        text = state if isinstance(state, str) else json.dumps(state)
        self = cls.__new__(cls)
        self._opt = _gadrl.Optimizer.from_state(text)
        return self

    def ask(self, n: Optional[int] = None) -> list[Candidate]:
        """Up to ``n`` candidates (default: the rest of the current batch; one at a time for
        an asynchronous optimizer). Empty while the optimizer waits for results it needs, and
        once it is finished."""
        if n is not None:
            n = _count(n, "n", 2**32, low=0)
        return [
            Candidate(i, json.loads(hp), genome, must_beat, dup)
            for i, genome, hp, must_beat, dup in self._opt.ask(n)
        ]

    def tell(
        self, candidate: Union[Candidate, int], fitness: Optional[float], *, pruned: bool = False
    ) -> None:
        """The fitness (higher is better) of an asked candidate, in any order; ``None``
        marks a failed evaluation. ``pruned``: it was trained only to its epoch bound."""
        index = candidate.index if isinstance(candidate, Candidate) else candidate
        if fitness is not None:
            fitness = float(fitness)
        self._opt.tell(_count(index, "index", 2**64, low=0), fitness, bool(pruned))

    def is_finished(self) -> bool:
        """Whether everything has been asked and told."""
        return self._opt.is_finished()

    @property
    def asynchronous(self) -> bool:
        """Whether candidates come one at a time (the GA's ``steady_state_async``)."""
        return self._opt.asynchronous

    def pending(self) -> list[int]:
        """Asked candidates not yet told."""
        return self._opt.pending()

    def best(self) -> Optional[tuple[Candidate, float]]:
        """The best told candidate and its fitness."""
        b = self._opt.best()
        if b is None:
            return None
        index, genome, hp, fitness = b
        return Candidate(index, json.loads(hp), genome, None, None), fitness

    def state(self) -> dict[str, Any]:
        """Everything needed to continue (JSON-serialisable): save it, then
        :meth:`from_state`."""
        return json.loads(self._opt.state())


class GA(Optimizer):
    """The paper's genetic algorithm: binary genomes (11 bits a parameter), rank selection,
    uniform crossover, flip mutation, exact pruning. ``scheme``: ``"steady_state"`` (the
    original code), ``"generational"`` (the paper's wording) or ``"steady_state_async"``.
    Unset settings take gadrl's defaults (population 30, generations 30, mutation 0.1, …;
    ``gadrl list`` prints them all)."""

    def __init__(
        self,
        space: Space = "paper6",
        *,
        population: Optional[int] = None,
        generations: Optional[int] = None,
        scheme: Optional[str] = None,
        seed: int = 0,
        keep: int = 1,
        encoding: Optional[str] = None,
        initial: Optional[list[dict[str, Any]]] = None,
        **fields: Any,
    ) -> None:
        _given(fields, population=population, generations=generations, scheme=scheme)
        super().__init__(
            "ga", space, seed=seed, keep=keep, encoding=encoding, initial=initial, **fields
        )


class RandomSearch(Optimizer):
    """Uniformly random genomes under the space's encoding: ``evaluations`` in all,
    ``batch`` at a time (defaults 330 and 10)."""

    def __init__(
        self,
        space: Space = "paper6",
        *,
        evaluations: Optional[int] = None,
        batch: Optional[int] = None,
        seed: int = 0,
        keep: int = 1,
        encoding: Optional[str] = None,
        initial: Optional[list[dict[str, Any]]] = None,
    ) -> None:
        fields: dict[str, Any] = {}
        _given(fields, evaluations=evaluations, batch=batch)
        super().__init__(
            "random_search",
            space,
            seed=seed,
            keep=keep,
            encoding=encoding,
            initial=initial,
            **fields,
        )


class TPE(Optimizer):
    """Tree-structured Parzen estimators with Optuna's defaults (10 random startup trials, 24
    candidates per parameter), ``batch`` at a time with the constant liar, pruning exactly
    (a candidate's bar is the max(keep, γ)-th best told: what TPE asks does not change)."""

    def __init__(
        self,
        space: Space = "paper6",
        *,
        evaluations: Optional[int] = None,
        batch: Optional[int] = None,
        seed: int = 0,
        keep: int = 1,
        initial: Optional[list[dict[str, Any]]] = None,
        **fields: Any,
    ) -> None:
        _given(fields, evaluations=evaluations, batch=batch)
        super().__init__("tpe", space, seed=seed, keep=keep, initial=initial, **fields)


class CMAES(Optimizer):
    """CMA-ES on the space's unit cube: a generation (``population``, default 4 + ⌊3 ln d⌋)
    per batch, restarts with twice the population when it stalls; unpruned unless
    ``prune=True``."""

    def __init__(
        self,
        space: Space = "paper6",
        *,
        evaluations: Optional[int] = None,
        population: Optional[int] = None,
        seed: int = 0,
        keep: int = 1,
        initial: Optional[list[dict[str, Any]]] = None,
        **fields: Any,
    ) -> None:
        _given(fields, evaluations=evaluations, population=population)
        super().__init__("cmaes", space, seed=seed, keep=keep, initial=initial, **fields)


def _given(fields: dict[str, Any], **named: Any) -> None:
    """Adds the named settings that were given (None: gadrl's default) to `fields`."""
    fields.update({k: v for k, v in named.items() if v is not None})


def _dumps(value: Any, what: str) -> str:
    try:
        return json.dumps(value, allow_nan=False)
    except (TypeError, ValueError) as e:
        raise config_error(what, str(e)) from None


def _count(value: Any, what: str, high: int, low: int = 0) -> int:
    if isinstance(value, bool) or not hasattr(value, "__index__"):
        raise TypeError(f"{what} must be an int, got {type(value).__name__}")
    v = int(value)
    if not low <= v < high:
        raise ValueError(f"{what} must be in [{low}, {high}), got {v}")
    return v
