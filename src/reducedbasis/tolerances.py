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
    "MULTIPLE_RTOL", "GROWTH_TOL", "DAMPING_RTOL", "SEMIDEFINITE_RTOL",
    "SNAPSHOTS_RTOL", "ORTHONORMALITY_TOL", "SHIFT_RTOL",
    "T_GROW_FACTOR", "RHO_INF",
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
#: Semi-definiteness of ``C`` is tested as ``sym(C) + sigma M`` definite, ``sigma`` this times
#: ``max |C_ii| / max M_ii`` (as for a user's ``K`` and ``C`` read from files).
DAMPING_RTOL = 1e-10
#: ``K`` counts as positive semi-definite when ``K + sigma M`` is positive definite for
#: ``sigma = SEMIDEFINITE_RTOL * max_i K_ii / max_i M_ii``: an eigenvalue of ``(K, M)`` below
#: ``-sigma`` is refused, one in ``[-sigma, 0)`` is taken for round-off of a rigid-body mode.
SEMIDEFINITE_RTOL = 1e-10
#: Relative tolerance of "whole multiple": ``|value / step - round(value / step)|``
#: may be at most this times ``max(1, value / step)``.
MULTIPLE_RTOL = 1e-9
#: Relative size (to the largest eigenvalue) of an imaginary part or a negative
#: real part that counts as a growing mode rather than round-off.
GROWTH_TOL = 1e-9
#: Smallest ``sigma_i / sigma_1`` the method of snapshots returns; below, the thin SVD runs instead.
SNAPSHOTS_RTOL = 1e-6
#: Largest entry of ``U^T U - I`` left as it is; above, the modes are re-orthonormalised.
ORTHONORMALITY_TOL = 1e-13
#: The shift of the shift-invert mode, relative to ``max K_ii / max M_ii`` (negative: below every eigenvalue).
SHIFT_RTOL = 1e-8
#: The error-controlled run's default ``t_grow``, in multiples of ``t_min``
#: (:mod:`reducedbasis.controlled`, module docstring: chosen on the tuning set).
T_GROW_FACTOR = 3
#: Generalized-alpha's spectral radius at infinite frequency: the fixed-step integrators' default
#: (:mod:`reducedbasis.fixed_step_windows`), and the studies' choice for stiff and large systems
#: (the scaling study, the space crane, the error-control evaluation's large cranes).
RHO_INF = 0.8
