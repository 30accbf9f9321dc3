"""Robustness survey: configurations drawn from the schema, rejected by name or run to complete outputs.

Draws ``examples`` configurations near ``config/test.yaml`` with the
strategy of ``tests/config_draws.py`` (the property test's), validates each
with :func:`reducedbasis_studies.config.validate_config` and runs the rules
of every accepted one in this process (the chain's rules, and with
``--crane`` the crane's rules and the readings study too). Each draw ends
in one of: ``rejected`` (a ``ValueError`` naming one of the configuration's
keys), ``ran`` (every declared output written, data finite), or a failure
(``unnamed``: a rejection naming no key; ``incomplete``: outputs missing;
``crashed``: any other exception). The table has one row per outcome and
key, with its count, one example message and, for a failure, the sections
of its first configuration that differ from ``config/test.yaml``; the
user guide (docs/usage.md) quotes it.

Usage: python benchmarks/config_robustness.py [output.csv] [examples] [--crane]   (examples: 200)
"""

from __future__ import annotations

import json
import shutil
import sys
import tempfile
import traceback
from collections import Counter
from pathlib import Path

import pandas as pd
from hypothesis import HealthCheck, Phase, given, seed, settings

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from config_draws import ALL_SECTIONS, CHAIN_SECTIONS, drawn_configs, judge, load_test_config, readings_verdicts  # noqa: E402
from reducedbasis.io import write_csv  # noqa: E402
from reducedbasis_studies.machine import with_machine  # noqa: E402


def survey(examples: int, crane: bool, workdir: Path) -> pd.DataFrame:
    sections = ALL_SECTIONS if crane else CHAIN_SECTIONS
    studies = ("spring_mass", "crane") if crane else ("spring_mass",)
    counts: Counter = Counter()
    messages: dict[tuple[str, str], str] = {}
    verdicts: list[Path] = []

    def test_verdicts() -> Path:
        if not verdicts:  # the readings study on config/test.yaml, for draws whose figures take the paper reading
            verdicts.append(readings_verdicts(workdir / "readings"))
        return verdicts[0]

    base = load_test_config()
    drawn_sections: dict[tuple[str, str], str] = {}

    def record(outcome: str, key: str, message: str, config=None) -> None:
        counts[(outcome, key)] += 1
        messages.setdefault((outcome, key), (message.splitlines() or [""])[0][:200])
        if config is not None and outcome in ("crashed", "incomplete", "unnamed"):
            drawn_sections.setdefault((outcome, key), json.dumps(
                {name: section for name, section in config.items() if section != base[name]}, default=str))

    @seed(20261218)
    @settings(max_examples=examples, deadline=None, database=None, phases=[Phase.generate],
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
    @given(config=drawn_configs(sections))
    def draw(config):
        try:
            outcome, key, message = judge(config, test_verdicts, studies)
        except Exception:  # noqa: BLE001 - every other exception is what this survey counts
            outcome, key, message = "crashed", "", traceback.format_exc().strip().splitlines()[-1]
        record(outcome, key, message, config)

    draw()
    rows = [{"outcome": outcome, "key": key, "count": count, "example": messages[(outcome, key)],
             "drawn": drawn_sections.get((outcome, key), "")}
            for (outcome, key), count in sorted(counts.items(), key=lambda item: (item[0][0], -item[1]))]
    return pd.DataFrame(rows).assign(examples=examples, sections=" ".join(sections))


def main(argv: list[str]) -> None:
    crane = "--crane" in argv
    arguments = [argument for argument in argv if argument != "--crane"]
    out = arguments[0] if arguments else "config_robustness.csv"
    examples = int(arguments[1]) if len(arguments) > 1 else 200
    workdir = Path(tempfile.mkdtemp(prefix="config-robustness-"))
    try:
        table = survey(examples, crane, workdir)
    finally:
        shutil.rmtree(workdir)
    write_csv(with_machine(table), out)
    summary = table.groupby("outcome")["count"].sum()
    print(f"{examples} drawn: " + ", ".join(f"{outcome} {count}" for outcome, count in summary.items()))


if __name__ == "__main__":
    main(sys.argv[1:])
