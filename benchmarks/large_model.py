"""Benchmark: the method comparison on a large sparse finite-element model (10^5 DOF).

The model is written by another code, as a user's would be: a 3-D elastic
cantilever bar (length 4 m, square section 0.2 m, E = 5e5 Pa, nu = 0.3,
rho = 1 kg/m^3) in trilinear hexahedra assembled by scikit-fem, clamped at
x = 0, DOF renumbered by reverse Cuthill-McKee (banded factors), Rayleigh
damping C = 0.05 M + 1e-5 K. The default mesh, 1334 x 4 x 4 elements, has
n = 100 050 DOF. A transverse tip force ramps to 0.01 N over 0.1 s and stays.
The matrices are assembled once (about 90 s here) and cached as ``.npz``
files beside the output table.

Timed, alone in the process, medians of ``repeats`` runs:

* ``unreduced``: generalized-alpha (rho_inf = 0.8, h = 2.5 ms, 800 steps,
  one sparse factorisation), the tip deflection kept every 10 ms;
* ``basis``: each basis at each m from the initial state (POD from the
  unreduced run's 201 samples) -- the offline cost;
* ``reduced``: the windowed run (``simulate_reduced``, standard form, only
  the tip kept): snapshots and path derivatives rebuilt every T = 0.4 s,
  the state-free bases (modal, Ritz, Guyan) and POD built once; segments and
  windows by generalized-alpha at the same h
  (:mod:`reducedbasis.fixed_step_windows`). ``tip_error_rel`` is the
  largest tip difference from the unreduced run over the peak;
  ``speedup`` the unreduced run's time over this run's (basis included).

No dense n x n matrix is formed anywhere: the modal basis comes from eigsh in
shift-invert mode, Guyan and Ritz from sparse factorisations.

Usage: python benchmarks/large_model.py [output.csv] [repeats] [elements]
       (defaults: results/benchmarks/large_model.csv, 3, 1334)
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import scipy.sparse as sp

from reducedbasis.bases import BASIS_METHODS
from reducedbasis.fixed_step import generalized_alpha
from reducedbasis.fixed_step_windows import fixed_step_segments, fixed_step_windows
from reducedbasis.flops import FlopCounter
from reducedbasis.grid import TimeGrid
from reducedbasis.io import write_csv
from reducedbasis.model_files import rayleigh_damping, structure_system
from reducedbasis.time_functions import Ramp
from reducedbasis.windows import simulate_reduced
from reducedbasis_studies.machine import with_machine

LENGTH, SIDE, SECTION_ELEMENTS = 4.0, 0.2, 4
YOUNG, POISSON, DENSITY = 5e5, 0.3, 1.0
ALPHA, BETA = 0.05, 1e-5
TIP_FORCE, RAMP = 0.01, 0.1
STEP, RHO_INF = 0.0025, 0.8
GRID = TimeGrid(0.01, 200)
T, DT = 0.4, 0.01
SIZES = (4, 8, 12)
METHODS = ("snapshots", "path_derivatives", "pod", "modal", "ritz", "guyan")
REPEATS = 3


def bar_matrices(elements: int):
    """``M``, ``K`` (CSR, RCM order) and the load vector of the tip force, assembled by scikit-fem."""
    from scipy.sparse.csgraph import reverse_cuthill_mckee
    from skfem import Basis, BilinearForm, ElementHex1, ElementVector, MeshHex, asm
    from skfem.helpers import dot
    from skfem.models.elasticity import lame_parameters, linear_elasticity

    section = np.linspace(0.0, SIDE, SECTION_ELEMENTS + 1)
    mesh = MeshHex.init_tensor(np.linspace(0.0, LENGTH, elements + 1), section, section)
    mesh = mesh.with_boundaries({"clamped": lambda x: x[0] == 0.0})
    basis = Basis(mesh, ElementVector(ElementHex1()))
    stiffness = asm(linear_elasticity(*lame_parameters(YOUNG, POISSON)), basis)
    mass = asm(BilinearForm(lambda u, v, w: DENSITY * dot(u, v)), basis)
    free = basis.complement_dofs(basis.get_dofs("clamped").all())
    stiffness, mass = stiffness[free][:, free].tocsr(), mass[free][:, free].tocsr()
    tip_nodes = np.flatnonzero(np.isclose(mesh.p[0], LENGTH))
    load = np.zeros(basis.N)
    load[basis.nodal_dofs[1, tip_nodes]] = TIP_FORCE / tip_nodes.size  # y direction
    load = load[free]
    order = reverse_cuthill_mckee(stiffness, symmetric_mode=True)
    return mass[order][:, order].tocsr(), stiffness[order][:, order].tocsr(), load[order]


def cached_matrices(directory: Path, elements: int):
    """The bar's matrices, from ``directory`` if written before, else assembled and written there."""
    paths = [directory / f"bar{elements}_{name}.npz" for name in ("mass", "stiffness", "load")]
    if not all(path.exists() for path in paths):
        directory.mkdir(parents=True, exist_ok=True)
        mass, stiffness, load = bar_matrices(elements)
        sp.save_npz(paths[0], mass)
        sp.save_npz(paths[1], stiffness)
        np.savez(paths[2], load=load)
    return sp.load_npz(paths[0]).tocsr(), sp.load_npz(paths[1]).tocsr(), np.load(paths[2])["load"]


def _median(run, repeats: int):
    walls, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = run()
        walls.append(time.perf_counter() - start)
    return float(np.median(walls)), float((max(walls) - min(walls)) / np.median(walls)), result


def main(output: str, repeats: int = REPEATS, elements: int = 1334) -> pd.DataFrame:
    """Write the table to ``output`` (CSV) and return it."""
    for name, value in (("repeats", repeats), ("elements", elements)):
        if isinstance(value, bool) or int(value) != value or value < 1:
            raise ValueError(f"{name} must be a positive integer, got {value!r}")
    mass, stiffness, load = cached_matrices(Path(output).parent / "large_model", int(elements))
    system = structure_system(mass, stiffness, [(load, Ramp(1.0, RAMP))],
                              damping=rayleigh_damping(mass, stiffness, ALPHA, BETA))
    n = system.n
    tip_row = np.flatnonzero(load)[0]  # a loaded tip DOF: its deflection is the output
    output_rows = np.zeros((1, n))
    output_rows[0, tip_row] = 1.0
    steps = int(round(GRID.times[-1] / STEP))
    every = int(round(GRID.step / STEP))

    # Every timed run on its own fresh copy: no factorisation carried over from an earlier repeat.
    def unreduced():
        return generalized_alpha(system.fresh(), STEP, steps, rho_inf=RHO_INF, output_every=every, keep=("u",))

    wall, spread, full = _median(unreduced, repeats)
    tip = full.u[tip_row]
    peak = float(np.max(np.abs(tip)))
    rows = [{"part": "unreduced", "method": "generalized_alpha", "m": n, "wall_s": wall, "spread": spread,
             "per_step_ms": 1e3 * wall / steps, "flops": full.flops, "tip_error_rel": 0.0, "speedup": 1.0}]
    print(f"n = {n}, nnz(K) = {stiffness.nnz}: unreduced {wall:.2f} s ({1e3 * wall / steps:.1f} ms/step), "
          f"peak tip {peak:.3e} m", flush=True)
    snapshot_matrix = full.u
    segments, windows = fixed_step_segments(STEP, RHO_INF), fixed_step_windows(STEP, RHO_INF)
    for method in METHODS:
        options = {"snapshot_matrix": snapshot_matrix} if method == "pod" else {}
        for m in SIZES:
            def basis():
                counter = FlopCounter()
                extra = {"dt": DT, "integrator": segments} if method == "snapshots" else {}
                BASIS_METHODS[method](system.fresh(), m, counter=counter, **options, **extra)
                return counter["basis"]

            basis_wall, basis_spread, basis_flops = _median(basis, repeats)
            update = T if method in ("snapshots", "path_derivatives") else float(GRID.times[-1])

            def reduced():
                return simulate_reduced(system, method, m, GRID, T=update, dt=DT, basis_options=options,
                                        segment_integrator=segments, reduced_integrator=windows,
                                        output=output_rows)

            run_wall, run_spread, run = _median(reduced, repeats)
            error = float(np.max(np.abs(run.u[0] - tip))) / peak
            rows.append({"part": "basis", "method": method, "m": m, "wall_s": basis_wall, "spread": basis_spread,
                         "per_step_ms": np.nan, "flops": basis_flops, "tip_error_rel": np.nan,
                         "speedup": np.nan})
            rows.append({"part": "reduced", "method": method, "m": m, "wall_s": run_wall, "spread": run_spread,
                         "per_step_ms": 1e3 * run_wall / steps, "flops": run.total_flops,
                         "tip_error_rel": error, "speedup": wall / run_wall})
            print(f"{method} m = {m}: basis {basis_wall:.3f} s, run {run_wall:.3f} s "
                  f"(x{wall / run_wall:.1f}), tip error {error:.2e}", flush=True)
    table = with_machine(pd.DataFrame(rows).assign(n=n, nnz_stiffness=stiffness.nnz))
    os.makedirs(os.path.dirname(output) or ".", exist_ok=True)
    write_csv(table, output)
    return table


if __name__ == "__main__":
    path = sys.argv[1] if len(sys.argv) > 1 else "results/benchmarks/large_model.csv"
    count = int(sys.argv[2]) if len(sys.argv) > 2 else REPEATS
    size = int(sys.argv[3]) if len(sys.argv) > 3 else 1334
    print(main(path, count, size).to_string(index=False))
