"""fras: autonomous robotic tissue retraction from Python.

The C++ library does the work (the FRAS loop of the paper's Fig. 2: ASP task reasoning with
clingo, situation awareness, motion control of two simulated dVRK PSMs, an FE tissue
simulation); this package exposes it:

- ``run_episode(...)`` and ``campaign(...)``: whole runs, returning the dicts that
  ``fras run --json`` and ``fras campaign --json`` print.
- ``RetractionEnv``: a Gymnasium-style environment whose actions are the reasoner's high-level
  actions, so a Python policy can be compared with the FRAS reasoner (``env.plan()``); its
  spaces are ``fras.spaces`` objects (Gymnasium's Box/Discrete/Dict, without depending on it).
- ``FrasError`` and its subclasses ``InputError`` (also a ``ValueError``), ``SimulationError``
  and ``NotAvailableError`` (also ``RuntimeError``s), each with fras's own message.

Units are in the names: ``_mm`` millimetres (tissue frame: x-y centred on the tissue, z up from
its bottom face), ``_N`` newtons, ``_deg`` degrees, ``_s`` seconds.
"""

from typing import Any, Literal, Optional, Tuple

import numpy as _np
import numpy.typing as _npt

from . import _fras, spaces  # noqa: F401  (re-exported; _fras for the type names of _fras.pyi)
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
    "spaces",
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

    status: str
    reason: str
    explanation: list[str]
    optimal: bool
    objective: list[int]
    horizon: int
    plan_ms: float
    trigger: str

    def __init__(self, fields: dict[str, Any]) -> None:
        super().__init__(fields.pop("actions"))
        self.__dict__.update(fields)

    def __repr__(self) -> str:
        return f"Plan(status={self.status!r}, actions={list.__repr__(self)})"


class RetractionEnv(_RetractionEnv):
    """Tissue retraction as a Gymnasium-style environment (Gymnasium's reset/step API; Gymnasium
    itself is not required: ``observation_space`` and ``action_space`` are ``fras.spaces``
    objects with Gymnasium's attributes, ``shape``, ``dtype``, ``low``/``high``, ``n``,
    ``contains()``, ``sample()``).

    ``env = RetractionEnv(config=None, overrides=None, scenario="standard", reward=None,
    force_penalty=0.5, step_cost=0.01, max_steps=100, max_episode_s=600.0)``

    - ``config``: None = the built-in defaults (the robust profile, no file needed); "paper" or
      "robust" = the shipped profile; anything else is a path to a YAML file.
    - ``overrides``: {"dotted.key": value} or ["key=value", ...], as ``fras --set``.
    - ``scenario``: "standard", "ignore_aps" or "nolimit" (§IV-A).
    - ``reward``: None for the default below, or a callable
      ``reward(obs_before, action, obs, info) -> float``.
    - ``force_penalty``, ``step_cost``: the default reward's terms (below).
    - ``max_steps``, ``max_episode_s``: the limits that truncate an episode (actions; simulated s).

    **Actions** are the task reasoner's high-level actions, each run to completion by fras's
    motion control with the force limit (Alg. 1) and situation awareness active as in
    ``fras run``. ``action_space`` is ``Discrete(len(env.actions))``; ``env.actions`` is the fixed
    list of every action atom of the grid, per arm (psm1, then psm2): reach, grasp, pull and move
    of each block ``b(i,j)`` (index ``(i-1)*N + (j-1)``), then release, so that
    ``mask.reshape(2, -1)[arm, :4*N*N].reshape(4, N, N)`` lines up with the grid fluents below.
    ``step`` takes an index into ``env.actions``, the atom (``"reach(psm2,b(2,3))"``) or a dict
    ``{"kind", "arm", "block": (i, j)}`` (release names no block; i along x, j along y, 1..N).

    ``legal_actions()`` (atoms) and ``action_mask()`` (bool array over ``env.actions``) are the
    actions executable now: the knowledge base's pre-conditions and executability constraints
    (asp/actions.lp, asp/recovery.lp) on situation awareness's context, as the reasoner's first
    plan step may take them. A reach goes to an admissible block (reachable by that arm, not close
    to an AP unless the scenario ignores APs for the first grasp, never a failed block) while no
    arm holds tissue; grasp closes the jaw at the block the tool is at; pull lifts a grasp the force
    limit has not stopped; move carries a stopped grasp away from the APs over the ROI (recovery
    B); release opens a stopped grasp near the APs (recovery C) or a jaw closed on nothing. Any
    other action raises ``ValueError`` (``fras.InputError``) before anything moves, the arm's
    kinematics checked first (``"psm1 cannot reach block (1,1): ..."``), then executability (the
    message names the context's facts and the legal actions). An executable action that fails
    (the force limit stops the pull, the grasp captures nothing, its expected effect does not
    hold) is not an error: it ends early and ``info["failure"]`` says why.

    **Observations** (``observation_space``, a Dict; units in the names; blocks as (i, j), (0, 0)
    for none; grid fluents as N x N int8 arrays indexed ``[i-1, j-1]``):
    ``tissue_points_mm`` (P x 3, the top-surface FE nodes now), ``tool_tips_mm`` (2 x 3: psm1,
    psm2), ``jaw_deg`` (2), ``tool_force_N`` (2: |sum of reactions| over each tool's grasped
    nodes), ``visibility`` (float 0..1: |P_v|/|P_close| of Alg. 2); the task: ``roi_mm`` (3: p_ROI
    on the support), ``roi_block`` (2: the block above it), ``ap_centers_mm`` (K x 3) and
    ``ap_radius_mm`` (K) of the K attachment discs; each arm's fluents: ``grasp_block`` (2 x 2:
    in_hand), ``at_block`` (2 x 2), ``closed_gripper``, ``max_height`` (the force limit stopped
    it), ``moved`` (its lateral move done) (2 each, 0/1); the grid's: ``fixed`` (close to an AP),
    ``reachable`` (2 x N x N: by psm1, psm2), ``failed`` (a grasp there failed), ``above_roi``.

    **info**: ``context`` (situation awareness's context as a dict), ``context_lp`` (the same as
    ASP facts, the reasoner's input), ``t_s`` (simulated s), ``ticks``, ``success``,
    ``end_reason`` (None while the episode runs), ``failure`` (None unless the step failed
    without success); after a step also ``action``, ``outcome`` (how the action ended in words,
    e.g. "force limit: 0.505 N >= ε ..." for a pull that exposed the ROI as ε stopped it: a
    success), ``step_ticks``, ``step_max_force_N`` (the acting arm's largest force the limit
    compares with ε), ``caused_force_limit``, ``force_limit_N`` (ε; 0 = no limit).

    **Reward** (default): ``visibility gain - force_penalty * caused_force_limit - step_cost``:
    the step's change of the ROI visibility (0..1), minus ``force_penalty`` (0.5) when the acting
    arm's force reached ε while rising during this step (force it caused; force held by another arm
    or from before costs nothing), minus ``step_cost`` (0.01) per action.

    **Ends**: ``terminated`` when the episode reaches a terminal state: the ROI exposed
    (``info["success"]``), a safe stop of the safety monitor (a hazard, a failed FE solve, a tick
    with no equilibrium within the solver's budget), or no executable action left.
    ``truncated`` when a limit cuts it short: ``max_episode_s`` simulated seconds or
    ``max_steps`` steps. ``info["end_reason"]`` says which, in the words of ``fras run``. After
    the end, ``step``, ``legal_actions`` and ``plan`` raise ``FrasError`` until ``reset``.

    **Seeding**: ``reset(seed=s)`` builds the random environment of seed s (AP placement, ROI),
    the same as ``fras run --seed s``; ``reset()`` without a seed takes the config's seed first,
    then the previous seed + 1. The same seed and actions give the same observations.

    ``plan()`` returns the FRAS reasoner's ``Plan`` for the current context, so
    ``for a in env.plan(): env.step(a)`` runs the paper's loop from Python (re-plan when
    ``info["failure"]`` is set). ``result()`` ends the episode and returns its dict as
    ``run_episode`` does. The GIL is released while fras computes (reset, step, plan), so other
    Python threads run meanwhile; the environment itself is not thread-safe: a call from a second
    thread while one runs raises ``FrasError``. numpy numbers are accepted wherever a number is
    (overrides, seeds, blocks, action indices).
    """

    metadata: dict[str, list[str]] = {"render_modes": []}
    render_mode: Optional[str] = None

    def __init__(self, config: "_fras.ConfigPath" = None, overrides: "_fras.Overrides" = None,
                 scenario: str = "standard", reward: "Optional[_fras.Reward]" = None, force_penalty: float = 0.5,
                 step_cost: float = 0.01, max_steps: int = 100, max_episode_s: float = 600.0) -> None:
        super().__init__(config=config, overrides=overrides, scenario=scenario, reward=reward,
                         force_penalty=force_penalty, step_cost=step_cost, max_steps=max_steps,
                         max_episode_s=max_episode_s)
        n = self.grid
        self.actions: list[str] = []
        for arm in ("psm1", "psm2"):
            for kind in ("reach", "grasp", "pull", "move"):
                self.actions += [f"{kind}({arm},b({i},{j}))" for i in range(1, n + 1) for j in range(1, n + 1)]
            self.actions.append(f"release({arm})")
        self._index = {atom: k for k, atom in enumerate(self.actions)}
        self.action_space = spaces.Discrete(len(self.actions))
        self.observation_space = spaces.observation_space(n, self.tissue_point_count, self.attachment_count)

    def step(self, action: "_fras.Action") -> "Tuple[_fras.Observation, float, bool, bool, _fras.Info]":
        """step(action) -> (obs, reward, terminated, truncated, info): runs one high-level action to
        completion (simulated time advances by info["step_ticks"] control ticks of motion.tick_s).
        ``action``: an index into ``env.actions``, an atom or a dict. Raises ValueError (InputError)
        for an action that cannot be executed now, before anything moves."""
        if isinstance(action, (int, _np.integer)) and not isinstance(action, bool):
            if not 0 <= int(action) < len(self.actions):
                raise InputError(f"action: expected an index in [0, {len(self.actions)}), got {action!r}")
            action = self.actions[int(action)]
        return super().step(action)

    def action_mask(self) -> "_npt.NDArray[_np.bool_]":
        """A bool array over ``env.actions``: True where the action is executable now."""
        mask = _np.zeros(len(self.actions), dtype=bool)
        for atom in self.legal_actions():
            mask[self._index[atom]] = True
        return mask

    def action_index(self, action: "str | dict[str, Any]") -> int:
        """The index in ``env.actions`` of an atom or an action dict."""
        atom = action if isinstance(action, str) else _atom(parse_action_dict(action))
        try:
            return self._index[atom.replace(" ", "").rstrip(".")]
        except KeyError:
            raise InputError(f"action: {atom!r} is not in env.actions (the {self.grid}x{self.grid} grid)") from None

    def plan(self) -> Plan:
        """The FRAS reasoner's plan for the current context (see ``Plan``)."""
        return Plan(self._plan())

    def render(self) -> None:
        """No rendering (``render_mode`` is None); write VTU files with ``fras run --vtk`` instead."""
        return None

    @property
    def unwrapped(self) -> "RetractionEnv":
        return self

    def __enter__(self) -> "RetractionEnv":
        return self

    def __exit__(self, *exc: object) -> Literal[False]:
        self.close()
        return False


def parse_action_dict(action: Any) -> "_fras.ActionDict":
    """An action dict as step takes it, checked as step checks it (kind, arm, block)."""
    if not isinstance(action, dict):
        raise InputError(f"action: expected a dict, an atom or an index, got {action!r}")
    block = action.get("block")
    text = f"{action.get('kind')}({action.get('arm')}" + (f",b({block[0]},{block[1]}))" if block is not None else ")")
    return parse_action(text)


def _atom(action: "dict[str, Any]") -> str:
    block = action["block"]
    return f"{action['kind']}({action['arm']}" + (f",b({block[0]},{block[1]}))" if block is not None else ")")
