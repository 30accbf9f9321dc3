"""Benchmark: error-controlled basis updates on systems no setting was chosen on (issue 15).

The held-out set below was written down before any run of the controller
(commit a8f5331). The controller's settings are chosen on the tuning set
only, the paper's two studies (``TUNING``), never on the held-out set:
``t_min = 0.05 s`` (ten grid steps) was fixed a priori; the trigger rule
(``RULE``) was chosen by ``python benchmarks/error_control.py tune``, which
runs the tuning set under every rule (README: the numbers).

For each system, method (snapshots, path derivatives), basis size and
requested output error (relative to the peak of the unreduced output:
0.3, 0.1, 0.03, 0.01, 0.003), the controlled run
(:func:`reducedbasis.controlled.simulate_controlled`, energy target
``energy_target`` over the grid's times) against the fixed schedules
T in {0.05, 0.1, 0.2, 0.4, 0.8, 2.0} s run by the same driver (same
integration, so equal costs per step). Per case: the achieved output
error ``err_max`` (against a DOP853 run at rtol 1e-12), whether it meets
the target, the flops, the cheapest fixed T that meets the target and its
flops. Writes ``results/benchmarks/error_control.csv`` and a figure of
achieved error against target.

Usage: python benchmarks/error_control.py [output.csv] [figure.png]
       python benchmarks/error_control.py tune [output.csv]
"""

from __future__ import annotations

import os
import sys
import warnings
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from reducedbasis.controlled import RULES, energy_target, simulate_controlled
from reducedbasis.grid import TimeGrid
from reducedbasis.integrators import integrate_adaptive
from reducedbasis.io import write_csv
from reducedbasis.model_files import rayleigh_damping
from reducedbasis.models.crane import Crane, CraneParameters
from reducedbasis.models.spring_mass import spring_mass_matrices, spring_mass_system
from reducedbasis.selector import BasisRankError
from reducedbasis.systems import SecondOrderSystem
from reducedbasis.windows import GrowingModeWarning

GRID = TimeGrid(0.005, 400)
T_MIN = 0.05
PERIODS = (0.05, 0.1, 0.2, 0.4, 0.8, 2.0)
TARGETS = (0.3, 0.1, 0.03, 0.01, 0.003)
METHODS = ("snapshots", "path_derivatives")
#: The trigger rule, chosen on the tuning set (``tune``).
RULE = "budget"


@dataclass(frozen=True)
class HeldOut:
    """One held-out system: how to build it, its output rows, snapshot spacing and basis sizes."""

    name: str
    kind: str  # "chain" or "crane"
    sizes: tuple[int, int]
    dt: float


def _chain(n, mass=1.0, spring=50.0, damping=None) -> SecondOrderSystem:
    mass_matrix, stiffness = spring_mass_matrices(n, mass, spring)
    plain = spring_mass_system(n, mass, spring)
    c = None if damping is None else rayleigh_damping(mass_matrix, stiffness, *damping)
    return SecondOrderSystem(mass_matrix, stiffness, u0=plain.u0, v0=plain.v0, damping=c)


#: The held-out set (fixed before the controller was first run).
HELD_OUT = {
    "chain10": (lambda: _chain(10), HeldOut("chain10", "chain", (3, 5), 0.005)),
    "chain7_graded_masses": (lambda: _chain(7, mass=np.linspace(1.0, 3.0, 7)),
                             HeldOut("chain7_graded_masses", "chain", (3, 5), 0.005)),
    "chain12_random_springs": (lambda: _chain(12, spring=np.random.default_rng(11).uniform(30.0, 70.0, 12)),
                               HeldOut("chain12_random_springs", "chain", (3, 5), 0.005)),
    "chain7_damped": (lambda: _chain(7, damping=(0.2, 0.002)), HeldOut("chain7_damped", "chain", (3, 5), 0.005)),
    "crane3": (lambda: Crane(CraneParameters.scaled(3)), HeldOut("crane3", "crane", (5, 7), 0.01)),
    "crane_amplitude_0.5": (lambda: Crane(replace(CraneParameters(), amplitudes=(0.05, -0.05))),
                            HeldOut("crane_amplitude_0.5", "crane", (5, 7), 0.01)),
    "crane_amplitude_1.5": (lambda: Crane(replace(CraneParameters(), amplitudes=(0.15, -0.15))),
                            HeldOut("crane_amplitude_1.5", "crane", (5, 7), 0.01)),
}


#: The tuning set: the paper's two studies (the only systems a setting may be chosen on).
TUNING = {
    "paper_chain": (lambda: spring_mass_system(), HeldOut("paper_chain", "chain", (3, 5), 0.005)),
    "paper_crane": (lambda: Crane(), HeldOut("paper_crane", "crane", (5, 7), 0.01)),
}


def _setup(name):
    """``(system, rows, output)`` of a case: the output is ``||Y u||`` for the rows ``Y``."""
    build, case = {**HELD_OUT, **TUNING}[name]
    built = build()
    if case.kind == "crane":
        system = built.system()
        rows = np.zeros((2, system.n))
        rows[0, -2] = rows[1, -1] = 1.0  # the tip node: Crane.tip_displacement
    else:
        system = built
        rows = np.eye(system.n)  # the chain's ||u||
    return system, rows, case


def _output(rows, u):
    return np.linalg.norm(rows @ u, axis=0)


def evaluate(names=None, rule: str = RULE) -> pd.DataFrame:
    """Every held-out case (or those ``names``); one row per (system, method, m, target)."""
    rows_out = []
    for name in names or HELD_OUT:
        system, rows, case = _setup(name)
        reference = integrate_adaptive(system, GRID.times, rtol=1e-12, atol=1e-14)
        true_output = _output(rows, reference.u)
        peak = float(np.max(true_output))
        for method in METHODS:
            for m in case.sizes:
                fixed = {}
                for period in PERIODS:
                    try:
                        with warnings.catch_warnings():
                            warnings.simplefilter("ignore", GrowingModeWarning)
                            run = simulate_controlled(system, method, m, GRID, period=period, dt=case.dt).run
                    except BasisRankError:
                        continue
                    fixed[period] = (float(np.max(np.abs(_output(rows, run.u) - true_output))), run.total_flops)
                for relative in TARGETS:
                    target = relative * peak
                    try:
                        with warnings.catch_warnings():
                            warnings.simplefilter("ignore", GrowingModeWarning)
                            energy = energy_target(system, rows, target, times=GRID.times)
                            controlled = simulate_controlled(system, method, m, GRID, target=energy,
                                                             t_min=T_MIN, dt=case.dt, rule=rule)
                        error = float(np.max(np.abs(_output(rows, controlled.run.u) - true_output)))
                        run_flops, updates = controlled.run.total_flops, controlled.updates
                        bound = float(controlled.bound[-1] * target / energy)  # (the output factor)
                    except BasisRankError:
                        error = run_flops = bound = np.nan
                        updates = -1
                    meeting = {p: f for p, (e, f) in fixed.items() if e <= target}
                    cheapest = min(meeting, key=meeting.get) if meeting else np.nan
                    rows_out.append({
                        "system": name, "kind": case.kind, "rule": rule, "method": method, "m": m,
                        "target_rel": relative,
                        "target": target, "err_max": error, "met": bool(error <= target),
                        "output_bound": bound, "updates": updates, "flops": run_flops,
                        "cheapest_fixed_T": cheapest,
                        "cheapest_fixed_flops": meeting[cheapest] if meeting else np.nan,
                        "flops_ratio": run_flops / meeting[cheapest] if meeting else np.nan,
                    })
                print(f"{name} {method} m = {m}: done", flush=True)
    return pd.DataFrame(rows_out)


def plot(table: pd.DataFrame, path: str) -> None:
    """Achieved error against the requested one, one panel per system."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(dict.fromkeys(table.system))
    fig, axes = plt.subplots(2, (len(names) + 1) // 2, figsize=(3.2 * ((len(names) + 1) // 2), 6.4),
                             squeeze=False)
    for ax, name in zip(axes.flat, names):
        part = table[table.system == name]
        for (method, m), group in part.groupby(["method", "m"]):
            ax.loglog(group.target_rel, group.err_max / (group.target / group.target_rel), "o-", ms=3,
                      label=f"{method} m={m}")
        ax.loglog(TARGETS, TARGETS, "k--", lw=0.8, label="achieved = requested")
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("requested err_max / peak", fontsize=8)
        ax.set_ylabel("achieved err_max / peak", fontsize=8)
        ax.legend(fontsize=5)
    for ax in list(axes.flat)[len(names):]:
        ax.axis("off")
    fig.tight_layout()
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    fig.savefig(path, dpi=120)


def scores(table: pd.DataFrame) -> dict:
    """The issue's two scores of a table of cases.

    The share of cases meeting the target, and of those (with a fixed T meeting
    it too) the share within 1.2x the cheapest fixed schedule's flops.
    """
    valid = table.dropna(subset=["err_max"])
    compared = valid[valid.met & valid.cheapest_fixed_T.notna()]
    return {"cases": len(valid), "met": float(valid.met.mean()),
            "met_where_a_fixed_T_meets": float(valid[valid.cheapest_fixed_T.notna()].met.mean()),
            "within_1.2x": float((compared.flops_ratio <= 1.2).mean()),
            "median_flops_ratio": float(compared.flops_ratio.median())}


def tune(output: str) -> pd.DataFrame:
    """Every rule on the tuning set; writes the cases and prints the scores per rule."""
    table = pd.concat([evaluate(list(TUNING), rule) for rule in RULES], ignore_index=True)
    os.makedirs(os.path.dirname(output) or ".", exist_ok=True)
    write_csv(table, output)
    for rule, part in table.groupby("rule"):
        print(rule, scores(part))
    return table


def main(output: str, figure: str) -> pd.DataFrame:
    """Write the table and the figure; return the table."""
    table = evaluate()
    os.makedirs(os.path.dirname(output) or ".", exist_ok=True)
    write_csv(table, output)
    plot(table, figure)
    return table


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "tune":
        tune(sys.argv[2] if len(sys.argv) > 2 else "results/benchmarks/error_control_tuning.csv")
        sys.exit(0)
    out = sys.argv[1] if len(sys.argv) > 1 else "results/benchmarks/error_control.csv"
    fig_path = sys.argv[2] if len(sys.argv) > 2 else "results/benchmarks/error_control.png"
    result = main(out, fig_path)
    print(result.to_string(index=False))
    print(scores(result))
    for kind, part in result.groupby("kind"):
        print(kind, scores(part))
