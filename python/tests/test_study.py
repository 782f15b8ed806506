"""The CLI's work from Python: a study run, interrupted, resumed and its report read."""

import os
import signal
import threading
import time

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
    returned = threading.Event()

    def interrupt_after_the_first_run():
        # Ctrl-C once a final run is on disk: the study is under way and 11 runs from done
        # (a timer raced a fast machine, which finished the study first).
        while not returned.is_set():
            if any(out.rglob("run.json")):
                os.kill(os.getpid(), signal.SIGINT)
                return
            time.sleep(0.005)

    watcher = threading.Thread(target=interrupt_after_the_first_run)
    watcher.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            gadrl.run_study(path, out=out, quiet=True, jobs=1)
    finally:
        returned.set()
        watcher.join()
    assert not (out / "report" / "report.md").exists(), "the study was not cut short"
    report = gadrl.run_study(path, out=out, resume=True, quiet=True)
    assert len(report.table("runs")) == 12
    # Python's own handler is still in place.
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
