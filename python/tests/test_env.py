"""The Gymnasium environment: the checker, the spaces, errors, and that its episodes are the
benchmark's own attempts for the same seed."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import graspbench
from conftest import ROOT, Recorder

TASKS = ["sim-kinematic-v1", "sim-physics-v1"]


@pytest.mark.parametrize("task", TASKS)
def test_check_env_passes(task):
    env = gymnasium.make("graspbench/Grasp-v0", task=task)
    check_env(env.unwrapped)
    env.close()


def test_the_interface_of_the_issue():
    env = gymnasium.make("graspbench/Grasp-v0", task="sim-kinematic-v1")
    obs, info = env.reset(seed=1)
    assert obs.dtype == np.float32 and obs.shape == (3,)
    assert info["percept_names"] == ["h_mm", "w_mm", "l_mm"]
    assert env.observation_space.contains(obs)
    obs2, reward, terminated, truncated, info = env.step(np.array([0.0, 0.0], dtype=np.float32))
    assert terminated and not truncated and reward in (0.0, 1.0)
    assert info["mode"] in ("Success", "TooWide")
    assert (reward == 1.0) == (info["mode"] == "Success")
    assert info["true_dims_mm"] == pytest.approx(info["perceived_dims_mm"])
    # The kinematic oracle: the extent across the fingers at theta = 0 is w.
    assert info["closing_extent_mm"] == pytest.approx(info["true_dims_mm"][1])
    assert info["finger_forces_n"] is None
    assert graspbench.tasks() == ["sim-kinematic-v1", "sim-kinematic-v2", "sim-physics-v1", "sim-physics-v2", "lab-v1", "lab-shape-v1", "sim-kinematic-range-v1", "sim-kinematic-preshape-v1", "objects-procedural-v2", "objects-pybullet-v2", "objects-procedural-range-v2", "sim-physics-preshape-v2"]


def test_the_laboratory_task_is_benchmarked_not_stepped():
    # A laboratory run grasps one object again and again: bench runs it, the env does not.
    with pytest.raises(ValueError, match="not one the environment serves; the environment serves sim-kinematic-v1, sim-kinematic-v2, sim-physics-v1"):
        gymnasium.make("graspbench/Grasp-v0", task="lab-v1")


def test_a_physics_step_reports_what_the_trial_measured():
    env = gymnasium.make("graspbench/Grasp-v0", task="sim-physics-v1")
    env.reset(seed=3)
    _, reward, _, _, info = env.step(np.array([0.0, 0.0]))
    for key in ("finger_forces_n", "lift_m", "slip_m", "true_dims_mm", "perceived_dims_mm", "mode"):
        assert info[key] is not None, key
    assert len(info["finger_forces_n"]) == 2
    if reward == 1.0:
        assert min(info["finger_forces_n"]) > 0 and info["lift_m"] > 0.05


def test_bad_input_raises_value_error():
    with pytest.raises(ValueError, match="unknown task 'nope'"):
        graspbench.GraspEnv(task="nope")
    env = graspbench.GraspEnv()
    env.reset(seed=1)
    with pytest.raises(ValueError, match="theta_deg = 120 is outside"):
        env.step([120.0, 0.0])
    with pytest.raises(ValueError, match="3 values"):
        env.step([1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="not a finite number"):
        env.step([float("nan"), 0.0])
    # A rejected action changes nothing: the episode still waits for its action.
    _, _, terminated, _, info = env.step([10.0, 10.0])
    assert terminated and info["interaction"] == 0
    with pytest.raises(gymnasium.error.ResetNeeded):
        env.step([10.0, 10.0])


def test_reset_with_a_seed_restarts_the_stream_and_without_one_moves_on():
    env = graspbench.GraspEnv()
    first, _ = env.reset(seed=5)
    env.step([45.0, 0.0])
    second, info = env.reset()
    again, _ = env.reset(seed=5)
    assert np.array_equal(first, again)
    assert info["object_name"] == "box"
    _, _, _, _, step = env.step([45.0, 0.0])
    assert step["interaction"] == 0


def _bench_attempts(task, out, seed):
    log = []
    summary = graspbench.bench(task, {"recorder": lambda **hello: Recorder(log, **hello)}, epochs=1, seed=seed, out=out, threads=1)
    assert summary["learners"]["recorder"]["failed_epochs"] == 0
    return log


@pytest.mark.parametrize("task,episodes", [("sim-kinematic-v1", 300), ("sim-physics-v1", 25)])
def test_episodes_for_a_seed_are_the_benchmarks_learn_attempts(task, episodes, out):
    log = _bench_attempts(task, out, seed=11)
    env = graspbench.GraspEnv(task=task)
    env.reset(seed=11)
    for i, (percept, action, success) in enumerate(log[:episodes]):
        if i:
            env.reset()
        _, reward, _, _, info = env.step(np.array(action))
        assert info["perceived_dims_mm"] == percept, i
        assert (reward == 1.0) == success, i
    trials = graspbench.load_run(out, frame=False).trials
    learn = trials[trials["role"] == "learn"]
    assert len(learn) == len(log)
    assert [bool(s) for s in learn["success"]] == [s for _, _, s in log]


def test_a_rust_panic_is_a_graspbench_error_and_python_lives_on():
    from graspbench import _native

    with pytest.raises(graspbench.GraspbenchError, match="panicked.*boundary check"):
        _native._panic_for_test("boundary check")
    # The interpreter and the module still work after the panic.
    env = graspbench.GraspEnv(task="sim-kinematic-v1")
    obs, _ = env.reset(seed=1)
    assert obs.shape == (3,)


@pytest.mark.parametrize("task", TASKS)
def test_rgb_array_renders_the_last_grasp(task):
    env = gymnasium.make("graspbench/Grasp-v0", task=task, render_mode="rgb_array")
    check_env(env.unwrapped)
    env.reset(seed=1)
    empty = env.render()
    assert empty.dtype == np.uint8 and empty.shape == (256, 256, 3)
    # Before the grasp: the pad with a grey border, no object drawn.
    assert tuple(empty[0, 0]) == (150, 150, 150)
    assert len(np.unique(empty.reshape(-1, 3), axis=0)) == 2
    _, reward, _, _, info = env.step(np.array([0.0, 0.0], dtype=np.float32))
    image = env.render()
    assert tuple(image[0, 0]) == ((40, 170, 60) if reward == 1.0 else (200, 50, 40))
    # The object's box covers about w × l mm² of the 240 mm view (object colour pixels).
    _, w, l = info["true_dims_mm"]
    object_px = np.all(image == (86, 132, 196), axis=-1).sum()
    expected_px = w * l * (256 / 240.0) ** 2
    assert 0.6 * expected_px < object_px <= 1.05 * expected_px
    # Without a render mode, render() gives nothing.
    assert graspbench.GraspEnv(task=task).render() is None


def _graspbench_binary():
    """The CLI built beside this package: $GRASPBENCH_BIN (scripts/test sets it), else the
    workspace's release or debug build."""
    import os

    candidates = [os.environ.get("GRASPBENCH_BIN")] + [str(ROOT / "target" / p / "graspbench") for p in ("release", "debug")]
    return next((c for c in candidates if c and os.path.exists(c)), None)


def test_physics_episodes_are_graspbench_trial_runs(tmp_path):
    import json
    import subprocess

    binary = _graspbench_binary()
    if binary is None:
        pytest.skip("no graspbench binary built (cargo build); scripts/test sets GRASPBENCH_BIN")
    # The task's own scene (the v1 tasks keep the physics they were defined with), as a file.
    scene = tmp_path / "sim-physics-v1.toml"
    subprocess.run([binary, "scene", "export", "--task", "sim-physics-v1", "--out", str(scene)], check=True, cwd=ROOT, capture_output=True)
    env = graspbench.GraspEnv(task="sim-physics-v1")
    env.reset(seed=5)
    rng = np.random.default_rng(5)
    for i in range(4):
        if i:
            env.reset()
        action = [float(a) for a in rng.uniform(env.action_space.low, env.action_space.high)]
        _, _, _, _, info = env.step(action)
        h, w, l = info["true_dims_mm"]
        x, y = info["placement_xy_m"]
        command = [binary, "trial", f"--scene={scene}", f"--object=box:{h!r}x{w!r}x{l!r}", f"--xy={x!r},{y!r}", f"--yaw={info['placement_yaw_deg']!r}",
                   f"--theta={action[0]!r}", f"--phi={action[1]!r}", "--json"]
        out = subprocess.run(command, capture_output=True, text=True, check=True, cwd=ROOT)
        trial = json.loads(out.stdout)
        # The same trial, bit for bit: its outcome and every force and distance it measured.
        mode = trial["outcome"] if isinstance(trial["outcome"], str) else next(iter(trial["outcome"]))
        assert mode == info["mode"], (i, command)
        assert (trial["finger_forces_n"], trial["lift_m"], trial["slip_m"], trial["final_gap_m"]) == (
            info["finger_forces_n"], info["lift_m"], info["slip_m"], info["final_gap_m"]), (i, command)


def _drawn_jaw_axis(image, centre_mm):
    """The axis the jaws lie along in a rendered frame, measured from its pixels: the principal
    direction of the jaw-coloured pixels within 70 mm of the aimed centre (x right, y up)."""
    from graspbench import render

    x, y = render._grid()
    near = np.hypot(x - centre_mm[0], y - centre_mm[1]) < 70.0
    mask = np.all(image == render._JAW, axis=-1) & near
    points = np.stack([x[mask], y[mask]])
    points = points - points.mean(axis=1, keepdims=True)
    values, vectors = np.linalg.eigh(points @ points.T)
    return vectors[:, np.argmax(values)]


def test_the_rendered_jaws_lie_along_the_trials_finger_axis():
    from graspbench import _native, render

    env = graspbench.GraspEnv(task="sim-kinematic-v1", render_mode="rgb_array")
    env.reset(seed=3)
    _, _, _, _, step = env.step(np.array([0.0, 0.0]))
    for yaw in (0.0, 30.0, -55.0):
        for theta in (0.0, 20.0, 45.0, 70.0, 90.0):
            for phi in (0.0, 30.0, 60.0):
                info = dict(step, action=[theta, phi], placement_yaw_deg=yaw, placement_xy_m=[0.01, -0.02])
                image = render.draw(info, env.percept_names, 70.0)
                drawn = _drawn_jaw_axis(image, (10.0, -20.0))
                # The trial's gripper built at the pose of this action: its fingers' axis.
                fingers = np.array(_native.finger_axis(yaw, theta, phi))
                assert abs(fingers[2]) < 1e-6, "the closing axis is horizontal"
                fingers = fingers[:2] / np.linalg.norm(fingers[:2])
                angle = np.degrees(np.arccos(min(1.0, abs(float(drawn @ fingers)))))
                assert angle < 2.0, (yaw, theta, phi, drawn, fingers)
                assert np.allclose(render.jaw_axis(info), fingers, atol=1e-6) or np.allclose(render.jaw_axis(info), -fingers, atol=1e-6)


def test_theta_turns_the_rendered_jaws_and_the_frame_says_what_it_shows():
    from graspbench import render

    # The issue's case: a 74.5 x 39.6 mm footprint grasped at (90°, 0°) and at (0°, 0°).
    base = {"success": True, "mode": "Success", "true_dims_mm": [50.0, 74.5, 39.6], "perceived_dims_mm": [50.0, 74.5, 39.6],
            "placement_xy_m": [0.0, 0.0], "placement_yaw_deg": 0.0}
    across = render.draw(dict(base, action=[90.0, 0.0]), ["h_mm", "w_mm", "l_mm"], 70.0)
    along = render.draw(dict(base, action=[0.0, 0.0], success=False, mode="EmptyClose"), ["h_mm", "w_mm", "l_mm"], 70.0)
    jaws = lambda image: np.all(image == render._JAW, axis=-1)[40:216, 40:216]
    assert (jaws(across) != jaws(along)).sum() > 300, "the jaws are drawn where each action put them"
    # θ, φ and the outcome are written at the top; a scale bar and a legend at the bottom.
    text = lambda image: np.all(image == render._TEXT, axis=-1)
    assert text(across)[6:24].sum() > 100 and text(across)[200:250].sum() > 100
    assert (text(across)[6:24] != text(along)[6:24]).sum() > 50, "another action and outcome, other words"
    scale_px = round(render.SCALE_BAR_MM * 256 / render.VIEW_MM)
    row = 256 - 6 - 8
    assert text(across)[row, 10:10 + scale_px].all(), "the 50 mm bar is 53 px of the 240 mm view"
    # φ moves where the approach comes from, not the jaws.
    tilted = render.draw(dict(base, action=[90.0, 60.0]), ["h_mm", "w_mm", "l_mm"], 70.0)
    approach = lambda image: np.all(image == render._APPROACH, axis=-1)[40:216, 40:216].sum()
    assert approach(tilted) > approach(across) + 30
    assert (jaws(tilted) == jaws(across)).all()


def test_actions_of_another_shape_and_unknown_keywords_are_refused():
    env = graspbench.GraspEnv(task="sim-kinematic-v1")
    env.reset(seed=1)
    with pytest.raises(ValueError, match=r"the action has shape \(1, 2\), the action space's shape is \(2,\)"):
        env.step(np.array([[10.0, 20.0]]))
    with pytest.raises(ValueError, match="the action has 3 values, the action space has 2"):
        env.step([1.0, 2.0, 3.0])
    with pytest.raises(TypeError, match="typo_kwarg"):
        gymnasium.make_vec("graspbench/Grasp-v0", num_envs=2, task="sim-kinematic-v1", typo_kwarg=3)
    with pytest.raises(TypeError, match="typo_kwarg"):
        gymnasium.make("graspbench/Grasp-v0", task="sim-kinematic-v1", typo_kwarg=3)
    vec = gymnasium.make_vec("graspbench/Grasp-v0", num_envs=2, task="sim-kinematic-v1")
    vec.reset(seed=1)
    with pytest.raises(ValueError, match=r"the actions have shape \(4,\), the batched action space's shape is \(2, 2\)"):
        vec.step(np.zeros(4))


def test_tasks_say_which_the_environment_serves():
    assert graspbench.tasks() == ["sim-kinematic-v1", "sim-kinematic-v2", "sim-physics-v1", "sim-physics-v2", "lab-v1", "lab-shape-v1", "sim-kinematic-range-v1", "sim-kinematic-preshape-v1", "objects-procedural-v2", "objects-pybullet-v2", "objects-procedural-range-v2", "sim-physics-preshape-v2"]
    assert graspbench.tasks(environment=True) == ["sim-kinematic-v1", "sim-kinematic-v2", "sim-physics-v1", "sim-physics-v2", "sim-kinematic-range-v1", "sim-kinematic-preshape-v1", "objects-procedural-v2", "objects-pybullet-v2", "objects-procedural-range-v2", "sim-physics-preshape-v2"]
    with pytest.raises(ValueError, match=r"task 'lab-v1' is a benchmark task for graspbench.bench.*serves sim-kinematic-v1, sim-kinematic-v2, sim-physics-v1, sim-physics-v2, sim-kinematic-range-v1"):
        gymnasium.make("graspbench/Grasp-v0", task="lab-v1")


def test_the_renderer_takes_the_gripper_span_from_the_native_oracle():
    # No span of the Python package's own: the native session reads it from the task's oracle
    # (the kinematic oracle's span, the physics scene's gripper opening).
    for task in ("sim-kinematic-v1", "sim-physics-v1"):
        env = graspbench.GraspEnv(task=task, render_mode="rgb_array")
        assert env._session.gripper_span_mm == 70.0, task
    assert not hasattr(graspbench.env, "_span_mm")
