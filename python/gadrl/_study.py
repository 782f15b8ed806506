"""The CLI's work from a notebook: studies, tunes and their reports, in this process."""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional, Union

from . import _gadrl
from ._registry import config_error

PathLike = Union[str, "os.PathLike[str]"]


def run_study(
    path: PathLike,
    *,
    out: Optional[PathLike] = None,
    resume: bool = False,
    retry_failed: bool = False,
    jobs: Optional[int] = None,
    quiet: bool = False,
    on_progress: Optional[Callable[[str], object]] = None,
) -> "Report":
    """Runs the study a TOML file describes (as ``gadrl run``) and returns its report.
    Results go to ``out`` (default ``results/<experiment.name>``); ``resume`` continues a
    stopped one. Ctrl-C stops it at a safe point (resumable) and raises ``KeyboardInterrupt``;
    a second Ctrl-C raises at once (the run still stops at its safe point, in the background).
    ``on_progress`` is called with each progress line (a unit finished) before the study goes
    on; an exception it raises stops the study as Ctrl-C does and is raised.
    Runs evaluations in this process; the ``slurm`` executor's array tasks run the ``gadrl``
    program (``$GADRL_BIN``, or ``gadrl`` on ``PATH``).
    """
    directory = _study_dir(path, out)
    args = _arguments("run", path, out, resume, quiet)
    if retry_failed:
        args.append("--retry-failed")
    if jobs is not None:
        args += ["--jobs", str(int(jobs))]
    _gadrl.run_cli(args, on_progress)
    return read_report(Path(directory) / "report")


def tune(
    path: PathLike,
    *,
    out: Optional[PathLike] = None,
    resume: bool = False,
    quiet: bool = False,
    on_progress: Optional[Callable[[str], object]] = None,
) -> None:
    """Runs a tune file (as ``gadrl tune``): records in ``<out>/tune/`` (default
    ``results/<tune.name>``). Ctrl-C and ``on_progress`` (called with each evaluation's line)
    work as in :func:`run_study`."""
    _gadrl.run_cli(_arguments("tune", path, out, resume, quiet), on_progress)


def report(directory: PathLike) -> "Report":
    """Writes a study's report again from its files (as ``gadrl report``) and reads it."""
    _gadrl.run_cli(["report", os.fspath(directory)])
    return read_report(Path(directory) / "report")


@dataclass
class Report:
    """A study's report as written by ``gadrl run`` / ``gadrl report``: ``markdown`` is
    report.md, ``tables`` each CSV by its stem (rows of dicts; numbers as written, ``inf``
    for never reached), ``figures`` each figure's path by its stem."""

    directory: Path
    markdown: str
    tables: dict[str, list[dict[str, str]]] = field(default_factory=dict)
    figures: dict[str, Path] = field(default_factory=dict)

    def table(self, name: str) -> list[dict[str, str]]:
        """One table (``aggregate``, ``runs``, ``paper-epochs``, …)."""
        if name not in self.tables:
            raise KeyError(f"no table {name!r}; the report has {sorted(self.tables)}")
        return self.tables[name]

    def frame(self, name: str):  # pragma: no cover - needs pandas
        """One table as a pandas DataFrame (pandas must be installed)."""
        import pandas as pd

        return pd.read_csv(self.directory / f"{name}.csv")


def read_report(directory: PathLike) -> Report:
    """Reads a report directory (``<study>/report`` or a copy such as docs/results/...)."""
    d = Path(directory)
    md = d / "report.md"
    if not md.is_file():
        raise FileNotFoundError(f"{d} holds no report.md (run gadrl.report on the study first)")
    tables = {}
    for p in sorted(d.glob("*.csv")):
        with p.open(newline="") as f:
            tables[p.stem] = list(csv.DictReader(f))
    figures = {p.stem: p for p in sorted(d.glob("*.svg"))}
    figures.update({p.stem: p for p in sorted(d.glob("*.png")) if p.stem not in figures})
    return Report(d, md.read_text(), tables, figures)


def _arguments(
    command: str, path: PathLike, out: Optional[PathLike], resume: bool, quiet: bool
) -> list[str]:
    args = [command, os.fspath(path)]
    if out is not None:
        args += ["--out", os.fspath(out)]
    if resume:
        args.append("--resume")
    if quiet:
        args.append("--quiet")
    return args


def _study_dir(path: PathLike, out: Optional[PathLike]) -> str:
    if out is not None:
        return os.fspath(out)
    try:
        import tomllib  # Python 3.11+
    except ImportError:  # pragma: no cover
        raise config_error("out", "name the results directory (Python < 3.11 reads no TOML)") from None
    try:
        with open(path, "rb") as f:
            name = tomllib.load(f)["experiment"]["name"]
    except (OSError, KeyError, TypeError, tomllib.TOMLDecodeError):
        # The run itself reports what is wrong with the file.
        name = "?"
    return os.path.join("results", str(name))
