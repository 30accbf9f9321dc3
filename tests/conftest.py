"""Shared fixtures."""

from __future__ import annotations

import os

# One BLAS thread per test process (a user's own setting is kept): the two pytest-xdist workers, and
# the Snakemake jobs the workflow tests start, share the machine's cores, and OpenBLAS's default of a
# spinning thread per core made the small products of the tests up to a thousand times slower
# (6 ms for an 8 x 8 product inside expm). Set before numpy loads its BLAS; the Snakemake rules set
# their own thread counts. Also inherited by the subprocesses the tests start.
for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import pytest  # noqa: E402
from threadpoolctl import threadpool_limits  # noqa: E402

from reducedbasis.models.spring_mass import spring_mass_system  # noqa: E402
from reducedbasis.systems import SecondOrderSystem  # noqa: E402
from reducedbasis_studies.jsonschema_import import without_iri_format  # noqa: E402

# The same limit if numpy was imported before this file (by a plugin): the libraries loaded by now
# (a user's own setting that is not a count is left to OpenBLAS).
if os.environ["OPENBLAS_NUM_THREADS"].strip().isdigit():
    threadpool_limits(limits=int(os.environ["OPENBLAS_NUM_THREADS"]), user_api="blas")
# Before any test module imports jsonschema: its "iri" checker's import costs 1.5 s per process.
without_iri_format()


@pytest.fixture
def chain() -> SecondOrderSystem:
    """The paper's 7-DOF spring-mass chain."""
    return spring_mass_system()


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--long", action="store_true",
                     help="also run the tests marked long (many drawn examples, tens of minutes)")


#: The longest test (the workflow run, about 100 s), started first.
LONGEST = "test_workflow_runs_on_test_config"
#: Modules of drawn examples (tens of seconds each), started after the Snakemake runs.
PROPERTY_MODULES = ("test_config_properties.py", "test_model_properties.py")


def start_order(item: pytest.Item) -> int:
    """Longest first: under pytest-xdist (tests handed out two at a time) a long test started last sets the wall."""
    if item.name == LONGEST:
        return 0
    if "slow" in item.keywords:
        return 1
    return 2 if item.path.name in PROPERTY_MODULES else 3


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    items.sort(key=start_order)
    # pytest-xdist's load scheduling first sends each worker two tests and tops a worker up as its
    # tests finish; a worker runs a test while it holds the next. Whatever reaches the worker of the
    # workflow run before that run starts waits for it to end (the property test before it, and the
    # two slow tests it was topped up with: 179 s of work on that worker, 142 s on the other). So
    # the workflow run goes first and a doctest (milliseconds) second: nothing else is sent to that
    # worker until the workflow run is done.
    short = next((item for item in items if isinstance(item, pytest.DoctestItem)), None)
    if short is not None and len(items) > 2:
        items.remove(short)
        items.insert(1, short)
    if config.getoption("--long"):
        return
    skip = pytest.mark.skip(reason="marked long: run with pytest --long")
    for item in items:
        if "long" in item.keywords:
            item.add_marker(skip)
