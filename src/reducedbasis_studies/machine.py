"""The machine a benchmark ran on, recorded next to its numbers.

Wall times mean little without the machine: :func:`machine_info` gives the
CPU model, the number of logical cores, the BLAS library numpy and scipy use
(through threadpoolctl, which reads it from the loaded shared libraries) and
its thread count; :func:`with_machine` appends them as constant columns
``machine_cpu, machine_cores, machine_blas, machine_blas_threads`` to a
benchmark table.
"""

from __future__ import annotations

import os
import platform
from pathlib import Path

import pandas as pd
import scipy.linalg  # noqa: F401  (loads scipy's BLAS, so threadpoolctl sees it)
from threadpoolctl import threadpool_info

__all__ = ["MACHINE_COLUMNS", "machine_info", "with_machine"]

#: The columns :func:`with_machine` appends.
MACHINE_COLUMNS = ["machine_cpu", "machine_cores", "machine_blas", "machine_blas_threads"]


def _cpu_model() -> str:
    """The CPU model name (``/proc/cpuinfo`` on Linux, else what ``platform`` knows)."""
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.is_file():
        for line in cpuinfo.read_text(errors="replace").splitlines():
            if line.lower().startswith("model name") and ":" in line:
                return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine() or "unknown"


def machine_info() -> dict[str, object]:
    """CPU model, logical cores, BLAS (``internal_api version``) and its thread count.

    Examples
    --------
    >>> sorted(machine_info()) == sorted(MACHINE_COLUMNS)
    True
    """
    blas = [entry for entry in threadpool_info() if entry.get("user_api") == "blas"]
    first = blas[0] if blas else {}
    name = " ".join(str(part) for part in (first.get("internal_api"), first.get("version")) if part) or "unknown"
    return {"machine_cpu": _cpu_model(), "machine_cores": int(os.cpu_count() or 0), "machine_blas": name,
            "machine_blas_threads": int(first.get("num_threads", 0) or 0)}


def with_machine(table: pd.DataFrame, info: dict[str, object] | None = None) -> pd.DataFrame:
    """``table`` with the :data:`MACHINE_COLUMNS` appended (the same value in every row)."""
    info = machine_info() if info is None else info
    return table.assign(**{column: info[column] for column in MACHINE_COLUMNS})
