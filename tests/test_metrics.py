import numpy as np
import pytest

from reducedbasis.metrics import err_max, err_rms, norm_over_time, traj_err_rel


def test_error_measures_on_known_values():
    full = np.array([0.0, 1.0, 2.0, 3.0])
    reduced = full + np.array([0.0, -3.0, 4.0, 0.0])
    assert err_max(reduced, full) == 4.0
    assert err_rms(reduced, full) == pytest.approx(np.sqrt(25.0 / 4.0))


def test_trajectory_error_is_relative_to_the_largest_full_norm():
    full = np.array([[3.0, 0.0], [4.0, 1.0]])
    reduced = full + np.array([[0.0, 1.0], [0.0, 0.0]])
    assert traj_err_rel(reduced, full) == pytest.approx(1.0 / 5.0)
    np.testing.assert_allclose(norm_over_time(full), [5.0, 1.0])


@pytest.mark.parametrize("call", [lambda: err_max([1.0], [1.0, 2.0]), lambda: err_rms([np.nan], [1.0]),
                                  lambda: traj_err_rel(np.zeros((2, 2)), np.zeros((2, 2)))])
def test_bad_inputs(call):
    with pytest.raises(ValueError):
        call()
