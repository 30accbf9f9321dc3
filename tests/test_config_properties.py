"""The property of issue 14: a configuration is rejected by name before any job, or everything it feeds runs.

Configurations are drawn from the schema near ``config/test.yaml``
(``tests/config_draws.py``). For each one, :func:`validate_config` either
raises a ``ValueError`` whose message names a key of that configuration
(``config key spring_mass.T = ...``), or the rules it feeds -- run in this
process with the parameters the rules pass -- finish and write every output
they declare, with finite data values. Any other exception fails the test.

The normal suite draws the sections that feed the chain's rules (grid,
taylor, spring_mass, summary, sweep, adaptive) and runs a subset of what the
workflow runs on them: the taylor and spring_mass rules, summary_runs and the
sweep points for the chain, and the adaptive and summary notebooks over the
chain alone (the workflow runs them over both studies); figures under the
paper's reading take the readings study's verdicts on ``config/test.yaml``.
The jobs are ``tests/workflow_jobs.py``'s (``study_jobs``), checked against
Snakemake's dry run. Every job runs once on ``config/test.yaml``; a drawn
configuration then reruns the jobs whose parameters or input files differ
from that run's, on its outputs (what Snakemake would rerun), so a draw
that changes the taylor section alone costs the taylor notebook, not the chain.
The ``long`` marker (``pytest --long``) draws every section, the crane's and
the scaling study's too, and runs the crane's rules and the readings study
on the drawn configuration as well. The scaling rule itself is not run
here (its draws go through the same validation, which includes its own
settings check; the workflow test runs it on ``config/test.yaml``).
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, given, settings

from config_draws import ALL_SECTIONS, CHAIN_SECTIONS, base_run, drawn_configs, judge, readings_verdicts


@pytest.fixture(scope="module")
def test_verdicts(tmp_path_factory):
    """The readings study's verdicts on config/test.yaml, made once and only if a draw needs them."""
    made: list[Path] = []

    def path() -> Path:
        if not made:
            made.append(readings_verdicts(tmp_path_factory.mktemp("readings")))
        return made[0]

    return path


@pytest.fixture(scope="module")
def test_base(tmp_path_factory, test_verdicts):
    """Every chain rule's outputs on config/test.yaml, made once, before any draw (a failure is its own)."""
    return base_run(tmp_path_factory.mktemp("base"), test_verdicts, ("spring_mass",))


def rejected_by_name_or_runs(config, verdicts, studies, base=None) -> str:
    """``"rejected"`` or ``"ran"``; any other outcome fails."""
    outcome, key, message = judge(config, verdicts, studies, base)
    assert outcome != "unnamed", f"the rejection names no key of the configuration: {message}"
    assert outcome != "incomplete", message
    assert outcome in ("rejected", "ran")
    return outcome


#: Of the normal suite's 10 chain draws at least this many must run (6 of 10 ran when it was set, 5
#: since the draws became reruns; derandomize: the draws follow from this test's source): a property
#: test whose every draw is rejected tests only the rejections.
MIN_CHAIN_RUNS = 3


def test_a_drawn_configuration_is_rejected_by_name_or_the_chain_rules_run(test_verdicts, test_base):
    outcomes = []

    @settings(max_examples=10, deadline=None, database=None, derandomize=True,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
    @given(config=drawn_configs(CHAIN_SECTIONS))
    def draw(config):
        outcomes.append(rejected_by_name_or_runs(config, test_verdicts, ("spring_mass",), test_base))

    draw()
    print(f"chain draws: {outcomes.count('ran')} ran, {outcomes.count('rejected')} rejected")
    assert outcomes.count("ran") >= MIN_CHAIN_RUNS, outcomes


@pytest.mark.long
# No shrinking: an example that runs the crane's rules takes about a minute, and shrinking one
# failure would rerun it many times; the failing configuration is reported as drawn.
@settings(max_examples=60, deadline=None, database=None,
          phases=[Phase.explicit, Phase.reuse, Phase.generate],
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(config=drawn_configs(ALL_SECTIONS))
def test_a_drawn_configuration_is_rejected_by_name_or_every_study_rule_runs(config, test_verdicts):
    rejected_by_name_or_runs(config, test_verdicts, ("spring_mass", "crane"))
