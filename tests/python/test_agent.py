"""fras.RetractionEnv as a learning agent meets it: the task in the observation, the spaces as
data, legal actions from the knowledge base, unexecutable actions refused before anything moves,
success and failure told apart, Gymnasium's terminated/truncated, the reward's terms, errors that
name the Python argument."""

import numpy as np
import pytest

import fras
from conftest import SMALL

# Seeds of the SMALL tissue (conftest.py) on which the FRAS plan shows what a test needs, found by
# running the plan: the first pull stops at ε with the ROI exposed; the first pull stops at ε with
# the ROI hidden and the lateral move that follows holds the force near ε.
SUCCESS_AT_LIMIT_SEED = 1
HELD_FORCE_SEED = 5


@pytest.fixture
def env():
    with fras.RetractionEnv(overrides=SMALL) as e:
        yield e


def run_fras_plan(env, seed):
    """The FRAS loop from Python; returns the last step's result."""
    env.reset(seed=seed)
    while True:
        plan = env.plan()
        assert plan.status == "found", plan.reason
        for action in plan:
            step = env.step(action)
            if step[2] or step[3]:
                return step
            if step[4]["failure"]:
                break


def test_two_seeds_differ_in_what_the_agent_sees(env):
    obs5, _ = env.reset(seed=5)
    obs6, _ = env.reset(seed=6)
    assert not np.array_equal(obs5["roi_mm"], obs6["roi_mm"])
    assert not np.array_equal(obs5["ap_centers_mm"], obs6["ap_centers_mm"])
    assert not np.array_equal(obs5["fixed"], obs6["fixed"])


def test_the_task_is_in_the_observation(env):
    obs, info = env.reset(seed=5)
    context = info["context"]
    np.testing.assert_allclose(obs["roi_mm"], context["roi_mm"])
    n = env.grid
    above = [b["block"] for b in context["blocks"] if b["above_roi"]]
    assert list(obs["roi_block"]) == list(above[0]) and obs["above_roi"].sum() == 1
    assert obs["above_roi"][above[0][0] - 1, above[0][1] - 1] == 1
    # The grid's fluents, indexed [i-1, j-1], are the context's.
    for b in context["blocks"]:
        i, j = b["block"][0] - 1, b["block"][1] - 1
        assert obs["fixed"][i, j] == b["fixed"] and obs["failed"][i, j] == b["failed"]
        assert obs["reachable"][0, i, j] == (b["reachable_by"] == "psm1")
        assert obs["reachable"][1, i, j] == (b["reachable_by"] == "psm2")
    assert obs["fixed"].shape == (n, n) and obs["fixed"].dtype == np.int8
    # The attachment discs: round(f N^2) of them, on the support (z = 0).
    assert obs["ap_centers_mm"].shape == (env.attachment_count, 3) == (round(0.3 * n * n), 3)
    np.testing.assert_array_equal(obs["ap_centers_mm"][:, 2], 0)
    assert (obs["ap_radius_mm"] > 0).all()
    # No grasp yet: (0, 0) for each arm; then psm1's grasp names its block.
    np.testing.assert_array_equal(obs["grasp_block"], [[0, 0], [0, 0]])
    reach = env.legal_actions()[0]
    block = fras.parse_action(reach)["block"]
    env.step(reach)
    obs, *_ = env.step(reach.replace("reach", "grasp"))
    arm = 0 if reach.startswith("reach(psm1") else 1
    assert tuple(obs["grasp_block"][arm]) == block and obs["closed_gripper"][arm] == 1


def test_the_spaces_describe_every_observation(env):
    n = env.grid
    assert env.action_space.n == len(env.actions) == 2 * (4 * n * n + 1)
    assert env.actions[0] == "reach(psm1,b(1,1))" and env.actions[1] == "reach(psm1,b(1,2))"
    assert env.actions[4 * n * n] == "release(psm1)" and env.actions[-1] == "release(psm2)"
    assert env.action_index("pull(psm2,b(3,4))") == (4 * n * n + 1) + 2 * n * n + 2 * n + 3
    space = env.observation_space
    assert space["tissue_points_mm"].shape == (env.tissue_point_count, 3) == (11 * 13, 3)
    assert space["reachable"].shape == (2, n, n) and space["reachable"].dtype == np.int8
    obs, _ = env.reset(seed=5)
    assert space.contains(obs)
    for _ in range(3):
        obs, *_ = env.step(env.action_space.sample(np.random.default_rng(0), mask=env.action_mask()))
        assert space.contains(obs)
    assert space["visibility"].contains(0.5) and not space["visibility"].contains(1.5)


def test_legal_actions_come_from_the_knowledge_base(env):
    obs, info = env.reset(seed=5)
    legal = env.legal_actions()
    mask = env.action_mask()
    assert mask.dtype == bool and mask.sum() == len(legal)
    assert [env.actions[k] for k in np.flatnonzero(mask)] == sorted(legal, key=env.action_index)
    # At the start: a reach of each admissible block by its arm, nothing else.
    admissible = {(b["reachable_by"], b["block"]) for b in info["context"]["blocks"]
                  if b["reachable_by"] and not b["fixed"] and not b["failed"]}
    assert {(a["arm"], a["block"]) for a in map(fras.parse_action, legal)} == admissible
    assert all(a.startswith("reach(") for a in legal)
    # A random policy over the legal actions meets no ValueError in a whole episode.
    rng = np.random.default_rng(1)
    for _ in range(env.max_steps):
        legal = env.legal_actions()
        _, _, terminated, truncated, info = env.step(legal[rng.integers(len(legal))])
        if terminated or truncated:
            break
    assert info["end_reason"]


def test_an_unexecutable_action_raises_before_anything_moves(env):
    obs, info = env.reset(seed=5)
    fixed = next(b for b in info["context"]["blocks"] if b["fixed"] and b["reachable_by"])
    atom = f"reach({fixed['reachable_by']},b({fixed['block'][0]},{fixed['block'][1]}))"
    with pytest.raises(ValueError, match=r"not executable now \(block .* is close to an AP"):
        env.step(atom)
    with pytest.raises(ValueError, match=r"pull\(psm1,b\(3,3\)\): not executable now"):
        env.step("pull(psm1,b(3,3))")
    with pytest.raises(ValueError, match=r"release\(psm2\): not executable now \(psm2: gripper open"):
        env.step("release(psm2)")
    assert env.ticks == 0 and env.steps == 0
    np.testing.assert_array_equal(env.step(env.legal_actions()[0])[0]["tool_force_N"], [0, 0])


def test_a_pull_stopped_by_the_force_limit_with_the_roi_exposed_is_a_success(env):
    _, reward, terminated, truncated, info = run_fras_plan(env, seed=SUCCESS_AT_LIMIT_SEED)
    assert terminated and not truncated
    assert info["success"] and info["end_reason"] == "ROI exposed" and info["failure"] is None
    assert info["outcome"].startswith("force limit: ") and info["caused_force_limit"]
    assert info["step_max_force_N"] >= 0.5
    # Visibility gained, minus the force penalty and the step cost.
    with pytest.raises(fras.FrasError, match=r"the episode has ended \(ROI exposed\): call reset"):
        env.step("release(psm1)")
    with pytest.raises(fras.FrasError, match="the episode has ended"):
        env.legal_actions()
    env.reset(seed=SUCCESS_AT_LIMIT_SEED)
    assert env.steps == 0


def test_force_held_while_doing_nothing_costs_nothing(env):
    """A pull the force limit stopped caused its force: penalised. The lateral move that follows
    starts at that force and only holds it (the force does not rise past its start): no
    penalty, only the step cost and the visibility change."""
    env.reset(seed=HELD_FORCE_SEED)
    steps = []
    while len(steps) < 6:
        plan = env.plan()
        assert plan.status == "found"
        for action in plan:
            obs, reward, terminated, truncated, info = env.step(action)
            steps.append((reward, info))
            if terminated or truncated or info["failure"]:
                break
        if terminated or truncated:
            break
    stopped = next(k for k, (_, i) in enumerate(steps) if i["outcome"].startswith("force limit"))
    gain = steps[stopped][1]["context"]["visibility"] - steps[stopped - 1][1]["context"]["visibility"]
    assert steps[stopped][1]["caused_force_limit"]
    assert steps[stopped][0] == pytest.approx(gain - 0.5 - 0.01)
    held = steps[stopped + 1]
    assert held[1]["action"].startswith("move(") and held[1]["step_max_force_N"] >= 0.5
    assert not held[1]["caused_force_limit"]
    gain = held[1]["context"]["visibility"] - steps[stopped][1]["context"]["visibility"]
    assert held[0] == pytest.approx(gain - 0.01)


def test_a_time_limit_truncates_and_is_not_a_safe_stop():
    with fras.RetractionEnv(overrides=SMALL, max_episode_s=1.0) as env:
        env.reset(seed=5)
        _, _, terminated, truncated, info = env.step(env.legal_actions()[0])
        assert truncated and not terminated and not info["success"]
        assert info["end_reason"] == "time limit: 1 s of simulated time reached"
        assert "safe stop" not in info["end_reason"]
        with pytest.raises(fras.FrasError, match="the episode has ended"):
            env.step(env.actions[0])


def test_errors_name_the_python_argument():
    with pytest.raises(ValueError, match=r"^scenario: expected one of standard, ignore_aps, nolimit, got 'bogus'"):
        fras.RetractionEnv(scenario="bogus")
    with pytest.raises(ValueError, match=r"^overrides: awareness.grid: expected an integer in \[2, 64\]"):
        fras.RetractionEnv(overrides={"awareness.grid": 1})
    with pytest.raises(ValueError, match=r"^overrides: no.such: unknown key"):
        fras.RetractionEnv(overrides={"no.such": 1})
    with pytest.raises(ValueError, match=r"^step_cost: expected a number >= 0"):
        fras.RetractionEnv(step_cost=-1)
    with pytest.raises(ValueError, match=r"young_modulus_kpa: expected a number in \[0.1, 5000\]"):
        fras.RetractionEnv(overrides={"tissue.young_modulus_kpa": 1e-6})
    env = fras.RetractionEnv(overrides=SMALL)
    with pytest.raises(ValueError, match=r"^options\[\"scenario\"\]: expected one of"):
        env.reset(options={"scenario": "bogus"})
    for error in (ValueError, fras.FrasError):
        with pytest.raises(error) as caught:
            fras.run_episode(scenario="bogus")
        assert "--" not in str(caught.value)


def test_the_shipped_profiles_by_name():
    paper = fras.RetractionEnv(config="paper")
    robust = fras.RetractionEnv(config="robust")
    assert "material: corotated" in paper.config_yaml
    assert robust.config_yaml == fras.RetractionEnv().config_yaml
    with pytest.raises(ValueError, match=r"^config 'bogus': expected a shipped profile \(paper, predictive, robust\)"):
        fras.RetractionEnv(config="bogus")
