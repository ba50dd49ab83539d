"""graspbench's aggregates against rliable 1.2.0 (Agarwal et al., NeurIPS 2021) on the same
score matrices: IQM, the mean, their stratified bootstrap intervals and the probability of
improvement. Point estimates agree to 1e-12; intervals to Monte Carlo error, both sides drawing
the same number of resamples (graspbench's ChaCha streams, rliable's NumPy global generator).

graspbench computes them through its CLI: `leaderboard` on one task (one stratum) and
`aggregate --raw` across tasks (strata = tasks), on run folders whose summary.json holds the
matrices."""

import json

import numpy as np
import pytest
from scipy import stats

from rliable import library as rly  # rliable==1.2.0 with pandas<2.3 (scripts/test installs both)
from rliable import metrics

from _cli import run as _run

REPS = 2000  # graspbench's BOOTSTRAP_REPS


def _summary(task, learners, seed=11):
    """A benchmark summary.json holding per-epoch hit rates `learners` (name -> list)."""

    def score(rates):
        # The Student-t interval a real summary carries: `leaderboard` ranks a summary only
        # if its mean and interval follow from its per-epoch hit rates.
        mean = float(np.mean(rates))
        half = stats.t.ppf(0.975, len(rates) - 1) * np.std(rates, ddof=1) / np.sqrt(len(rates))
        return {
            "mean_hit_rate": mean,
            "hit_rate_ci95": [mean - half, mean + half],
            "cumulative_successes": [],
            "normalized_score": None,
            "failed_epochs": 0,
            "failures": [],
            "per_epoch_hit_rate": [float(r) for r in rates],
        }

    return {
        "task": task,
        "task_hash": "0" * 64,
        "crate_version": "0.1.0",
        "commit": None,
        "epochs": len(next(iter(learners.values()))),
        "seed": seed,
        "learners": {name: score(rates) for name, rates in learners.items()},
        "wall_s": 1.0,
        "attempts_per_s": 1.0,
    }


def _write_run(folder, task, learners):
    folder.mkdir(parents=True)
    (folder / "summary.json").write_text(json.dumps(_summary(task, learners)))
    return folder


def _matrices(seed):
    """Three learners on three tasks, 40 epochs each: hit rates on a 1/30 grid (ties, as
    real hit rates have), with different spreads and a heavy-tailed learner."""
    rng = np.random.default_rng(seed)
    out = {}
    for name, centre, spread in [("alpha", 0.6, 0.1), ("beta", 0.55, 0.15), ("gamma", 0.5, 0.3)]:
        tasks = []
        for t in range(3):
            raw = centre + 0.05 * t + spread * rng.standard_t(3, size=40)
            tasks.append(np.clip(np.round(raw * 30) / 30, 0, 1))
        out[name] = np.stack(tasks, axis=1)  # (runs, tasks), as rliable wants
    return out


def _rliable(score_dict, func):
    np.random.seed(0)
    points, intervals = rly.get_interval_estimates(score_dict, func, reps=REPS)
    return points, intervals


def _bootstrap_sd(interval):
    # A 95% percentile interval spans about 3.92 bootstrap standard deviations.
    return (interval[1] - interval[0]) / 3.92


def _assert_interval(ours, theirs, label):
    """The ends of two percentile intervals from independent resamples agree to Monte Carlo
    error: each end's sd is about 0.06 bootstrap sd at 2,000 resamples (the 2.5% quantile's
    binomial error over the density there), the difference of two about 0.085; allow 5 of
    those."""
    tolerance = 5 * 0.085 * _bootstrap_sd(theirs)
    for a, b in zip(ours, theirs):
        assert abs(a - b) <= tolerance, f"{label}: {ours} vs rliable {list(theirs)} (tolerance {tolerance:.4f})"


def test_one_task_iqm_mean_and_improvement_equal_rliables(tmp_path):
    scores = {name: m[:, :1] for name, m in _matrices(1).items()}
    run = _write_run(tmp_path / "run", "task-a", {n: m[:, 0] for n, m in scores.items()})
    _run("leaderboard", run, "--out", tmp_path / "board.md")
    rows = {r["learner"]: r for r in json.loads((tmp_path / "board.json").read_text())["rows"]}

    iqm, iqm_ci = _rliable(scores, lambda x: np.array([metrics.aggregate_iqm(x)]))
    mean, mean_ci = _rliable(scores, lambda x: np.array([metrics.aggregate_mean(x)]))
    for name in scores:
        assert abs(rows[name]["iqm"] - iqm[name][0]) <= 1e-12
        assert abs(rows[name]["mean_hit_rate"] - mean[name][0]) <= 1e-12
        _assert_interval(rows[name]["iqm_ci95"], iqm_ci[name][:, 0], f"IQM {name}")
        _assert_interval(rows[name]["mean_ci95_bootstrap"], mean_ci[name][:, 0], f"mean {name}")

    pairs = {f"{x},{y}": (scores[x], scores[y]) for x in scores for y in scores if x != y}
    poi, poi_ci = _rliable(pairs, metrics.probability_of_improvement)
    for key in pairs:
        x, y = key.split(",")
        ours = rows[x]["probability_of_improvement"][y]
        assert abs(ours["value"] - poi[key]) <= 1e-12, key
        _assert_interval(ours["ci95"], poi_ci[key][:, 0] if poi_ci[key].ndim > 1 else poi_ci[key], f"P({key})")


def test_stratified_over_tasks_equal_rliables(tmp_path):
    scores = _matrices(2)
    runs = [
        _write_run(tmp_path / f"task-{t}", f"task-{t}", {n: m[:, t] for n, m in scores.items()}) for t in range(3)
    ]
    table = json.loads(_run("aggregate", *runs, "--raw", "--json"))
    assert table["tasks"] == ["task-0", "task-1", "task-2"]

    iqm, iqm_ci = _rliable(scores, lambda x: np.array([metrics.aggregate_iqm(x)]))
    mean, mean_ci = _rliable(scores, lambda x: np.array([metrics.aggregate_mean(x)]))
    pairs = {f"{x},{y}": (scores[x], scores[y]) for x in scores for y in scores if x != y}
    poi, poi_ci = _rliable(pairs, metrics.probability_of_improvement)
    for name in scores:
        ours = table["learners"][name]
        assert abs(ours["iqm"] - iqm[name][0]) <= 1e-12
        assert abs(ours["mean"] - mean[name][0]) <= 1e-12
        _assert_interval(ours["iqm_ci95"], iqm_ci[name][:, 0], f"IQM {name}")
        _assert_interval(ours["mean_ci95_bootstrap"], mean_ci[name][:, 0], f"mean {name}")
    for key in pairs:
        x, y = key.split(",")
        ours = table["learners"][x]["probability_of_improvement"][y]
        assert abs(ours["value"] - poi[key]) <= 1e-12, key
        _assert_interval(ours["ci95"], np.ravel(poi_ci[key]), f"P({key})")


def test_the_stratified_interval_is_narrower_than_pooling_the_tasks_would_give(tmp_path):
    """Strata matter: with task means far apart, resampling within tasks keeps each task's share
    fixed, so the mean's interval is much narrower than an unstratified bootstrap of the pooled
    scores (rliable with the tasks flattened into one)."""
    rng = np.random.default_rng(3)
    tasks = [np.clip(c + 0.05 * rng.standard_normal(30), 0, 1) for c in (0.1, 0.5, 0.9)]
    runs = [_write_run(tmp_path / f"t{t}", f"t{t}", {"only": x}) for t, x in enumerate(tasks)]
    ours = json.loads(_run("aggregate", *runs, "--raw", "--json"))["learners"]["only"]["mean_ci95_bootstrap"]
    pooled = {"only": np.concatenate(tasks)[:, None]}
    _, pooled_ci = _rliable(pooled, lambda x: np.array([metrics.aggregate_mean(x)]))
    assert (ours[1] - ours[0]) < 0.5 * (pooled_ci["only"][1, 0] - pooled_ci["only"][0, 0])
