import numpy as np
import pytest

from reducedbasis.models.spring_mass import spring_mass_matrices, spring_mass_system


def test_paper_stiffness_with_restored_signs():
    _, stiffness = spring_mass_matrices(3, spring=[1.0, 2.0, 3.0])
    np.testing.assert_array_equal(stiffness, [[3.0, -2.0, 0.0], [-2.0, 5.0, -3.0], [0.0, -3.0, 3.0]])


def test_chain_energy_is_the_spring_energy():
    """u^T K u = sum of K_i (u_i - u_{i-1})^2 with u_0 = 0 (the base)."""
    rng = np.random.default_rng(0)
    springs = rng.uniform(1, 5, 6)
    _, stiffness = spring_mass_matrices(6, spring=springs)
    u = rng.standard_normal(6)
    stretch = np.diff(np.concatenate([[0.0], u]))
    assert u @ stiffness @ u == pytest.approx(np.sum(springs * stretch**2))


def test_paper_defaults_and_sparse_variant():
    system = spring_mass_system()
    np.testing.assert_array_equal(system.u0, np.eye(7)[0])
    np.testing.assert_array_equal(system.v0, np.eye(7)[2])
    np.testing.assert_array_equal(system.mass, np.eye(7))
    sparse = spring_mass_system(sparse=True)
    np.testing.assert_array_equal(sparse.stiffness_at(0).toarray(), system.stiffness_at(0))


@pytest.mark.parametrize("kwargs, name", [(dict(n=0), "n"), (dict(mass=-1.0), "mass"),
                                          (dict(spring=[1.0, 2.0]), "spring")])
def test_bad_parameters(kwargs, name):
    with pytest.raises(ValueError, match=name):
        spring_mass_matrices(**({"n": 3} | kwargs))
