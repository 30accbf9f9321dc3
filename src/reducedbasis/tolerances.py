"""Default error-control settings of the library, in one place.

Every signature of the package that has a tolerance default takes it from
here. A study that needs other values passes them explicitly (the crane
study's measured choices are in :mod:`reducedbasis_studies.crane`).
Absolute tolerances are *relative*: ``atol_relative`` times the largest
``|u|`` (and ``|u'|``) of the response being integrated.
"""

__all__ = [
    "SELECTOR_TOL",
    "FULL_RTOL", "FULL_ATOL_RELATIVE",
    "REDUCED_RTOL", "REDUCED_ATOL_RELATIVE",
    "SNAPSHOT_RTOL", "SNAPSHOT_ATOL_RELATIVE",
    "IVP_RTOL", "IVP_ATOL_RELATIVE",
    "EXACT_MODEL_RTOL",
    "SYMMETRY_TOL",
]

#: Candidate selector: a residual below this times the largest candidate norm
#: counts as dependent (docs/methods.md, "Candidates and rank").
SELECTOR_TOL = 1e-12
#: The unreduced ("actual") run when it is not propagated exactly (DOP853).
FULL_RTOL = 1e-12
FULL_ATOL_RELATIVE = 1e-10
#: Each window's reduced integration when it is not exact (DOP853).
REDUCED_RTOL = 1e-11
REDUCED_ATOL_RELATIVE = 1e-10
#: Restarted snapshot segments (the unreduced system over m spacings). The
#: absolute tolerance must be tight: measured on the crane's paper case
#: (dt = 0.01 s, m = 6), 1e-8 times the segment's largest |u| moves the reduced
#: tip by 1.6e-3 m against 1e-17, 1e-11 by 4e-6 m, 1e-14 by 1e-8 m (the first
#: window starts from rest, where the first snapshots are small against the
#: segment's peak and the last kept direction has a residual ratio near 1e-6).
SNAPSHOT_RTOL = 1e-12
SNAPSHOT_ATOL_RELATIVE = 1e-14
#: A plain ``integrate_adaptive`` call (solve_ivp).
IVP_RTOL = 1e-10
IVP_ATOL_RELATIVE = 1e-8
#: The geometrically exact crane model (DOP853).
EXACT_MODEL_RTOL = 1e-11
#: Largest ``max |K - K^T| / max |K|`` that is round-off: below it K counts as
#: symmetric (exact modal propagation, the standard form's symmetrised reduced K,
#: the modal basis); above it K is handled as non-symmetric or refused.
SYMMETRY_TOL = 1e-12
