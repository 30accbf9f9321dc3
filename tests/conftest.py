"""Shared fixtures."""

from __future__ import annotations

import pytest

from reducedbasis.models.spring_mass import spring_mass_system
from reducedbasis.systems import SecondOrderSystem


@pytest.fixture
def chain() -> SecondOrderSystem:
    """The paper's 7-DOF spring-mass chain."""
    return spring_mass_system()
