"""The vector environment (bit-identical to stepping one by one) and ``load_run``."""

import gymnasium
import numpy as np
import pytest

import graspbench


@pytest.mark.parametrize("task,steps", [("sim-kinematic-v1", 30), ("sim-physics-v1", 2)])
def test_a_vector_step_equals_stepping_one_by_one(task, steps):
    n = 3
    vec = gymnasium.make_vec("graspbench/Grasp-v0", num_envs=n, task=task, threads=2)
    singles = [graspbench.GraspEnv(task=task) for _ in range(n)]
    obs, _ = vec.reset(seed=20)
    single_obs = [env.reset(seed=20 + i)[0] for i, env in enumerate(singles)]
    assert np.array_equal(obs, np.stack(single_obs))
    rng = np.random.default_rng(0)
    for step in range(steps):
        actions = rng.uniform([0, 0], vec.single_action_space.high, size=(n, 2))
        obs, rewards, terminated, truncated, infos = vec.step(actions)
        assert terminated.all() and not truncated.any()
        for i, env in enumerate(singles):
            _, reward, _, _, info = env.step(actions[i])
            assert reward == rewards[i]
            assert info["mode"] == infos["mode"][i]
            assert info["perceived_dims_mm"] == list(infos["perceived_dims_mm"][i])
            if info["finger_forces_n"] is not None:
                assert list(infos["finger_forces_n"][i]) == info["finger_forces_n"]
            assert np.array_equal(env.reset()[0], obs[i])
    vec.close()


def test_vector_actions_are_checked_before_any_trial_runs():
    vec = graspbench.GraspVecEnv(num_envs=2)
    vec.reset(seed=1)
    with pytest.raises(ValueError, match="session 1: action theta_deg = 100 is outside"):
        vec.step([[10.0, 10.0], [100.0, 0.0]])
    _, _, _, _, infos = vec.step([[10.0, 10.0], [10.0, 10.0]])
    assert list(infos["interaction"]) == [0, 0]


def test_load_run_gives_the_trials_and_the_summary(out):
    summary = graspbench.bench("sim-kinematic-v1", {"random": "random"}, epochs=2, seed=1, out=out)
    run = graspbench.load_run(out, frame=False)
    assert run.summary == summary
    assert run.manifest["study"] == "bench"
    trials = run.trials
    assert isinstance(trials, np.ndarray)
    assert set(trials["role"]) == {"learn", "probe", "independent"}
    assert trials["success"].dtype == np.bool_
    # Counters and indices are integers, as in the CSV.
    for column in ("epoch", "interaction", "object"):
        assert trials[column].dtype == np.int64, column
    learn = trials[trials["role"] == "learn"]
    assert len(learn) == 2 * 300
    by_epoch = [learn[learn["epoch"] == e]["success"].mean() for e in (0, 1)]
    assert by_epoch == pytest.approx(summary["learners"]["random"]["per_epoch_hit_rate"])
    with pytest.raises(FileNotFoundError, match="not a graspbench run folder|not found"):
        graspbench.load_run(out / "missing")


def test_load_run_gives_a_data_frame_when_pandas_is_installed(out):
    pandas = pytest.importorskip("pandas")
    graspbench.bench("sim-kinematic-v1", {"random": "random"}, epochs=1, seed=1, out=out)
    frame = graspbench.load_run(out).trials
    assert isinstance(frame, pandas.DataFrame)
    assert list(frame.columns[:5]) == ["learner", "epoch", "interaction", "object", "role"]
