"""Write the matrices of the example model: a cantilever beam assembled by scikit-fem.

An Euler-Bernoulli beam clamped at x = 0, free at x = L, in cubic Hermite
elements (two DOF per node: deflection and slope), assembled by scikit-fem
(another code than this project's, as a user's model would be). The clamped
DOF are removed. The beam is released at rest from its static deflection
under a tip force that bends the tip by ``TIP_DEFLECTION``, so it vibrates
freely in all its bending modes.

Writes, in the directory given (default: ``cantilever/`` beside this script):
``mass.mtx``, ``stiffness.mtx`` (Matrix Market, symmetric), ``u0.npy`` and
``dofs.json`` (the index of the tip deflection among the free DOF).

Usage: python config/examples/write_cantilever.py [OUT_DIR]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import scipy.io
import scipy.sparse.linalg as spla

#: Elements, bending stiffness EI (N m^2), mass per length rho A (kg/m), length L (m).
ELEMENTS, BENDING_STIFFNESS, MASS_PER_LENGTH, LENGTH = 8, 10.0, 1.0, 1.0
#: Static tip deflection the beam is released from (m).
TIP_DEFLECTION = 0.01


def cantilever_matrices(elements: int = ELEMENTS, bending_stiffness: float = BENDING_STIFFNESS,
                        mass_per_length: float = MASS_PER_LENGTH, length: float = LENGTH):
    """``M`` (kg), ``K`` (N/m) over the free DOF, and the index of the tip deflection among them."""
    from skfem import Basis, BilinearForm, ElementLineHermite, MeshLine, asm
    from skfem.helpers import dd, ddot

    mesh = MeshLine(np.linspace(0.0, length, elements + 1)).with_boundaries({"clamped": lambda x: x[0] == 0.0})
    basis = Basis(mesh, ElementLineHermite())
    stiffness = asm(BilinearForm(lambda u, v, w: bending_stiffness * ddot(dd(u), dd(v))), basis)
    mass = asm(BilinearForm(lambda u, v, w: mass_per_length * u * v), basis)
    free = basis.complement_dofs(basis.get_dofs("clamped").all())
    tip = basis.nodal_dofs[0, int(np.argmax(mesh.p[0]))]
    return (mass[free][:, free].tocsr(), stiffness[free][:, free].tocsr(),
            int(np.flatnonzero(free == tip)[0]))


def write(out_dir: Path) -> None:
    """Write the example's files into ``out_dir``."""
    mass, stiffness, tip = cantilever_matrices()
    force = np.zeros(stiffness.shape[0])
    force[tip] = 3.0 * BENDING_STIFFNESS * TIP_DEFLECTION / LENGTH**3  # tip deflection F L^3 / (3 EI)
    u0 = spla.spsolve(stiffness.tocsc(), force)
    out_dir.mkdir(parents=True, exist_ok=True)
    scipy.io.mmwrite(out_dir / "mass.mtx", mass, symmetry="symmetric")
    scipy.io.mmwrite(out_dir / "stiffness.mtx", stiffness, symmetry="symmetric")
    np.save(out_dir / "u0.npy", u0)
    (out_dir / "dofs.json").write_text(json.dumps({"tip": tip}) + "\n")


if __name__ == "__main__":
    write(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).with_name("cantilever"))
