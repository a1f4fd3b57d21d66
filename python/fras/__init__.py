"""fras: autonomous robotic tissue retraction from Python.

The C++ library does the work (the FRAS loop of the paper's Fig. 2: ASP task reasoning with
clingo, situation awareness, motion control of two simulated dVRK PSMs, an FE tissue
simulation); this package exposes it:

- ``run_episode(...)`` and ``campaign(...)``: whole runs, returning the dicts that
  ``fras run --json`` and ``fras campaign --json`` print.
- ``RetractionEnv``: a Gym-style environment whose actions are the reasoner's high-level
  actions, so a Python policy can be compared with the FRAS reasoner (``env.plan()``).
- ``FrasError`` and its subclasses ``InputError`` (also a ``ValueError``), ``SimulationError``
  and ``NotAvailableError`` (also ``RuntimeError``s), each with fras's own message.

Units are in the names: ``_mm`` millimetres (tissue frame: x-y centred on the tissue, z up from
its bottom face), ``_N`` newtons, ``_deg`` degrees, ``_s`` seconds.
"""

from ._fras import (  # noqa: F401  (re-exported)
    FrasError,
    InputError,
    NotAvailableError,
    SimulationError,
    __version__,
    _RetractionEnv,
    campaign,
    default_asp_dir,
    parse_action,
    run_episode,
)

__all__ = [
    "FrasError",
    "InputError",
    "NotAvailableError",
    "SimulationError",
    "Plan",
    "RetractionEnv",
    "campaign",
    "default_asp_dir",
    "parse_action",
    "run_episode",
]


class Plan(list):
    """The FRAS reasoner's plan: a list of action dicts ``{"kind", "arm", "block", "step",
    "reason"}`` in execution order, each accepted by ``RetractionEnv.step``.

    Attributes: ``status`` ("found", "goal_reached": the ROI is already visible and the plan is
    empty, "no_plan": see ``reason``), ``reason``, ``explanation`` (the context in words, then
    one line per action, as the trace prints them), ``optimal`` (proven optimal before the
    deadline), ``objective`` (clingo's cost vector), ``horizon`` (steps), ``plan_ms`` (planning
    time, ms), ``trigger`` (why it was asked for: "initial plan", the last action's failure, or
    "plan completed").
    """

    def __init__(self, fields):
        super().__init__(fields.pop("actions"))
        self.__dict__.update(fields)

    def __repr__(self):
        return f"Plan(status={self.status!r}, actions={list.__repr__(self)})"


class RetractionEnv(_RetractionEnv):
    """Tissue retraction as a Gym-style environment (Gymnasium's reset/step API by convention;
    Gymnasium itself is not required, and no ``observation_space``/``action_space`` objects are
    defined: the spaces are described here).

    ``env = RetractionEnv(config=None, overrides=None, scenario="standard", reward=None,
    force_penalty=0.5, max_steps=100, max_episode_s=600.0)``

    - ``config``: YAML path; None = the built-in defaults (equal to configs/robust.yaml).
    - ``overrides``: {"dotted.key": value} or ["key=value", ...], as ``fras --set``.
    - ``scenario``: "standard", "ignore_aps" or "nolimit" (§IV-A).
    - ``reward``: None for the default below, or a callable
      ``reward(obs_before, action, obs, info) -> float``.
    - ``force_penalty``: the default reward's penalty for reaching the force limit.
    - ``max_steps``, ``max_episode_s``: the episode limits (actions; simulated seconds).

    **Actions** are the task reasoner's high-level actions, each run to completion by fras's
    motion control with the force limit (Alg. 1) and situation awareness active as in
    ``fras run``: a dict ``{"kind": "reach"|"grasp"|"pull"|"move"|"release", "arm":
    "psm1"|"psm2", "block": (i, j)}`` (release takes no block; i along x, j along y, 1..grid) or
    the ASP atom as a string, e.g. ``"reach(psm2,b(2,3))"``. An action motion control cannot
    start raises ``InputError`` (a ``ValueError``) with fras's message: a block outside the
    grid, a reach the arm's kinematics refuse, a grasp with the gripper already closed, a
    malformed dict or atom. An action that starts but fails (the force limit stops the pull, the
    grasp captures nothing, its expected effect does not hold) is not an error: it ends early and
    ``info["failure"]`` says why, as the reason the FRAS loop would re-plan.

    **Observations** (``obs``, a dict of numpy float64 arrays): ``tissue_points_mm`` (n x 3: the
    top-surface FE nodes now), ``tool_tips_mm`` (2 x 3: psm1, psm2), ``jaw_deg`` (2: jaw opening),
    ``tool_force_N`` (2: |sum of reactions| over each tool's grasped nodes), ``visibility``
    (float, 0..1: |P_v|/|P_close| of Alg. 2).

    **info**: ``context`` (situation awareness's context as a dict: grid, visibility,
    visible_roi, roi_mm, ignore_aps, blocks [{block, point_mm, fixed, above_roi, reachable_by,
    unreachable_reason, failed}], arms {psm1, psm2: {closed_gripper, at, in_hand, max_height,
    moved, tip_mm}}), ``context_lp`` (the same as ASP facts, the reasoner's input), ``t_s``
    (simulated s), ``ticks``; after a step also ``action``, ``failure`` (str or None),
    ``step_ticks``, ``step_max_force_N`` (the largest force the limit compares with ε during
    the step), ``force_limit_N`` (ε; 0 = no limit) and, when the episode ended, ``end_reason``.

    **Reward** (default): ``visibility gain - force_penalty * [step_max_force_N >= ε]``: the
    step's change of the ROI visibility (0..1), minus ``force_penalty`` (default 0.5, half a
    whole exposure) when the force reached the limit ε during the step (never with ε = 0, the
    nolimit scenario). FRAS's own pull that exposes the ROI as ε stops it thus earns +0.5.

    **terminated**: the ROI is visible (visibility > δ, Alg. 2). **truncated**: a safe stop (the
    FE solve failed), more than ``max_episode_s`` simulated seconds, or ``max_steps`` steps.
    Stepping on after ``terminated``/``truncated`` continues the same episode (Gymnasium leaves it
    undefined), except after a safe stop or ``result()``, when ``step`` raises ``FrasError``.

    **Seeding**: ``reset(seed=s)`` builds the random environment of seed s (AP placement, ROI),
    the same as ``fras run --seed s``; ``reset()`` without a seed takes the config's seed first,
    then the previous seed + 1. The same seed and actions give the same observations.

    ``plan()`` returns the FRAS reasoner's ``Plan`` for the current context, so
    ``for a in env.plan(): env.step(a)`` runs the paper's loop from Python (re-plan when
    ``info["failure"]`` is set). ``result()`` ends the episode and returns its dict as
    ``run_episode`` does. The GIL is released while fras computes (reset, step, plan), so other
    Python threads run meanwhile; the environment itself is not thread-safe: a call from a second
    thread while one runs raises ``FrasError``. numpy numbers are accepted wherever a number is
    (overrides, seeds, blocks).
    """

    metadata = {"render_modes": []}
    render_mode = None

    def plan(self):
        """The FRAS reasoner's plan for the current context (see ``Plan``)."""
        return Plan(self._plan())

    def render(self):
        """No rendering (``render_mode`` is None); write VTU files with ``fras run --vtk`` instead."""
        return None

    @property
    def unwrapped(self):
        return self

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
