"""fras over ROS 1 with real ROS pieces: each test module starts its own roscore on a free port
(its own ROS_MASTER_URI and ROS_HOME under a temp dir) and stops it; `fras psm` nodes stand in
for a dVRK 2.x console. Runs on Debian's python3 (python3-genmsg, python3-genpy, python3-rostopic).
"""

import hashlib
import json
import os
import pathlib
import re
import subprocess
import sys
import time

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from private_master import free_port, stop, wait_for_master  # noqa: E402

FRAS = os.environ["FRAS_CLI"]
SOURCE = pathlib.Path(os.environ["FRAS_SOURCE_DIR"])
BINARY = pathlib.Path(os.environ["FRAS_BINARY_DIR"])
MSG_DIR = SOURCE / "src" / "ros" / "crtk_msgs" / "msg"
STD_MSGS = pathlib.Path("/usr/share/std_msgs/msg")


def generate_python_msgs(out):
    """crtk_msgs as a Python package (genpy), so that rostopic can speak it."""
    pkg = out / "crtk_msgs"
    (pkg / "msg").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    for name in ("OperatingState", "StringStamped"):
        subprocess.run([sys.executable, "/usr/lib/genpy/genmsg_py.py", str(MSG_DIR / f"{name}.msg"), "-p",
                        "crtk_msgs", "-o", str(pkg / "msg"), "-I", f"crtk_msgs:{MSG_DIR}", "-I",
                        f"std_msgs:{STD_MSGS}"], check=True)
    subprocess.run([sys.executable, "/usr/lib/genpy/genmsg_py.py", "--initpy", "-p", "crtk_msgs", "-o",
                    str(pkg / "msg")], check=True)


@pytest.fixture(scope="module")
def ros(tmp_path_factory):
    """A roscore of this module's own and the environment that reaches it."""
    home = tmp_path_factory.mktemp("ros_home")
    python = tmp_path_factory.mktemp("ros_python")
    generate_python_msgs(python)
    port = free_port()
    env = dict(os.environ, ROS_HOME=str(home), ROS_LOG_DIR=str(home / "log"),
               ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1",
               PYTHONPATH=str(python) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    core = subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        wait_for_master(env["ROS_MASTER_URI"])
        yield env
    finally:
        stop(core)


def start_psm(env, namespace):
    return subprocess.Popen([FRAS, "psm", "--namespace", namespace], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, start_new_session=True)


@pytest.fixture
def two_psms(ros):
    nodes = [start_psm(ros, "/PSM1"), start_psm(ros, "/PSM2")]
    yield ros
    for node in nodes:
        stop(node)


def fras(env, *args, timeout=300):
    return subprocess.run([FRAS, *args], env=env, cwd=SOURCE, capture_output=True, text=True, timeout=timeout)


def plan_lines(trace):
    """The plans' actions as the trace words them."""
    return [line.strip() for line in trace.splitlines() if re.match(r"^\s+\d+\. ", line)]


# ---- the episode over ROS is the in-process episode --------------------------------------------

@pytest.mark.parametrize("scenario,seed", [("standard", 3), ("standard", 8), ("ignore_aps", 5),
                                           ("ignore_aps", 35), ("nolimit", 2)])
def test_episode_over_ros_matches_in_process(two_psms, scenario, seed):
    args = ("run", "--scenario", scenario, "--seed", str(seed), "--quiet", "--json")
    local = fras(two_psms, *args)
    # A loaded box can starve the nodes for longer than robot.stale_s (0.1 s): staleness has its
    # own test below; this one is about the episode.
    remote = fras(two_psms, *args, "--robot", "ros", "--set", "robot.stale_s=1")
    a, b = json.loads(local.stdout.splitlines()[-1]), json.loads(remote.stdout.splitlines()[-1])
    assert b["end_reason"] == a["end_reason"]
    assert remote.returncode == local.returncode, remote.stderr
    assert plan_lines(remote.stdout) == plan_lines(local.stdout)
    assert [r["kind"] for r in b["replans"]] == [r["kind"] for r in a["replans"]]
    assert len(b["plan_ms"]) == len(a["plan_ms"])
    assert abs(b["visibility"] - a["visibility"]) <= 0.01
    assert b["safety_violations"] == 0 and not b["safe_stop"]
    # Wall-clock pacing: the episode over ROS takes at least its simulated time.
    assert b["wall_s"] >= b["episode_s"]


# ---- ROS's own command-line client drives fras psm ---------------------------------------------

def rostopic(env, *args, timeout=20):
    return subprocess.run(["rostopic", *args], env=env, capture_output=True, text=True, timeout=timeout,
                          check=True).stdout


def echo_once(env, topic):
    return rostopic(env, "echo", "-n", "1", topic)


def position_of(echo):
    """The position block of a PoseStamped as rostopic echo prints it."""
    return echo.split("position:")[1].split("orientation:")[0]


def wait_echo(env, topic, pattern, timeout_s=10.0):
    deadline = time.monotonic() + timeout_s
    while True:
        text = echo_once(env, topic)
        if re.search(pattern, text) or time.monotonic() > deadline:
            return text


def test_rostopic_enables_homes_and_servos_fras_psm(ros):
    node = start_psm(ros, "/PSMX")
    try:
        assert "DISABLED" in wait_echo(ros, "/PSMX/operating_state", r"state: \"DISABLED\"")
        rostopic(ros, "pub", "-1", "/PSMX/state_command", "crtk_msgs/StringStamped", "{string: enable}")
        assert 'state: "ENABLED"' in wait_echo(ros, "/PSMX/operating_state", r'state: "ENABLED"')
        rostopic(ros, "pub", "-1", "/PSMX/state_command", "crtk_msgs/StringStamped", "{string: home}")
        assert "is_homed: True" in wait_echo(ros, "/PSMX/operating_state", r"is_homed: True")
        # A servo_cp goal 90 mm below the RCM, tool down (180° about (1, 1, 0)/√2), in metres.
        goal = ("{pose: {position: {x: 0.01, y: -0.005, z: -0.09}, "
                "orientation: {x: 0.7071067811865476, y: 0.7071067811865476, z: 0.0, w: 0.0}}}")
        rostopic(ros, "pub", "-1", "/PSMX/servo_cp", "geometry_msgs/PoseStamped", goal)
        text = wait_echo(ros, "/PSMX/measured_cp", r"z: -0\.0899999")
        position = re.search(r"position:\s+x: (\S+)\s+y: (\S+)\s+z: (\S+)", text)
        assert position, text
        assert [float(v) for v in position.groups()] == pytest.approx([0.01, -0.005, -0.09], abs=1e-9)
        # An unreachable goal (1 m away) is refused on `error` and moves nothing.
        errors = subprocess.Popen(["rostopic", "echo", "-n", "1", "/PSMX/error"], env=ros, stdout=subprocess.PIPE,
                                  text=True, start_new_session=True)
        time.sleep(1.5)
        rostopic(ros, "pub", "-1", "/PSMX/servo_cp", "geometry_msgs/PoseStamped",
                 "{pose: {position: {x: 1.0, y: 0.0, z: -0.09}, orientation: {x: 0.7071067811865476, "
                 "y: 0.7071067811865476, z: 0.0, w: 0.0}}}")
        out, _ = errors.communicate(timeout=20)
        assert "servo_cp" in out or "cannot reach" in out, out
        after = echo_once(ros, "/PSMX/measured_cp")
        assert [float(v) for v in re.search(r"position:\s+x: (\S+)\s+y: (\S+)\s+z: (\S+)", after).groups()] == \
            pytest.approx([0.01, -0.005, -0.09], abs=1e-9)
    finally:
        stop(node)


# ---- the messages' MD5 sums ---------------------------------------------------------------------

def genmsg_md5(name):
    import genmsg
    import genmsg.msg_loader
    context = genmsg.MsgContext.create_default()
    search = {"crtk_msgs": [str(MSG_DIR)], "std_msgs": [str(STD_MSGS)]}
    spec = genmsg.msg_loader.load_msg_by_type(context, f"crtk_msgs/{name}", search)
    genmsg.msg_loader.load_depends(context, spec, search)
    return genmsg.compute_md5(context, spec)


def generated_header_md5(name):
    header = (BINARY / "generated" / "ros" / "crtk_msgs" / f"{name}.h").read_text()
    return re.search(r'struct MD5Sum< ::crtk_msgs::\w+_<ContainerAllocator> >\s*\{\s*static const char\* value\(\)\s*'
                     r'\{\s*return "([0-9a-f]{32})"', header).group(1)


def std_header_md5():
    text = pathlib.Path("/usr/include/std_msgs/Header.h").read_text()
    return re.search(r'return "([0-9a-f]{32})";', text).group(1)


@pytest.mark.parametrize("name,fields", [
    ("OperatingState", ["string state", "bool is_homed", "bool is_busy"]),
    ("StringStamped", ["string string"]),
])
def test_generated_md5_is_genmsgs_for_crtk_msgs_1_3(name, fields):
    md5 = generated_header_md5(name)
    assert md5 == genmsg_md5(name)
    # ROS 1's rule by hand (genmsg.gentools): the definition without comments, each embedded type
    # replaced by its own MD5 sum; crtk_msgs 1.3's fields in their order after the header.
    text = "\n".join([f"{std_header_md5()} header", *fields])
    assert md5 == hashlib.md5(text.encode()).hexdigest()


# ---- faults and bad input -------------------------------------------------------------------------

def test_no_master_is_one_error_line_naming_the_uri_exit_2():
    uri = f"http://127.0.0.1:{free_port()}"
    env = dict(os.environ, ROS_MASTER_URI=uri)
    start = time.monotonic()
    result = fras(env, "run", "--robot", "ros", "--quiet")
    assert time.monotonic() - start < 5.0
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1 and uri in result.stderr, result.stderr


def test_absent_arm_is_one_error_naming_it_and_nothing_moves(ros):
    node = start_psm(ros, "/PSM1")
    try:
        result = fras(ros, "run", "--robot", "ros", "--quiet", "--set", "robot.ready_timeout_s=2")
        assert result.returncode == 2
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and "psm2 (/PSM2)" in lines[0] and "no operating_state" in lines[0], result.stderr
        # PSM1 was neither enabled nor moved.
        assert 'state: "DISABLED"' in echo_once(ros, "/PSM1/operating_state")
    finally:
        stop(node)


def test_arm_lost_mid_episode_is_a_safe_stop_with_a_complete_record(ros, tmp_path):
    nodes = [start_psm(ros, "/PSM1"), start_psm(ros, "/PSM2")]
    record = tmp_path / "run.jsonl"
    try:
        run = subprocess.Popen([FRAS, "run", "--robot", "ros", "--seed", "3", "--quiet", "--json", "--record",
                                str(record)], env=ros, cwd=SOURCE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True)
        time.sleep(4.0)
        stop(nodes[1])  # PSM2's console goes away during the episode
        out, err = run.communicate(timeout=60)
        result = json.loads(out.splitlines()[-1])
        assert run.returncode == 3, err
        assert result["safe_stop"] and result["safety_hazard"] == "link_stale", result["end_reason"]
        assert "psm2" in result["end_reason"]
        lines = record.read_text().splitlines()
        assert json.loads(lines[-1])["type"] == "end"
    finally:
        for node in nodes:
            stop(node)


def test_arm_disabled_mid_episode_is_a_safe_stop_naming_its_state(two_psms):
    run = subprocess.Popen([FRAS, "run", "--robot", "ros", "--seed", "3", "--quiet", "--json"], env=two_psms,
                           cwd=SOURCE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(4.0)
    rostopic(two_psms, "pub", "-1", "/PSM1/state_command", "crtk_msgs/StringStamped", "{string: disable}")
    out, err = run.communicate(timeout=60)
    result = json.loads(out.splitlines()[-1])
    assert run.returncode == 3, err
    assert result["safety_hazard"] == "arm_state" and "DISABLED" in result["end_reason"], result["end_reason"]


# ---- malformed messages from the robot ----------------------------------------------------------

@pytest.mark.parametrize("topic,kind,message,why", [
    ("/PSM1/measured_cp", "geometry_msgs/PoseStamped",
     "{pose: {position: {x: .nan, y: 0.0, z: 0.05}, orientation: {w: 1.0}}}", "NaN"),
    ("/PSM2/measured_cp", "geometry_msgs/PoseStamped",
     "{pose: {position: {x: 0.0, y: 0.0, z: 0.05}, orientation: {x: 0.0, y: 0.0, z: 0.0, w: 0.0}}}",
     "quaternion has norm 0"),
    ("/PSM1/measured_js", "sensor_msgs/JointState", "{name: [a, b], position: [0.1, 0.2]}",
     "with 2 positions (expected 6)"),
    ("/PSM2/jaw/measured_js", "sensor_msgs/JointState", "{position: [0.1, 0.2, 0.3]}",
     "with 3 positions (expected 1)"),
])
def test_malformed_message_from_an_arm_is_a_safe_stop_never_a_crash(two_psms, tmp_path, topic, kind, message,
                                                                    why):
    """A message with NaN, a zero-norm quaternion or a joint vector of the wrong length, published by
    ROS's own client onto an arm's topic in the middle of an episode: the safety monitor stops safely,
    names the topic, the arms are told to hold and the record is complete."""
    record = tmp_path / "run.jsonl"
    # robot.stale_s=1, as in the equivalence test: a loaded box must not stop the episode on a
    # starved node before the malformed message is in
    run = subprocess.Popen([FRAS, "run", "--robot", "ros", "--seed", "3", "--quiet", "--json", "--record",
                            str(record), "--set", "robot.stale_s=1"], env=two_psms, cwd=SOURCE,
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        time.sleep(4.0)
        rostopic(two_psms, "pub", "-1", topic, kind, message)
        out, err = run.communicate(timeout=60)
    finally:
        if run.poll() is None:
            run.kill()
            run.wait()
    assert run.returncode == 3, err
    result = json.loads(out.splitlines()[-1])
    assert result["safe_stop"] and result["safety_hazard"] == "non_finite", result["end_reason"]
    assert topic in result["end_reason"] and why in result["end_reason"], result["end_reason"]
    assert result["safety_violations"] == 0
    lines = record.read_text().splitlines()
    assert json.loads(lines[-1])["type"] == "end"
    # the arms were told to hold: both are still enabled and stay where they stopped
    for namespace in ("/PSM1", "/PSM2"):
        assert 'state: "ENABLED"' in echo_once(two_psms, f"{namespace}/operating_state")
        first = position_of(echo_once(two_psms, f"{namespace}/measured_cp"))
        time.sleep(0.5)
        assert position_of(echo_once(two_psms, f"{namespace}/measured_cp")) == first


# ---- a small fault campaign over the link --------------------------------------------------------

@pytest.mark.parametrize("fault,expected", [
    ("faults.link_drop=0.5", None),  # many readings lost: the loop goes on, or stops safely
    # every reading 0.3 s late: measured longer than robot.stale_s ago when it arrives
    ("faults.link_delay_s=0.3", ("link_stale",)),
    ("faults.link_freeze=0.05", None),  # readings stop changing: tracking error, or nothing moved
])
def test_link_faults_end_without_safety_violations(two_psms, fault, expected):
    for seed in (1, 2):
        result = fras(two_psms, "run", "--robot", "ros", "--seed", str(seed), "--quiet", "--json", "--set", fault)
        episode = json.loads(result.stdout.splitlines()[-1])
        assert result.returncode in (0, 3), result.stderr
        assert episode["safety_violations"] == 0
        assert episode["visible"] or episode["safe_stop"], episode["end_reason"]
        if expected:
            assert episode["safety_hazard"] in expected, episode["end_reason"]
