"""The names of the library's choices, importable without scipy.

The workflow checks a configuration against these before any job runs (its
``Snakefile`` imports the settings, which import this module): keeping them
out of the modules that implement the choices keeps scipy, and half a second of
start-up, out of every Snakemake run.
"""

__all__ = ["ESTIMATORS", "FORMS", "INTEGRATIONS", "RESTARTS", "RULES", "SYMMETRIC_METHODS"]

#: The Galerkin forms of a reduced model (:func:`~reducedbasis.projection.project`).
FORMS = ("standard", "mass_normalized")

#: What :func:`~reducedbasis.integrators.integrate` runs on a system it cannot propagate exactly:
#: DOP853 (adaptive, to ``rtol``) or 4-stage Gauss--Legendre collocation (:mod:`reducedbasis.collocation`).
INTEGRATIONS = ("dop853", "gauss")

#: The rules of a target run of :func:`~reducedbasis.controlled.simulate_controlled` (its module docstring).
RULES = ("extrapolate", "budget")

#: What a window of a controlled run after the first starts from
#: (:func:`~reducedbasis.controlled.simulate_controlled`): the reduced state at the update, or that
#: state plus its quasi-static correction (:mod:`reducedbasis.static_correction`).
RESTARTS = ("reduced", "corrected")

#: How a controlled run forms its error bound (:func:`~reducedbasis.controlled.simulate_controlled`):
#: from quantities projected once per window, at a cost per sample free of ``n``
#: (:mod:`reducedbasis.projected_residual`), the whole bound or the residual integral alone; or
#: with products and solves of order ``n`` at every sample (:class:`~reducedbasis.residual.WindowResidual`).
ESTIMATORS = ("projected", "integral", "direct")

#: The basis methods that need a symmetric ``K`` (:func:`~reducedbasis.bases.modal`: a symmetric
#: generalised eigenproblem); the others build their bases from solves, integrations and products.
SYMMETRIC_METHODS = ("modal",)
