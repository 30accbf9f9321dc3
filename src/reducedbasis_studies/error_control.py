"""Error-controlled updates on systems no setting was chosen on (issue 15; notebook 09).

The held-out set (:data:`HELD_OUT`) was written down before the controller
was first run (commit a8f5331); the controller's settings are chosen on the
tuning set only, the paper's two studies (:data:`TUNING`): ``t_min`` was
fixed a priori, the trigger rule by ``python benchmarks/error_control.py
tune``. The basis growth: ``m_max = min(n, 2 m)`` fixed a priori; the
switch to ``m_max`` at the first update that comes soon after the last one
chosen on the tuning set over growing by one or two vectors at each such
update (a first version, one vector at a time, was also run on ``chain10``
while it was written; its numbers chose nothing), and "soon", ``t_grow``,
on the tuning set too (``reducedbasis.controlled``).

For each system, method, starting size m, requested output error (relative
to the peak of the unreduced output) and basis growth (``m_max = m``: the
size kept; ``m_max = min(n, 2 m)``), the controlled run
(:func:`reducedbasis.controlled.simulate_controlled`) against the fixed
schedules run by the same driver (same integration and bound, so equal
costs per step) at every T of ``periods`` and every size from m to
``m_max``. Per case: the achieved output error (against a DOP853 run at
rtol 1e-12), whether it meets the target, the flops, and the cheapest fixed
(T, size) that meets the target.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from reducedbasis.controlled import RULES, T_GROW_FACTOR, largest_output_factor, simulate_controlled
from reducedbasis.grid import TimeGrid
from reducedbasis.integrators import integrate_adaptive
from reducedbasis.model_files import rayleigh_damping
from reducedbasis.models.crane import Crane, CraneParameters
from reducedbasis.models.spring_mass import spring_mass_matrices, spring_mass_system
from reducedbasis.selector import BasisRankError
from reducedbasis.systems import SecondOrderSystem
from reducedbasis.windows import GrowingModeWarning

from .settings import Settings, check_relative_targets

__all__ = ["HELD_OUT", "TUNING", "ErrorControlSettings", "COLUMNS", "evaluate", "scores", "score_table",
           "statements"]


@dataclass(frozen=True)
class Case:
    """One system of the evaluation: its kind, its two starting basis sizes and snapshot spacing (s)."""

    kind: str  # "chain" or "crane"
    sizes: tuple[int, int]
    dt: float


def _chain(n, mass=1.0, spring=50.0, damping=None) -> SecondOrderSystem:
    mass_matrix, stiffness = spring_mass_matrices(n, mass, spring)
    plain = spring_mass_system(n, mass, spring)
    c = None if damping is None else rayleigh_damping(mass_matrix, stiffness, *damping)
    return SecondOrderSystem(mass_matrix, stiffness, u0=plain.u0, v0=plain.v0, damping=c)


#: The held-out set (fixed before the controller was first run): name -> (builder, case).
HELD_OUT = {
    "chain10": (lambda: _chain(10), Case("chain", (3, 5), 0.005)),
    "chain7_graded_masses": (lambda: _chain(7, mass=np.linspace(1.0, 3.0, 7)), Case("chain", (3, 5), 0.005)),
    "chain12_random_springs": (lambda: _chain(12, spring=np.random.default_rng(11).uniform(30.0, 70.0, 12)),
                               Case("chain", (3, 5), 0.005)),
    "chain7_damped": (lambda: _chain(7, damping=(0.2, 0.002)), Case("chain", (3, 5), 0.005)),
    "crane3": (lambda: Crane(CraneParameters.scaled(3)), Case("crane", (5, 7), 0.01)),
    "crane_amplitude_0.5": (lambda: Crane(replace(CraneParameters(), amplitudes=(0.05, -0.05))),
                            Case("crane", (5, 7), 0.01)),
    "crane_amplitude_1.5": (lambda: Crane(replace(CraneParameters(), amplitudes=(0.15, -0.15))),
                            Case("crane", (5, 7), 0.01)),
}

#: The tuning set: the paper's two studies (the only systems a setting may be chosen on).
TUNING = {
    "paper_chain": (lambda: spring_mass_system(), Case("chain", (3, 5), 0.005)),
    "paper_crane": (lambda: Crane(), Case("crane", (5, 7), 0.01)),
}

#: Columns of ``results/tables/error_control.csv`` (docs/outputs.md, "Error control").
COLUMNS = ["system", "kind", "rule", "method", "m", "m_max", "m_final", "target_rel", "target", "err_max", "met",
           "output_bound", "updates", "flops", "estimate_flops", "cheapest_fixed_T", "cheapest_fixed_m",
           "cheapest_fixed_flops", "flops_ratio", "cheapest_plain_flops", "flops_ratio_plain", "companion",
           "t_grow"]


@dataclass(frozen=True)
class ErrorControlSettings(Settings):
    """The evaluation of error-controlled updates (``error_control:``).

    Attributes
    ----------
    systems : tuple of str
        Names from :data:`HELD_OUT` (or :data:`TUNING`).
    methods : tuple of str
        Basis methods (restarted: snapshots, path derivatives).
    targets : tuple of float
        Requested output errors, relative to the peak of the unreduced output.
    periods : tuple of float
        Update intervals of the fixed schedules compared with (s).
    t_min : float
        Least interval between the controller's updates (s).
    rule : str
        The controller's trigger rule (``reducedbasis.controlled.RULES``).
    grow : bool
        Also run each case with a growing basis, ``m_max = min(n, 2 m)``.
    t_grow : float or None
        A grown case switches to ``m_max`` at the first update within this
        time of the last one (s), at least ``t_min``; ``None``: the
        controller's default, ``3 t_min`` (:attr:`effective_t_grow`).
    companion : bool
        Controlled and fixed runs carry the hierarchical bound (a companion
        run, :class:`reducedbasis.companion.CompanionTrack`).
    """

    systems: tuple[str, ...] = tuple(HELD_OUT)
    methods: tuple[str, ...] = ("snapshots", "path_derivatives")
    targets: tuple[float, ...] = (0.3, 0.1, 0.03, 0.01, 0.003)
    periods: tuple[float, ...] = (0.05, 0.1, 0.2, 0.4, 0.8, 2.0)
    t_min: float = 0.05
    rule: str = "extrapolate"
    grow: bool = True
    companion: bool = False
    t_grow: float | None = None

    def __post_init__(self) -> None:
        known = {**HELD_OUT, **TUNING}
        for name in self.systems:
            if name not in known:
                raise ValueError(f"error_control.systems: unknown system {name!r}; known: {sorted(known)}")
        for method in self.methods:
            if method not in ("snapshots", "path_derivatives"):
                raise ValueError(f"error_control.methods: {method!r} is not a restarted method "
                                 "(snapshots, path_derivatives)")
        check_relative_targets(self.targets, "error_control.targets")
        for value in (*self.periods, self.t_min):
            if not value > 0:
                raise ValueError(f"error_control.periods and t_min must be positive, got {value!r}")
        if self.t_grow is not None and (isinstance(self.t_grow, bool) or not isinstance(self.t_grow, (int, float))
                                        or not self.t_grow >= self.t_min):
            raise ValueError(f"error_control.t_grow must be a time of at least t_min = {self.t_min!r} s (or null), "
                             f"got {self.t_grow!r}")
        if self.rule not in RULES:
            raise ValueError(f"error_control.rule must be one of {RULES}, got {self.rule!r}")
        for key in ("grow", "companion"):
            if not isinstance(getattr(self, key), (bool, np.bool_)):
                raise ValueError(f"error_control.{key} must be true or false, got {getattr(self, key)!r}")

    @property
    def effective_t_grow(self) -> float:
        """The ``t_grow`` the controller uses (s), for the table: ``t_grow``, or its default ``T_GROW_FACTOR t_min``."""
        return float(self.t_grow) if self.t_grow is not None else round(T_GROW_FACTOR * self.t_min, 12)


def setup(name: str):
    """``(system, rows, case)``: the output is ``||Y u||`` for the rows ``Y`` (the chain's ``||u||``, the tip)."""
    build, case = {**HELD_OUT, **TUNING}[name]
    built = build()
    if case.kind == "crane":
        system = built.system()
        rows = built.tip_rows()
    else:
        system = built
        rows = np.eye(system.n)
    return system, rows, case


def _output(rows, u):
    return np.linalg.norm(rows @ u, axis=0)


def _quiet(run):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GrowingModeWarning)
        return run()


def evaluate(settings: ErrorControlSettings, grid: TimeGrid, progress=None) -> pd.DataFrame:
    """One row per (system, method, m, m_max, target), columns :data:`COLUMNS`."""
    rows_out = []
    for name in settings.systems:
        system, rows, case = setup(name)
        reference = integrate_adaptive(system, grid.times, rtol=1e-12, atol=1e-14)
        true_output = _output(rows, reference.u)
        peak = float(np.max(true_output))
        factor = largest_output_factor(system, rows, grid.times)  # output error per energy error
        energies = {relative: relative * peak / factor for relative in settings.targets}
        for method in settings.methods:
            fixed = {}  # (T, size) -> (err_max, flops, the bound's flops)

            def fixed_runs(size):
                for period in settings.periods:
                    if (period, size) in fixed:
                        continue
                    try:
                        run = _quiet(lambda: simulate_controlled(system, method, size, grid, period=period,
                                                                 dt=case.dt, companion=settings.companion))
                    except BasisRankError:
                        fixed[period, size] = (np.inf, np.nan, np.nan)
                        continue
                    fixed[period, size] = (float(np.max(np.abs(_output(rows, run.run.u) - true_output))),
                                           run.run.total_flops, run.estimate_flops)

            for m in case.sizes:
                for m_max in dict.fromkeys([m, min(system.n, 2 * m)] if settings.grow else [m]):
                    for size in range(m, m_max + 1):
                        fixed_runs(size)
                    for relative in settings.targets:
                        target = relative * peak
                        try:
                            controlled = _quiet(lambda: simulate_controlled(
                                system, method, m, grid, target=energies[relative], t_min=settings.t_min,
                                dt=case.dt, rule=settings.rule, m_max=None if m_max == m else m_max,
                                companion=settings.companion, t_grow=settings.t_grow))  # None: its default
                            error = float(np.max(np.abs(_output(rows, controlled.run.u) - true_output)))
                            run_flops, updates = controlled.run.total_flops, controlled.updates
                            estimate, final = controlled.estimate_flops, controlled.sizes[-1]
                            bound = float(np.max(controlled.bound) * target / energies[relative])
                        except BasisRankError:
                            error = run_flops = bound = estimate = np.nan
                            updates = final = -1
                        meeting = {key: f for key, (e, f, _) in fixed.items()
                                   if e <= target and m <= key[1] <= m_max}
                        plain = {key: f - fixed[key][2] for key, f in meeting.items()}
                        cheapest = min(meeting, key=meeting.get) if meeting else (np.nan, np.nan)
                        cheapest_plain = min(plain.values()) if plain else np.nan
                        rows_out.append({
                            "system": name, "kind": case.kind, "rule": settings.rule, "method": method, "m": m,
                            "m_max": m_max, "m_final": final, "target_rel": relative, "target": target,
                            "err_max": error, "met": bool(error <= target), "output_bound": bound,
                            "updates": updates, "flops": run_flops, "estimate_flops": estimate,
                            "cheapest_fixed_T": cheapest[0], "cheapest_fixed_m": cheapest[1],
                            "cheapest_fixed_flops": meeting[cheapest] if meeting else np.nan,
                            "flops_ratio": run_flops / meeting[cheapest] if meeting else np.nan,
                            "cheapest_plain_flops": cheapest_plain, "flops_ratio_plain": run_flops / cheapest_plain,
                            "companion": settings.companion, "t_grow": settings.effective_t_grow,
                        })
                if progress is not None:
                    progress(f"{name} {method} m = {m}: done")
    return pd.DataFrame(rows_out, columns=COLUMNS)


def scores(table: pd.DataFrame) -> dict:
    """The issue's scores of a table of cases.

    ``met``: the share of cases meeting the target; ``met_where_a_fixed_meets``:
    the same among the cases some fixed schedule (sizes m ... m_max) meets;
    ``within_1.2x``: of the met cases a fixed schedule also meets, the share
    within 1.2x the cheapest one's flops, and the median ratio; ``_plain``:
    the same against the fixed schedules' flops without the bound's work.
    """
    valid = table.dropna(subset=["err_max"])
    feasible = valid[valid.cheapest_fixed_T.notna()]
    compared = feasible[feasible.met]
    return {"cases": len(valid), "met": float(valid.met.mean()) if len(valid) else np.nan,
            "met_where_a_fixed_meets": float(feasible.met.mean()) if len(feasible) else np.nan,
            "within_1.2x": float((compared.flops_ratio <= 1.2).mean()) if len(compared) else np.nan,
            "median_flops_ratio": float(compared.flops_ratio.median()) if len(compared) else np.nan,
            "within_1.2x_plain": float((compared.flops_ratio_plain <= 1.2).mean()) if len(compared) else np.nan,
            "median_flops_ratio_plain": float(compared.flops_ratio_plain.median()) if len(compared) else np.nan}


def score_table(table: pd.DataFrame) -> pd.DataFrame:
    """:func:`scores` for all cases, by basis growth, and by growth and kind of system."""
    groups = [("all", "all", table)]
    for grown, part in table.groupby(table.m_max > table.m):
        label = "grown" if grown else "kept"
        groups.append((label, "all", part))
        for kind, sub in part.groupby("kind"):
            groups.append((label, kind, sub))
    return pd.DataFrame([{"basis": basis, "kind": kind, **scores(part)} for basis, kind, part in groups])


#: The issue's targets: shares of cases meeting the requested error, and within 1.2x the cheapest fixed schedule.
TARGET_MET, TARGET_WITHIN = 0.9, 0.75


def _share(value: float) -> str:
    return f"{100 * value:.0f} %" if np.isfinite(value) else "n/a"


def statements(cases: pd.DataFrame, scores: pd.DataFrame) -> list[str]:
    """What notebook 09 states, as Markdown list items, from the cases and their :func:`score_table`."""
    lines = []
    for _, row in scores.iterrows():
        lines.append(f"- {row.basis} basis, {row.kind} systems ({row.cases} cases): target met in "
                     f"{_share(row.met)} of all cases and in {_share(row.met_where_a_fixed_meets)} of those a fixed "
                     f"schedule meets; within 1.2× its flops in {_share(row['within_1.2x'])} "
                     f"(median ratio {row.median_flops_ratio:.2f}); against fixed schedules without the bound's "
                     f"work, within 1.2× in {_share(row['within_1.2x_plain'])} (median ratio "
                     f"{row.median_flops_ratio_plain:.2f}).")
    valid = cases.dropna(subset=["err_max"])
    met = valid[valid.met]
    if len(met):
        lines.append(f"- Where met, the achieved error is a median {np.median(met.target / met.err_max):.1f}× "
                     f"below the target; the largest bound is a median "
                     f"{np.median(met.output_bound / met.err_max):.1f}× the achieved error.")
    for basis in ("kept", "grown"):
        overall = scores[(scores.basis == basis) & (scores.kind == "all")]
        if len(overall):
            row = overall.iloc[0]
            lines.append(
                f"- {basis} basis against the issue's targets: target met in {_share(row.met)} (at least "
                f"{_share(TARGET_MET)}: {'met' if row.met >= TARGET_MET else 'not met'}); within 1.2× the "
                f"cheapest fixed schedule in {_share(row['within_1.2x'])} (at least {_share(TARGET_WITHIN)}: "
                f"{'met' if row['within_1.2x'] >= TARGET_WITHIN else 'not met'}).")
    if len(valid):
        lines.append(f"- The bound's own work is a median {100 * np.median(valid.estimate_flops / valid.flops):.0f} % "
                     "of the controlled runs' flops.")
    return lines
