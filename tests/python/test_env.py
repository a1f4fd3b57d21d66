"""fras.RetractionEnv: reset/step semantics, determinism per seed, the FRAS loop from Python,
invalid actions, numpy shapes and units. The learning agent's view (the task in the observation,
the spaces as data, legal actions, ends, reward) is in test_agent.py."""

import threading

import numpy as np
import pytest

import fras
from conftest import SMALL

TIMINGS = {"wall_s", "plan_ms", "sim_ms_per_tick", "safety_ms_per_tick"}


@pytest.fixture
def env():
    with fras.RetractionEnv(overrides=SMALL) as e:
        yield e


def test_reset_gives_numpy_observations_in_mm_and_newtons(env):
    obs, info = env.reset(seed=11)
    assert set(obs) == set(env.observation_space.keys())
    points = obs["tissue_points_mm"]
    assert points.dtype == np.float64 and points.ndim == 2 and points.shape[1] == 3
    # 10 mm elements over the 100 x 120 mm paper tissue: an 11 x 13 top surface at z = 5 mm.
    assert points.shape[0] == 11 * 13
    np.testing.assert_allclose(points.min(axis=0), [-50, -60, 5])
    np.testing.assert_allclose(points.max(axis=0), [50, 60, 5])
    assert obs["tool_tips_mm"].shape == (2, 3) and obs["tool_tips_mm"].dtype == np.float64
    assert (obs["tool_tips_mm"][:, 2] > 5).all()  # both tools above the tissue at the start
    assert obs["jaw_deg"].shape == (2,) and obs["tool_force_N"].shape == (2,)
    np.testing.assert_array_equal(obs["tool_force_N"], [0, 0])
    assert isinstance(obs["visibility"], float) and obs["visibility"] == 0.0
    context = info["context"]
    assert context["grid"] == 5 and len(context["blocks"]) == 25
    assert set(context["arms"]) == {"psm1", "psm2"}
    assert context["arms"]["psm1"]["closed_gripper"] is False
    assert info["context_lp"].startswith("grid(5).")
    assert "block(b(3,3))." in info["context_lp"]
    assert info["t_s"] == 0.0 and info["ticks"] == 0 and info["seed"] == 11


def test_the_episode_loop_from_python_replays_run_episode(env):
    """plan, step through the plan until an action fails, re-plan: fras's own loop, tick for tick."""
    env.reset(seed=11)
    rewards = []
    terminated = False
    while not terminated:
        plan = env.plan()
        assert isinstance(plan, fras.Plan) and plan.explanation
        assert plan.status == "found"
        for action in plan:
            assert set(action) == {"kind", "arm", "block", "step", "reason"}
            obs, reward, terminated, truncated, info = env.step(action)
            rewards.append(reward)
            assert not truncated
            if info["failure"] or terminated:
                break
    assert terminated and info["success"] and info["failure"] is None
    assert info["end_reason"] == "ROI exposed"
    result = env.result()
    expected = fras.run_episode(seed=11, overrides=SMALL)
    for key in ("ticks", "visibility", "visible", "max_tool_force_N", "episode_s", "end_reason"):
        assert result[key] == expected[key], key
    # The loop plans once more to learn that the goal is reached; the environment ends the episode
    # as the step exposes the ROI.
    assert len(result["plan_ms"]) == len(expected["plan_ms"]) - 1
    # The default reward: visibility gain, minus force_penalty (0.5) where the action's force
    # reached ε, minus step_cost (0.01) per step.
    assert sum(rewards) == pytest.approx(
        obs["visibility"] - 0.5 * (expected["max_tool_force_N"] >= 0.5) - 0.01 * len(rewards))
    with pytest.raises(fras.FrasError, match="the episode has ended"):
        env.step("release(psm1)")


def test_same_seed_same_actions_same_observations(env):
    runs = []
    for seed in (4, 4, 5):
        obs, info = env.reset(seed=seed)
        reach = env.legal_actions()[0]
        steps = [env.step(reach), env.step(reach.replace("reach", "grasp"))]
        runs.append((info["context_lp"], steps[-1][0], steps[-1][4]["ticks"]))
    (lp_a, obs_a, ticks_a), (lp_b, obs_b, ticks_b), (lp_c, _, _) = runs
    assert lp_a == lp_b and ticks_a == ticks_b
    for key in obs_a:
        np.testing.assert_array_equal(obs_a[key], obs_b[key])
    assert lp_a != lp_c  # another seed, other attachment points


def test_step_semantics_and_info(env):
    env.reset(seed=11)
    obs, reward, terminated, truncated, info = env.step("reach(psm1,b(1,3))")
    assert (terminated, truncated, info["failure"], reward) == (False, False, None, -0.01)
    assert info["action"] == "reach(psm1,b(1,3))" and info["step_ticks"] > 0 and info["ticks"] == info["step_ticks"]
    assert info["context"]["arms"]["psm1"]["at"] == (1, 3)
    assert info["force_limit_N"] == 0.5 and info["step_max_force_N"] == 0.0
    np.testing.assert_allclose(obs["tool_tips_mm"][0], info["context"]["blocks"][10]["point_mm"], atol=5)
    obs, _, _, _, info = env.step({"kind": "grasp", "arm": "psm1", "block": [1, 3]})
    assert obs["jaw_deg"][0] < 20 and info["context"]["arms"]["psm1"]["in_hand"] == (1, 3)
    # A grasp with the jaw already closed is refused before anything moves.
    ticks = info["ticks"]
    with pytest.raises(ValueError, match=r"grasp\(psm1,b\(1,3\)\): not executable now \(.*psm1: gripper closed"):
        env.step("grasp(psm1,b(1,3))")
    assert env.ticks == ticks
    assert env.legal_actions() == ["pull(psm1,b(1,3))"]
    assert "steps=2" in repr(env) and "seed=11" in repr(env) and "scenario='standard'" in repr(env)


@pytest.mark.parametrize(
    "action, message",
    [
        ("reach(psm2,b(6,1))", r"action reach\(psm2,b\(6,1\)\): block b\(6,1\) lies outside the 5x5 grid"),
        ({"kind": "pull", "arm": "psm1", "block": (1, 9)}, "outside the 5x5 grid"),
        ("lift(psm1,b(1,1))", "expected one of reach, grasp, release, pull, move, got 'lift'"),
        ({"kind": "reach", "arm": "psm3", "block": (1, 1)}, "expected psm1 or psm2, got 'psm3'"),
        ({"kind": "reach", "arm": "psm1"}, "reach names a block"),
        ({"kind": "reach", "arm": "psm1", "block": (0, 1)}, r"block: expected \(i, j\) with integers i, j >= 1"),
        ({"kind": "reach", "arm": "psm1", "blok": (1, 1)}, "unknown key 'blok'"),
        (4.2, "action: expected a dict"),
        (202, r"action: expected an index in \[0, 202\), got 202"),
    ],
)
def test_invalid_actions_raise_value_error_with_fras_message(env, action, message):
    env.reset(seed=11)
    with pytest.raises(ValueError, match=message):
        env.step(action)
    assert env.ticks == 0 and env.steps == 0


def test_a_reach_the_kinematics_refuse_is_a_value_error():
    # A 1 m tissue: its corners lie beyond the PSM's 240 mm insertion.
    big = {"tissue.size_mm": [1000, 1000, 5], "tissue.element_mm": 40, "awareness.grid": 3,
           "awareness.close_radius_mm": 60, "roi.margin_mm": 100, "solver.threads": 1}
    with fras.RetractionEnv(overrides=big) as env:
        _, info = env.reset(seed=11)
        assert info["context"]["blocks"][0]["reachable_by"] is None
        with pytest.raises(ValueError, match=r"psm1 cannot reach block \(1,1\): outer_insertion would be"):
            env.step("reach(psm1,b(1,1))")


def test_custom_reward_and_step_limit():
    calls = []

    def reward(obs_before, action, obs, info):
        calls.append((obs_before["visibility"], action["kind"], obs["visibility"], info["action"]))
        return -1.5

    with fras.RetractionEnv(overrides=SMALL, reward=reward, max_steps=2) as env:
        env.reset(seed=11)
        assert env.step("reach(psm1,b(1,3))")[1:4] == (-1.5, False, False)
        _, r, terminated, truncated, info = env.step("grasp(psm1,b(1,3))")
        assert (r, terminated, truncated, info["end_reason"]) == (-1.5, False, True, "step limit: 2 steps reached")
        assert info["success"] is False and info["failure"] is None
    assert calls == [(0.0, "reach", 0.0, "reach(psm1,b(1,3))"), (0.0, "grasp", 0.0, "grasp(psm1,b(1,3))")]


def test_lifecycle_errors_and_seeding():
    env = fras.RetractionEnv(overrides=SMALL)
    assert "not reset" in repr(env) and env.seed is None
    with pytest.raises(fras.FrasError, match="call reset"):
        env.step("reach(psm1,b(1,1))")
    env.reset()
    assert env.seed == 1  # the config's seed first ...
    env.reset()
    assert env.seed == 2  # ... then the next one
    env.close()
    with pytest.raises(fras.FrasError, match="call reset"):
        env.plan()
    with pytest.raises(ValueError, match="max_steps: expected an integer >= 1"):
        fras.RetractionEnv(max_steps=0)
    with pytest.raises(ValueError, match="reward: expected None or a callable"):
        fras.RetractionEnv(reward=3)


def test_parse_action_gives_the_step_dict():
    assert fras.parse_action("reach(psm2,b(2,3))") == {
        "kind": "reach", "arm": "psm2", "block": (2, 3), "step": 0, "reason": ""}
    with pytest.raises(fras.InputError, match="release"):
        fras.parse_action("relase(psm1)")


def test_numpy_numbers_are_taken_as_python_numbers():
    with fras.RetractionEnv(overrides={**SMALL, "force.limit_n": np.float64(0.45), "awareness.grid": np.int64(5)}) as env:
        assert env.force_limit_N == 0.45 and env.grid == 5
        env.reset(seed=np.uint32(11))
        _, _, _, _, info = env.step({"kind": "reach", "arm": "psm1", "block": np.array([1, 3])})
        assert info["action"] == "reach(psm1,b(1,3))" and env.seed == 11
        with pytest.raises(ValueError, match="step: expected an integer >= 0"):
            env.step({"kind": "grasp", "arm": "psm1", "block": (1, 3), "step": "first"})


def test_a_second_thread_is_refused_while_a_step_runs():
    with fras.RetractionEnv(overrides=SMALL) as env:
        env.reset(seed=11)
        started = threading.Event()
        worker = threading.Thread(target=lambda: (started.set(), env.step("reach(psm1,b(1,3))")))
        worker.start()
        started.wait()
        outcomes = set()
        while worker.is_alive():
            try:
                env.step(4.2)  # refused as invalid when the env is free, without releasing the GIL
            except fras.InputError:
                outcomes.add("free")
            except fras.FrasError as error:
                assert "busy in another thread" in str(error)
                outcomes.add("busy")
        worker.join()
        assert "busy" in outcomes and env.steps == 1


@pytest.mark.parametrize("scenario", ["standard", "nolimit"])
def test_a_failed_fe_solve_ends_the_episode_as_a_safe_stop(scenario):
    """Every solve fails (faults.fe_nonconvergence = 1): the first step is the episode's last, in the
    nolimit scenario (monitor in shadow mode) as in the others."""
    with fras.RetractionEnv(overrides={**SMALL, "faults.fe_nonconvergence": 1.0}, scenario=scenario) as env:
        env.reset(seed=3)
        obs, reward, terminated, truncated, info = env.step("reach(psm1,b(1,3))")
        # A safe stop is a terminal state (the arms hold in FAULT), not a truncation.
        assert terminated and not truncated and not info["success"]
        assert info["end_reason"].startswith("safe stop: solver_failure: "), info["end_reason"]
        assert info["failure"] == info["end_reason"]
        assert "injected FE non-convergence" in info["end_reason"]
        with pytest.raises(fras.FrasError, match="the episode has ended"):
            env.step("reach(psm1,b(1,3))")


def test_predict_gives_the_look_ahead_of_a_candidate_deterministically(env):
    env.reset(seed=11)
    prediction = env.predict((3, 3), "tilt20")
    assert prediction["block"] == (3, 3) and prediction["trajectory"] == "tilt20"
    assert prediction["arm"] in {"psm1", "psm2"}
    assert 0.0 <= prediction["visibility"] <= 1.0 and prediction["force_N"] >= 0.0
    assert prediction["exposes"] == (prediction["error"] == "" and prediction["visibility"] > 0.7)
    again = env.predict((3, 3), "tilt20")
    assert again["visibility"] == prediction["visibility"] and again["force_N"] == prediction["force_N"]
    assert env.plan().status == "found"  # the episode goes on as before
    with pytest.raises(ValueError):
        env.predict((3, 3), "sideways")
