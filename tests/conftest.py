"""Shared fixtures."""

from __future__ import annotations

import pytest

from reducedbasis.models.spring_mass import spring_mass_system
from reducedbasis.systems import SecondOrderSystem


@pytest.fixture
def chain() -> SecondOrderSystem:
    """The paper's 7-DOF spring-mass chain."""
    return spring_mass_system()


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--long", action="store_true",
                     help="also run the tests marked long (many drawn examples, tens of minutes)")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    # The Snakemake runs first: under pytest-xdist a long test started last would set the wall time.
    items.sort(key=lambda item: "slow" not in item.keywords)
    if config.getoption("--long"):
        return
    skip = pytest.mark.skip(reason="marked long: run with pytest --long")
    for item in items:
        if "long" in item.keywords:
            item.add_marker(skip)
