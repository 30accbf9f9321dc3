"""Benchmark: the project against pyMOR on the same work, side by side in one process.

The work (issue 16): a fixed-free chain of ``n`` unit masses, springs
``50 n^2`` N/m (the lowest frequency stays near 11 rad/s), ``u0`` the static
shape under a unit tip load (``u0_i = i / k``), ``v0 = 0``, 400 steps of
0.005 s. Average-acceleration Newmark (ours) and pyMOR's implicit midpoint
rule on the first-order form ``E x' + L x = 0``, ``x = [u; v]``,
``E = diag(I, M)``, ``L = [[0, -I], [K, 0]]``, are the same scheme on a
linear system, so both must reproduce its closed-form discrete solution:
per mode ``q_j(t_k) = q_j(0) cos(k theta_j)``, ``theta_j = 2 arctan(omega_j h / 2)``,
with the chain's modes ``sin(pi i (2j - 1) / (2n + 1))`` evaluated by a
discrete sine transform.

Three tasks, each timed as the median of ``repeats`` interleaved runs
(ours, pyMOR, ours, ...) after a warm-up:

* ``unreduced``: the whole run. Ours keeps the displacements (``keep`` of
  :func:`reducedbasis.fixed_step.newmark`); pyMOR returns its states.
* ``pod_offline``: POD of the 401 displacement snapshots (ours:
  :func:`reducedbasis.pod.pod_modes` with ``count = m``; pyMOR:
  ``pymor.algorithms.pod.pod`` with ``modes = m``) and the Galerkin
  projection (ours: :func:`reducedbasis.projection.project`; pyMOR:
  ``InstationaryRBReductor`` with the block basis ``diag(Phi, Phi)``, which
  gives the same reduced system in first-order form).
* ``reduced_online``: the 400 steps of the reduced model, ``m = 10``: ours by
  powers of its one step map (:func:`reducedbasis.step_maps.constant_step_powers`,
  the same scheme in a few matrix products), pyMOR's step by step.

Columns: wall times and their ratio (pyMOR / ours: above 1, we are faster),
the relative agreement of each side's displacements with the closed-form
solution (max over 41 sampled times of ``||u - u_exact|| / max ||u_exact||``),
the peak of new memory during one run (``tracemalloc``, numpy's allocations
included; a separate, untimed run) beside the output each side returns, and
the machine. pyMOR is an optional, benchmark-only dependency (docs/benchmarks.md).

Usage: python benchmarks/peer_pymor.py [output.csv] [repeats] [sizes...]
(defaults: peer_pymor.csv, 3, 1000 10000 100000)
"""

from __future__ import annotations

import sys
import time
import tracemalloc

import numpy as np
import pandas as pd
import scipy.sparse as sp
from scipy.fft import dst

from reducedbasis.fixed_step import newmark
from reducedbasis.io import write_csv
from reducedbasis.models.spring_mass import spring_mass_system
from reducedbasis.pod import pod_modes
from reducedbasis.projection import project
from reducedbasis_studies.machine import with_machine

STEP, STEPS, MODES = 0.005, 400, 10


def chain(n: int):
    """The chain as a SecondOrderSystem (sparse), its spring constant and the tip-load shape."""
    spring = 50.0 * n**2
    u0 = np.arange(1, n + 1) / spring
    return spring_mass_system(n, spring=spring, u0=u0, v0=np.zeros(n), sparse=True), spring


def closed_form(n: int, spring: float, u0: np.ndarray, samples: np.ndarray) -> np.ndarray:
    """The trapezoidal rule's exact discrete displacements at step indices ``samples``, ``(n, len)``.

    Modes ``phi_j(i) = 2 / sqrt(2n + 1) sin(pi i (2j - 1) / (2n + 1))`` (orthonormal),
    ``omega_j = 2 sqrt(k) sin(pi (2j - 1) / (2 (2n + 1)))``. Both transforms are
    a DST-I of length 2n (``sin(pi a b / (2n + 1))``, a, b = 1 .. 2n).
    """
    scale = 2.0 / np.sqrt(2 * n + 1)
    odd = 2 * np.arange(1, n + 1) - 1
    padded = np.zeros(2 * n)
    padded[:n] = u0
    q0 = scale * 0.5 * dst(padded, type=1)[odd - 1]  # scipy's DST-I carries a factor 2
    omega = 2.0 * np.sqrt(spring) * np.sin(np.pi * odd / (2 * (2 * n + 1)))
    theta = 2.0 * np.arctan(omega * STEP / 2.0)
    out = np.empty((n, samples.size))
    for column, k in enumerate(samples):
        coefficients = np.zeros(2 * n)
        coefficients[odd - 1] = q0 * np.cos(k * theta)
        out[:, column] = scale * 0.5 * dst(coefficients, type=1)[:n]
    return out


def pymor_chain(system, spring: float):
    """The chain as a pyMOR model: first-order form, implicit midpoint, 400 steps over 2 s."""
    from pymor.algorithms.timestepping import ImplicitMidpointTimeStepper
    from pymor.models.basic import InstationaryModel
    from pymor.operators.numpy import NumpyMatrixOperator

    n = system.n
    identity = sp.identity(n, format="csc")
    operator = NumpyMatrixOperator(sp.bmat([[None, -identity], [system.stiffness_at(0.0), None]], format="csc"))
    mass = NumpyMatrixOperator(sp.block_diag([identity, sp.csc_matrix(system.mass)], format="csc"))
    initial = operator.source.from_numpy(np.concatenate([system.u0, system.v0])[:, None])
    return InstationaryModel(STEP * STEPS, initial, operator, None, mass=mass,
                             time_stepper=ImplicitMidpointTimeStepper(STEPS))


def pymor_offline(model, snapshots):
    """The POD and reduced model of pyMOR: modes of the displacement snapshots, basis diag(Phi, Phi)."""
    from pymor.algorithms.pod import pod
    from pymor.reductors.basic import InstationaryRBReductor

    n = snapshots.dim
    modes, _ = pod(snapshots, modes=MODES)
    phi = modes.to_numpy()
    block = np.zeros((2 * n, 2 * phi.shape[1]))
    block[:n, :phi.shape[1]], block[n:, phi.shape[1]:] = phi, phi
    basis = model.solution_space.from_numpy(block)
    return InstationaryRBReductor(model, RB=basis, check_orthonormality=False).reduce(), phi


def ours_offline(system, u: np.ndarray):
    basis, _ = pod_modes(u, count=MODES)
    return project(system, basis).system, basis


def peak_memory(call) -> tuple[float, object]:
    """Peak of new traced memory (bytes) during ``call()``, and its result."""
    tracemalloc.start()
    try:
        result = call()
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    return float(peak), result


def interleaved(calls: dict[str, object], repeats: int) -> dict[str, float]:
    """Median wall time (s) of each call, the calls alternating, after one warm-up each."""
    for call in calls.values():
        call()
    walls: dict[str, list[float]] = {name: [] for name in calls}
    for _ in range(repeats):
        for name, call in calls.items():
            start = time.perf_counter()
            call()
            walls[name].append(time.perf_counter() - start)
    return {name: float(np.median(values)) for name, values in walls.items()}


def size_rows(n: int, repeats: int) -> list[dict]:
    from pymor.core.logger import set_log_levels

    set_log_levels({"pymor": "WARN"})
    system, spring = chain(n)
    model = pymor_chain(system, spring)
    samples = np.arange(0, STEPS + 1, 10)
    exact = closed_form(n, spring, system.u0, samples)
    scale = float(np.max(np.linalg.norm(exact, axis=0)))

    def agreement(u: np.ndarray) -> float:
        return float(np.max(np.linalg.norm(u[:, samples] - exact, axis=0)) / scale)

    ours_run = newmark(system, STEP, STEPS)
    theirs = model.solve()
    theirs_u = theirs.to_numpy()[:n]
    rows = []

    def row(task, walls, ours_error, theirs_error, memory=(np.nan, np.nan), outputs=(np.nan, np.nan), note=""):
        rows.append({"n": n, "task": task, "ours_s": walls["ours"], "pymor_s": walls["pymor"],
                     "pymor_over_ours": walls["pymor"] / walls["ours"],
                     "ours_per_step_us": walls["ours"] / STEPS * 1e6 if task == "reduced_online" else np.nan,
                     "ours_agreement": ours_error, "pymor_agreement": theirs_error,
                     "ours_peak_MB": memory[0] / 1e6, "pymor_peak_MB": memory[1] / 1e6,
                     "ours_output_MB": outputs[0] / 1e6, "pymor_output_MB": outputs[1] / 1e6, "note": note})

    walls = interleaved({"ours": lambda: newmark(system, STEP, STEPS), "pymor": model.solve}, repeats)
    ours_peak, _ = peak_memory(lambda: newmark(system, STEP, STEPS))
    theirs_peak, _ = peak_memory(model.solve)
    row("unreduced", walls, agreement(ours_run.u), agreement(theirs_u), (ours_peak, theirs_peak),
        (ours_run.u.nbytes, theirs.to_numpy().nbytes), "pyMOR returns u and v (2n x 401)")

    from pymor.vectorarrays.numpy import NumpyVectorSpace

    pymor_snapshots = NumpyVectorSpace(n).from_numpy(theirs_u)
    walls = interleaved({"ours": lambda: ours_offline(system, ours_run.u),
                         "pymor": lambda: pymor_offline(model, pymor_snapshots)}, repeats)
    reduced, basis = ours_offline(system, ours_run.u)
    rom, phi = pymor_offline(model, pymor_snapshots)
    ours_online = newmark(reduced, STEP, STEPS)
    theirs_online = rom.solve().to_numpy()[:MODES]
    row("pod_offline", walls, np.nan, np.nan,
        note=f"subspace gap between the two bases {np.linalg.norm(basis @ (basis.T @ phi) - phi, 2):.1e}")
    walls = interleaved({"ours": lambda: newmark(reduced, STEP, STEPS), "pymor": rom.solve}, repeats)
    row("reduced_online", walls, agreement(basis @ ours_online.u), agreement(phi @ theirs_online),
        note="ours: powers of the constant reduced system's one step map (the same scheme, "
             "about 2 log2(401) small products); pyMOR: 400 implicit-midpoint steps")
    return rows


def main(argv: list[str]) -> None:
    out = argv[0] if argv else "peer_pymor.csv"
    repeats = int(argv[1]) if len(argv) > 1 else 3
    sizes = [int(value) for value in argv[2:]] or [1000, 10_000, 100_000]
    rows = []
    for n in sizes:
        rows += size_rows(n, repeats)
        print(pd.DataFrame(rows).tail(3).to_string(index=False), flush=True)
    write_csv(with_machine(pd.DataFrame(rows)), out)


if __name__ == "__main__":
    main(sys.argv[1:])
