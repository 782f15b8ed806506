"""Ask/tell from Python: the candidates of a Rust tune, resume, pruning bounds, duplicates."""

import json
import math

import gadrl
import pytest

TUNE = """
[tune]
name = "py-ask-tell"
seed = {seed}
optimizer = {{ type = "ga", scheme = "{scheme}", population = 8, generations = 6, children_per_generation = 4 }}
fitness = {{ type = "inverse_epochs" }}
stop = {{ rule = "first_reach", threshold = 0.85 }}
max_epochs = 50
space = "paper4"
threads = 1

[objective]
type = "synthetic_epochs"
"""


def rust_tune(tmp_path, scheme, seed):
    path = tmp_path / "tune.toml"
    path.write_text(TUNE.format(scheme=scheme, seed=seed))
    gadrl.tune(path, out=tmp_path / "out", quiet=True)
    lines = (tmp_path / "out" / "tune" / "evaluations.jsonl").read_text().splitlines()
    records = [json.loads(line) for line in lines]
    return {r["index"]: r for r in records}, [r["index"] for r in records]


def fitness_of(record):
    return -math.inf if record["fitness"] is None else record["fitness"]


@pytest.mark.parametrize("scheme,seed", [("steady_state", 3), ("generational", 4), ("steady_state_async", 5)])
def test_python_ask_tell_asks_what_a_rust_tune_asked(tmp_path, scheme, seed):
    records, order = rust_tune(tmp_path, scheme, seed)
    ga = gadrl.GA("paper4", population=8, generations=6, scheme=scheme, seed=seed, children_per_generation=4)
    assert ga.asynchronous == (scheme == "steady_state_async")
    asked = []
    pruned = cached = 0
    while not ga.is_finished():
        batch = ga.ask()
        assert batch, "an unfinished optimizer with nothing pending asks something"
        for c in batch:
            r = records[c.index]
            assert c.genome == r["genome"]
            assert c.hyperparams == dict(r["hyperparams"]) or c.hyperparams == r["hyperparams"]
            if r["status"]["kind"] == "pruned":
                pruned += 1
                assert r["status"]["at"] == c.epoch_bound(50)
            if r.get("cached_of") is not None:
                cached += 1
                assert c.duplicate_of is not None
            ga.tell(c, fitness_of(r), pruned=r["status"]["kind"] == "pruned")
            asked.append(c.index)
    assert sorted(asked) == sorted(order) and len(asked) == len(records)
    if scheme != "generational":  # the generational scheme does not prune
        assert pruned > 0, "the tune pruned nothing: the test would not check bounds"
    best, fitness = ga.best()
    top = max(records.values(), key=lambda r: (fitness_of(r), -r["index"]))
    assert fitness == fitness_of(top)


def synthetic(c):
    """A deterministic fitness of the hyperparameters."""
    hp = c.hyperparams
    return 1.0 / (1 + round(40 * abs(hp["polyak"] - 0.9) + 30 * abs(hp["gamma"] - 0.97)))


def drive(opt, stop_after=None):
    """Asks (two at a time) and tells until the end; with `stop_after`, returns once that
    many were asked, the last one asked left untold."""
    asked = []
    while not opt.is_finished():
        batch = opt.ask(2)
        assert batch, "nothing asked while nothing is pending"
        asked += batch
        if stop_after is not None and len(asked) >= stop_after:
            for c in batch[:-1]:
                opt.tell(c, synthetic(c))
            return asked, batch[-1]
        for c in batch:
            opt.tell(c, synthetic(c))
    return asked, None


@pytest.mark.parametrize("scheme", ["steady_state", "generational", "steady_state_async"])
@pytest.mark.parametrize("stop_after", [2, 9, 21])
def test_from_state_of_state_continues_identically(scheme, stop_after):
    def make():
        return gadrl.GA("paper4", population=6, generations=5, scheme=scheme, seed=9, children_per_generation=4)

    whole, _ = drive(make())
    first = make()
    part, untold = drive(first, stop_after)
    resumed = gadrl.Optimizer.from_state(json.loads(json.dumps(first.state())))
    assert resumed.pending() == [untold.index]
    resumed.tell(untold, synthetic(untold))
    rest, _ = drive(resumed)
    assert part + rest == whole
    finished = make()
    drive(finished)
    assert resumed.best() == finished.best()


def test_random_search_asks_its_budget_in_batches_and_marks_no_bar():
    rs = gadrl.RandomSearch("paper4", evaluations=25, batch=10, seed=1)
    sizes = []
    while not rs.is_finished():
        batch = rs.ask()
        sizes.append(len(batch))
        for c in batch:
            rs.tell(c, synthetic(c))
    assert sizes == [10, 10, 5]


def test_a_repeated_genome_points_at_the_earlier_candidate():
    ga = gadrl.GA("paper4", population=6, generations=30, seed=2, mutation_rate=0.0)
    genomes = {}
    duplicates = 0
    while not ga.is_finished():
        for c in ga.ask():
            if c.duplicate_of is not None:
                duplicates += 1
                assert genomes[c.duplicate_of] == c.genome
            genomes[c.index] = c.genome
            ga.tell(c, synthetic(c))
    assert duplicates > 0, "without mutation the GA repeats genomes"


def test_epoch_bound_is_the_paper_fitness_bound():
    c = gadrl.Candidate(0, {}, None, 1.0 / 12, None)
    assert c.epoch_bound(50) == 11
    assert gadrl.Candidate(0, {}, None, None, None).epoch_bound(50) is None
    assert gadrl.Candidate(0, {}, None, -math.inf, None).epoch_bound(50) is None
    assert gadrl.Candidate(0, {}, None, 1.0 / 60, None).epoch_bound(50) is None


@pytest.mark.parametrize("make", [lambda: gadrl.TPE("paper4", evaluations=40, batch=4, seed=3), lambda: gadrl.CMAES("paper4", evaluations=40, seed=3)])
def test_tpe_and_cmaes_from_python_resume_identically(make):
    whole, _ = drive(make())
    first = make()
    part, untold = drive(first, 13)
    resumed = gadrl.Optimizer.from_state(json.loads(json.dumps(first.state())))
    assert resumed.pending() == [untold.index]
    resumed.tell(untold, synthetic(untold))
    rest, _ = drive(resumed)
    assert part + rest == whole
    assert all(c.genome is None for c in whole)


@pytest.mark.parametrize(
    "make",
    [
        lambda **k: gadrl.GA("paper4", population=6, generations=2, **k),
        lambda **k: gadrl.RandomSearch("paper4", evaluations=12, batch=4, **k),
        lambda **k: gadrl.TPE("paper4", evaluations=12, batch=4, **k),
        lambda **k: gadrl.CMAES("paper4", evaluations=12, **k),
    ],
)
def test_initial_sets_are_asked_first_on_the_grid_and_survive_a_state(make):
    start = {"polyak": 0.95, "gamma": 0.98, "random_eps": 0.3, "noise_eps": 0.2}
    opt = make(seed=3, initial=[start])
    first = opt.ask()[0]
    assert first.index == 0
    for key, value in start.items():
        assert abs(first.hyperparams[key] - value) < 1e-3, (key, first.hyperparams)
    plain = make(seed=3).ask()[0]
    assert plain.hyperparams != first.hyperparams
    # A state carries the sets: the copy asks the same first candidate.
    again = gadrl.Optimizer.from_state(make(seed=3, initial=[start]).state())
    assert again.ask()[0].hyperparams == first.hyperparams


def test_initial_sets_that_do_not_fit_name_the_key():
    with pytest.raises(gadrl.ConfigError) as e:
        gadrl.GA("paper4", population=2, generations=1, initial=[{"gamma": 0.9}] * 3)
    assert "initial" in str(e.value)
