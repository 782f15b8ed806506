"""The CLI's work from Python: a study run, interrupted, resumed and its report read."""

import os
import signal

import gadrl
import pytest

STUDY = """
[experiment]
name = "py-study"
seeds = {seeds}
max_epochs = {epochs}
n_test_episodes = 1
stop = {{ rule = "first_reach", threshold = 0.3 }}

[[task]]
env = {{ type = "point_reach" }}

[[method]]
name = "A2C"
agent = {{ type = "a2c", hidden = [16] }}

[[method]]
name = "PPO"
agent = {{ type = "ppo", hidden = [16] }}
"""


def test_run_study_writes_a_report_that_read_report_reads(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text(STUDY.format(seeds=2, epochs=2))
    report = gadrl.run_study(path, out=tmp_path / "out", quiet=True)
    assert report.directory == tmp_path / "out" / "report"
    assert "# " in report.markdown
    methods = {row["method"] for row in report.table("aggregate")}
    assert methods == {"A2C", "PPO"}
    assert len(report.table("runs")) == 4
    assert report.figures and all(p.exists() for p in report.figures.values())
    with pytest.raises(KeyError, match="aggregate"):
        report.table("nope")
    again = gadrl.report(tmp_path / "out")
    assert again.table("aggregate") == report.table("aggregate")
    # A finished study resumes to the same report.
    assert gadrl.run_study(path, out=tmp_path / "out", resume=True, quiet=True).table("runs") == report.table("runs")


def test_ctrl_c_stops_a_study_resumably_and_python_keeps_its_ctrl_c(tmp_path):
    path = tmp_path / "study.toml"
    path.write_text(STUDY.format(seeds=6, epochs=40))
    out = tmp_path / "out"
    lines = []

    def ctrl_c_after_the_first_unit(line):
        # A real Ctrl-C, from inside the study: the run waits for this callback, so the
        # interrupt lands while 11 of its 12 final runs are still to come, however fast the
        # machine (a watcher thread raced it, and a fast run finished the study first).
        lines.append(line)
        if len(lines) == 1:
            os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        gadrl.run_study(path, out=out, quiet=True, jobs=1, on_progress=ctrl_c_after_the_first_unit)
    assert len(lines) == 1, lines
    assert not (out / "report" / "report.md").exists(), "the study was not cut short"
    assert len(list(out.rglob("run.json"))) == 1
    report = gadrl.run_study(path, out=out, resume=True, quiet=True)
    assert len(report.table("runs")) == 12
    # Python's own handler is still in place.
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


TUNE = """
[tune]
name = "py-tune"
seed = 7
optimizer = {{ type = "ga", population = 8, generations = 2 }}
max_epochs = 30
space = "paper6"
threads = {threads}

[objective]
type = "synthetic_epochs"
epoch_ms = 2
"""


def test_a_second_interrupt_stops_waiting_for_the_running_work(tmp_path):
    path = tmp_path / "tune.toml"
    path.write_text(TUNE.format(threads=4))
    out = tmp_path / "out"
    calls = []

    def interrupt(line):
        calls.append(line)
        raise KeyboardInterrupt

    # The first interrupt asks the tune to stop once its 4 running evaluations are recorded;
    # the second (at the next evaluation's line) stops waiting for them.
    with pytest.raises(KeyboardInterrupt):
        gadrl.tune(path, out=out, quiet=True, on_progress=interrupt)
    assert len(calls) == 2, calls
    # The tune stopped at its safe point in the background: it resumes to its end (the next
    # run waits for it).
    gadrl.tune(path, out=out, resume=True, quiet=True)
    assert (out / "tune" / "best.json").exists()
