"""fras.run_episode and fras.campaign: the CLI's --json dicts, the GIL, error mapping."""

import json
import os
import subprocess
import threading

import pytest

import fras
from conftest import SMALL, SMALL_SET

# Timings differ from run to run; everything else is a function of (config, scenario, seed).
TIMINGS = {"wall_s", "plan_ms", "sim_ms_per_tick", "safety_ms_per_tick", "plan_ms_mean", "sim_ms_per_tick_mean"}


def without_timings(d):
    return {k: v for k, v in d.items() if k not in TIMINGS}


def cli_json(cli, *args):
    # From the source tree, where the CLI's default config configs/robust.yaml lies.
    out = subprocess.run([cli, *args, "--json", *SMALL_SET], capture_output=True, text=True, check=False,
                         cwd=os.environ.get("FRAS_SOURCE_DIR"))
    assert out.returncode in (0, 3), out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_run_episode_equals_cli_run(cli):
    expected = cli_json(cli, "run", "--scenario", "ignore_aps", "--seed", "7", "--quiet")
    got = fras.run_episode(scenario="ignore_aps", seed=7, overrides=SMALL)
    assert set(got) == set(expected)
    assert without_timings(got) == without_timings(expected)
    assert len(got["plan_ms"]) == len(expected["plan_ms"])


def test_campaign_equals_cli_campaign(cli):
    expected = cli_json(cli, "campaign", "--scenario", "standard", "--episodes", "2", "--seed0", "11", "--jobs", "2")
    got = fras.campaign(scenario="standard", episodes=2, seed0=11, jobs=2, overrides=SMALL)
    assert [without_timings(s) for s in got["scenarios"]] == [without_timings(s) for s in expected["scenarios"]]


def test_campaign_with_episodes_gives_each_run_episode_result():
    got = fras.campaign(scenario="standard", episodes=1, seed0=7, jobs=1, overrides=SMALL, with_episodes=True)
    (scenario,) = got["scenarios"]
    (episode,) = scenario["episodes"]
    alone = fras.run_episode(scenario="standard", seed=7, overrides=SMALL, force_curve=True)
    assert without_timings(episode) == without_timings(alone)
    assert all(len(point) == 2 for point in episode["force_curve"])


def test_overrides_as_set_strings_equal_the_dict():
    a = fras.run_episode(seed=3, overrides=[f"{k}={v}" for k, v in SMALL.items()])
    b = fras.run_episode(seed=3, overrides=SMALL)
    assert without_timings(a) == without_timings(b)


def test_gil_is_released_while_an_episode_runs():
    started = threading.Event()
    worker = threading.Thread(target=lambda: (started.set(), fras.run_episode(seed=3, overrides=SMALL)))
    worker.start()
    started.wait()
    # With the GIL held through the C++ call this thread could not run until it returned.
    iterations = 0
    while worker.is_alive():
        iterations += 1
    worker.join()
    assert iterations > 1000


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"overrides": {"awareness.grid": 1}}, "awareness.grid: expected an integer in [2, 64], got 1"),
        ({"overrides": {"no.such_key": 1}}, "no.such_key"),
        ({"overrides": {"awareness.grid": object()}}, "awareness.grid: expected a bool, number, string or list"),
        ({"scenario": "nope"}, "expected one of standard, ignore_aps, nolimit, got 'nope'"),
        ({"seed": -1}, "seed: expected an integer in [0, 2^64), got -1"),
        ({"seed": 2**64}, "seed: expected an integer in [0, 2^64)"),
        ({"config": "/nonexistent/fras.yaml"}, "/nonexistent/fras.yaml"),
    ],
)
def test_bad_input_is_a_value_error_with_fras_message(kwargs, message):
    with pytest.raises(ValueError) as error:
        fras.run_episode(**kwargs)
    assert isinstance(error.value, fras.InputError)
    assert isinstance(error.value, fras.FrasError)
    assert message in str(error.value)


def test_campaign_bad_counts_name_the_argument():
    with pytest.raises(fras.InputError, match="^episodes: expected an integer >= 1, got 0"):
        fras.campaign(episodes=0)
    with pytest.raises(fras.InputError, match="^jobs: expected an integer >= 0, got -1"):
        fras.campaign(episodes=1, jobs=-1)
    with pytest.raises(fras.InputError, match="^scenario: expected one of"):
        fras.campaign(scenario="bogus", episodes=1)


def test_exception_hierarchy():
    assert issubclass(fras.InputError, ValueError)
    assert issubclass(fras.SimulationError, RuntimeError) and issubclass(fras.SimulationError, fras.FrasError)
    assert issubclass(fras.NotAvailableError, RuntimeError)
    assert fras.InputError.__module__ == "fras"
