import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from reducedbasis.bases import (
    BASIS_METHODS,
    guyan,
    guyan_masters,
    modal,
    path_derivatives,
    pod,
    ritz,
    snapshots,
)
from reducedbasis.integrators import propagate_exact
from reducedbasis.selector import BasisRankError, IndependentSetSelector, select_basis
from reducedbasis.systems import SecondOrderSystem
from strategies import small_systems


def _span_contains(basis, vectors, tol=1e-9):
    q = np.linalg.qr(basis)[0]
    residual = vectors - q @ (q.T @ vectors)
    return np.linalg.norm(residual) <= tol * max(np.linalg.norm(vectors), 1e-300)


def test_selector_rule_zero_dependent_kept():
    e = np.eye(3)
    selection = select_basis([np.zeros(3), e[0], 2 * e[0], e[0] + 1e-14 * e[1], e[1] + e[0]], 3, 2)
    assert selection.statuses == ("zero", "kept", "dependent", "dependent", "kept")
    np.testing.assert_allclose(selection.residual_ratios[[1, 2]], [1.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(selection.basis.T @ selection.basis, np.eye(2), atol=1e-15)


def test_selector_tolerance_is_relative_to_the_largest_candidate():
    e = np.eye(2)
    tiny = select_basis([1e-20 * e[0], 1e-20 * e[1]], 2, 2)  # a small scale is no reason to reject
    assert tiny.statuses == ("kept", "kept")
    with pytest.raises(BasisRankError, match="method"):
        select_basis([e[0], 1e-13 * e[1]], 2, 2)  # 1e-13 < tol * S = 1e-12


def test_selector_error_names_method_and_window_and_respects_budget():
    candidates = iter([np.ones(2)] * 100)
    with pytest.raises(BasisRankError, match=r"snapshots.*window 3") as error:
        select_basis(candidates, 2, 2, method="snapshots", context="window 3 (t0 = 1.2 s)")
    assert "8 tried" in str(error.value)  # 4 n candidates at most


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.integers(2, 8), st.integers(1, 8))
def test_selected_vectors_are_orthonormal_and_span_the_kept_candidates(seed, n, m):
    m = min(m, n)
    rng = np.random.default_rng(seed)
    raw = rng.standard_normal((n, m))
    candidates = []
    for j in range(m):  # interleave exact dependents
        candidates.append(raw[:, j])
        candidates.append(raw[:, : j + 1] @ rng.standard_normal(j + 1))
    selection = select_basis(candidates, n, m)
    assert selection.statuses[1::2][:m - 1] == ("dependent",) * (m - 1)
    np.testing.assert_allclose(selection.basis.T @ selection.basis, np.eye(m), atol=1e-12)
    assert _span_contains(selection.basis, raw)


def test_path_derivatives_of_the_chain_skip_the_dependent_one(chain):
    selection = path_derivatives(chain, 5)
    assert selection.statuses == ("kept",) * 4 + ("dependent", "kept")
    stiffness = chain.stiffness_at(0)
    u0, v0 = chain.u0, chain.v0
    # K^2 e1 (the 4th derivative) lies in span{e1, e3, K e1}
    expected = np.column_stack([u0, v0, -stiffness @ u0, -stiffness @ v0, -np.linalg.matrix_power(stiffness, 3) @ u0])
    assert _span_contains(selection.basis, expected)


def test_path_derivatives_follow_the_leibniz_recursion():
    """For u'' = -(1 + t) u from u = 1, u' = 0: u''' = -u - (1 + t) u'."""
    system = SecondOrderSystem(
        np.eye(2), lambda t: np.diag([1 + t, 2.0]),
        stiffness_derivative=lambda t, j: np.diag([1.0 if j == 1 else 0.0, 0.0]),
        u0=[1.0, 1.0], v0=[0.0, 1.0],
    )
    from reducedbasis.bases import _path_derivative_candidates
    gen = _path_derivative_candidates(system, 0.0, system.u0, system.v0, None)
    derivatives = [next(gen) for _ in range(5)]
    # first component: u=1, u'=0, u''=-1, u'''=-(u)-(u')=-1, u''''=-2u'-(u'')=1
    np.testing.assert_allclose([d[0] for d in derivatives], [1, 0, -1, -1, 1])
    # second component: harmonic with w^2 = 2: 1, 1, -2, -2, 4
    np.testing.assert_allclose([d[1] for d in derivatives], [1, 1, -2, -2, 4])


def test_snapshots_restart_is_the_unreduced_response(chain):
    selection = snapshots(chain, 4, 0.05)
    trajectory = propagate_exact(chain, 0.05 * np.arange(4))
    assert _span_contains(selection.basis, trajectory.u)
    assert selection.statuses == ("kept",) * 4


def test_snapshots_from_reference_read_the_grid(chain):
    reference = propagate_exact(chain, 0.01 * np.arange(50))
    selection = snapshots(chain, 3, 0.02, t0=0.1, reference=reference)
    assert _span_contains(selection.basis, reference.u[:, [10, 12, 14]])
    with pytest.raises(ValueError, match="dt"):
        snapshots(chain, 3, 0.015, t0=0.1, reference=reference)


def test_snapshots_of_a_forced_system_from_rest_skip_the_zero_state():
    system = SecondOrderSystem(np.eye(3), np.diag([1.0, 4.0, 9.0]),
                               load=lambda t: np.array([1.0, 1.0, 1.0]) * np.cos(t),
                               load_derivative=lambda t, j: np.cos(t + j * np.pi / 2) * np.ones(3))
    selection = snapshots(system, 2, 0.1)
    assert selection.statuses[0] == "zero"


def test_ritz_vectors_are_mass_orthonormal_krylov_vectors(chain):
    selection = ritz(chain, 4)
    mass, stiffness = chain.mass, chain.stiffness_at(0)
    x = selection.basis
    np.testing.assert_allclose(x.T @ mass @ x, np.eye(4), atol=1e-12)
    k_inv_m = np.linalg.solve(stiffness, mass)
    starts = np.column_stack([k_inv_m @ chain.u0, k_inv_m @ chain.v0])
    krylov = np.column_stack([starts, k_inv_m @ starts])
    assert _span_contains(x, krylov)


def test_modal_basis_holds_the_lowest_modes(chain):
    selection = modal(chain, 3)
    x = selection.basis
    stiffness = chain.stiffness_at(0)
    rayleigh = np.diag(x.T @ stiffness @ x)
    eigenvalues = np.linalg.eigvalsh(stiffness)
    np.testing.assert_allclose(np.sort(rayleigh), eigenvalues[:3], rtol=1e-12)


def _turning_chain():
    """A chain whose springs stiffen and soften in time (K(t) = K_0 + sin(t) K_1), so that its modes change."""
    rng = np.random.default_rng(11)
    n = 8
    base = np.diag(np.full(n, 2.0)) - np.diag(np.ones(n - 1), 1) - np.diag(np.ones(n - 1), -1)
    change = np.diag(rng.uniform(0.5, 1.5, n))
    return SecondOrderSystem(np.diag(rng.uniform(1.0, 2.0, n)), lambda t: 40 * base + 30 * np.sin(t) * change,
                             stiffness_derivative=lambda t, k: 30 * np.sin(t + k * np.pi / 2) * change)


def test_modal_basis_of_several_configurations_spans_the_modes_of_each():
    system = _turning_chain()
    selection = modal(system, 6, t0=0.3, points=3, span=2.0)
    x = selection.basis
    np.testing.assert_allclose(x.T @ system.mass @ x, np.eye(6), atol=1e-12)
    for t in (0.3, 1.3, 2.3):  # t0 + i span / (points - 1)
        _, vectors = eigh_modes(system, t)
        assert _span_contains(x, vectors[:, :2], tol=1e-10)
    assert not _span_contains(x, eigh_modes(system, 1.8)[1][:, :2], tol=1e-6)  # not a configuration asked for
    # one point is the plain modal basis, and a constant K has one configuration
    np.testing.assert_array_equal(modal(system, 4, t0=0.3).basis, modal(system, 4, t0=0.3, points=1, span=5.0).basis)
    constant = SecondOrderSystem(system.mass, system.stiffness_at(0.3))
    np.testing.assert_array_equal(modal(constant, 4, points=3, span=2.0).basis, modal(constant, 4).basis)


def eigh_modes(system, t):
    import scipy.linalg as la
    return la.eigh(system.stiffness_at(t), system.mass)


@pytest.mark.parametrize("points, span, name", [(0, 1.0, "points"), (1.5, 1.0, "points"), (True, 1.0, "points"),
                                                (2, -1.0, "span"), (2, float("nan"), "span"), (3, 0.0, "span")])
def test_modal_points_and_span_are_checked_by_name(points, span, name):
    with pytest.raises(ValueError, match=name):
        modal(_turning_chain(), 4, points=points, span=span)


def test_modal_basis_of_a_large_sparse_system_by_shift_invert_spans_the_dense_modes(monkeypatch):
    from reducedbasis import eigen, flops
    from reducedbasis.flops import FlopCounter

    rng = np.random.default_rng(8)
    n = 60
    masses = rng.uniform(0.5, 2.0, n)
    springs = rng.uniform(20.0, 80.0, n + 1)
    springs[0] = 0.0  # free at the left end: K is singular (a rigid-body mode at omega = 0)
    main = springs[:-1] + springs[1:]
    stiffness = sp.diags([main, -springs[1:-1], -springs[1:-1]], [0, 1, -1], format="csr")
    system = SecondOrderSystem(sp.diags(masses, format="csr"), stiffness, u0=np.ones(n))
    dense_counter, sparse_counter = FlopCounter(), FlopCounter()
    dense = modal(system, 5, counter=dense_counter).basis
    monkeypatch.setattr(eigen, "DENSE_EIGEN_MAX_N", 10)  # n = 60 counts as large
    sparse = modal(system, 5, counter=sparse_counter).basis
    assert eigen.uses_shift_invert(system.stiffness_at(0.0), system.mass)
    projector = sparse @ np.linalg.pinv(sparse)
    np.testing.assert_allclose(projector @ dense, dense, atol=1e-8)
    np.testing.assert_allclose(sparse.T @ (system.mass @ sparse), np.eye(5), atol=1e-10)
    assert dense_counter["basis"] > flops.symmetric_eig(n)  # the eigensolver and the selector
    assert 0 < sparse_counter["basis"] < dense_counter["basis"]  # a banded factorisation and a few solves
    with pytest.raises(ValueError, match="count must be below n = 60 for the shift-invert solver"):
        eigen.lowest_modes(system.stiffness_at(0.0), system.mass, 60)


def test_the_shift_invert_modes_are_the_same_digits_at_every_call(monkeypatch):
    # eigsh's start vector is seeded: unseeded, scipy draws it afresh and the vectors differ in their
    # last digits from call to call (and from run to run)
    from reducedbasis import eigen

    n = 300
    stiffness = sp.diags([np.full(n, 2.0), np.full(n - 1, -1.0), np.full(n - 1, -1.0)], [0, 1, -1], format="csr")
    mass = sp.identity(n, format="csr")
    monkeypatch.setattr(eigen, "DENSE_EIGEN_MAX_N", 10)
    first, second = (eigen.lowest_modes(stiffness, mass, 4) for _ in range(2))
    assert np.array_equal(first[0], second[0]) and np.array_equal(first[1], second[1])


def test_ritz_vectors_of_a_load_that_starts_at_zero_start_from_its_spatial_distribution(chain):
    from reducedbasis.model_files import structure_system
    from reducedbasis.time_functions import Ramp

    pattern = np.linspace(1.0, 2.0, 7)
    at_rest = structure_system(chain.mass, chain.stiffness_at(0.0), [(pattern, Ramp(1.0, 0.1))])
    assert not np.any(at_rest.load_at(0.0))
    x = ritz(at_rest, 3).basis
    stiffness, mass = chain.stiffness_at(0.0), chain.mass
    first = np.linalg.solve(stiffness, pattern)
    krylov = np.column_stack([first, np.linalg.solve(stiffness, mass @ first)])
    assert _span_contains(x, krylov)


def test_guyan_masters_and_static_condensation(chain):
    masters = guyan_masters(chain, 3)
    np.testing.assert_array_equal(masters, [0, 1, 6])  # k77/m77 = 50 first, then ties by index
    selection = guyan(chain, 3)
    stiffness = chain.stiffness_at(0)
    slaves = np.setdiff1d(np.arange(7), masters)
    # Each basis vector is statically condensed: no force on the slave DOF.
    forces = stiffness @ selection.basis
    np.testing.assert_allclose(forces[slaves], 0.0, atol=1e-12)
    with pytest.raises(ValueError, match="masters"):
        guyan(chain, 3, masters=[0, 0, 1])


def test_pod_is_the_dominant_subspace():
    rng = np.random.default_rng(0)
    left = np.linalg.qr(rng.standard_normal((6, 2)))[0]
    data = left @ np.diag([10.0, 1.0]) @ rng.standard_normal((2, 40))
    system = SecondOrderSystem(np.eye(6), np.eye(6))
    selection = pod(system, 2, snapshot_matrix=data)
    assert _span_contains(selection.basis, left)
    with pytest.raises(BasisRankError):
        pod(system, 3, snapshot_matrix=data)  # a third direction holds no energy


@settings(max_examples=10, deadline=None)
@given(small_systems)
def test_every_method_gives_a_full_rank_basis_at_m_equals_n(system):
    for name, method in BASIS_METHODS.items():
        kwargs = {"dt": 0.05} if name == "snapshots" else {}
        if name == "pod":
            kwargs = {"snapshot_matrix": propagate_exact(system, np.linspace(0, 3, 30)).u}
        if name == "path_derivatives":
            continue  # Krylov space of u0, v0 may be smaller than n for special systems
        selection = method(system, system.n, **kwargs)
        assert np.linalg.matrix_rank(selection.basis) == system.n


def test_sparse_systems_work_for_every_method(chain):
    sparse = SecondOrderSystem(sp.csr_matrix(chain.mass), sp.csr_matrix(chain.stiffness_at(0)),
                               u0=chain.u0, v0=chain.v0)
    for name in ("path_derivatives", "ritz", "modal", "guyan"):
        dense_span = BASIS_METHODS[name](chain, 4).orthonormal()
        sparse_span = BASIS_METHODS[name](sparse, 4).orthonormal()
        assert _span_contains(dense_span, sparse_span)


@pytest.mark.parametrize("kwargs, name", [(dict(m=0), "m"), (dict(m=8), "m"), (dict(m=2, tol=0.0), "tol")])
def test_selector_validation(kwargs, name):
    with pytest.raises(ValueError, match=name):
        IndependentSetSelector(7, **kwargs)


def test_snapshot_validation(chain):
    with pytest.raises(ValueError, match="dt"):
        snapshots(chain, 2, 0.0)
    with pytest.raises(ValueError, match="snapshot_matrix"):
        pod(chain, 2)


def test_selection_pulls_no_candidate_past_the_last_one_it_needs(chain):
    """A lazy generator is advanced exactly as far as the candidates offered."""
    pulled = []

    def candidates():
        for vector in np.eye(7):
            pulled.append(vector)
            yield vector

    selection = select_basis(candidates(), 7, 3)
    assert selection.tried == 3 and len(pulled) == 3
    # From rest the zero state is skipped and m snapshots fill the basis: the
    # unreduced system is integrated over m dt only, never a second segment.
    times = []

    def load(t):
        times.append(t)
        return np.cos(t) * np.ones(7)

    forced = SecondOrderSystem(chain.mass, chain.stiffness_at(0.0), load=load,
                               load_derivative=lambda t, j: np.cos(t + j * np.pi / 2) * np.ones(7))
    selection = snapshots(forced, 3, 0.01)
    assert selection.statuses == ("zero", "kept", "kept", "kept")
    assert max(times) <= 0.03 + 1e-12


def test_mass_orthonormal_bases_charge_their_orthonormalisation(chain):
    from reducedbasis.flops import FlopCounter, thin_qr
    counter = FlopCounter()
    selection = ritz(chain, 3)
    selection.orthonormal(counter)
    assert counter["basis"] == thin_qr(7, 3)
    assert select_basis(np.eye(3), 3, 2).orthonormal(counter) is not None and counter["basis"] == thin_qr(7, 3)


@pytest.mark.parametrize("method", [modal, guyan])
def test_size_is_validated_before_any_work(chain, method):
    with pytest.raises(ValueError, match="m must be"):
        method(chain, 0)


@pytest.mark.parametrize("scale", [1e160, 1e-160, 1e-300, 1e300])
def test_the_selector_neither_overflows_nor_underflows(scale):
    """Only the relative rule decides: a common scale of the candidates changes nothing."""
    e = np.eye(3)
    candidates = [scale * e[0], scale * (e[0] + 1e-14 * e[1]), scale * e[1], scale * (e[0] + e[2])]
    selection = select_basis(candidates, 3, 3)
    reference = select_basis([c / scale for c in candidates], 3, 3)
    assert selection.statuses == reference.statuses == ("kept", "dependent", "kept", "kept")
    np.testing.assert_allclose(selection.residual_ratios, reference.residual_ratios, rtol=1e-12)
    np.testing.assert_allclose(selection.basis, reference.basis, atol=1e-15)
    mass = sp.diags([1.0, 2.0, 3.0]).tocsr()
    weighted = select_basis(candidates, 3, 3, inner=mass)
    assert weighted.statuses == select_basis([c / scale for c in candidates], 3, 3, inner=mass).statuses


def test_a_huge_candidate_does_not_make_later_ones_zero():
    e = np.eye(2)
    selection = select_basis([1e160 * e[0], 1e150 * e[1]], 2, 2)
    assert selection.statuses == ("kept", "kept")
