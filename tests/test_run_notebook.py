"""workflow/scripts/run_notebook.py starts another kernel when one dies at start, and only then."""

import sys

import pytest

from script_modules import load_script

script = load_script("workflow/scripts/run_notebook.py", "run_notebook_script")


def _execution(failures: list[Exception]):
    """A stand-in for papermill's run: raises ``failures`` in turn, records the input it read each time."""
    read: list[str] = []

    def execute():
        read.append(sys.stdin.read())
        if failures:
            raise failures.pop(0)

    return execute, read


def test_a_kernel_that_dies_at_start_is_started_again_on_the_whole_input(monkeypatch):
    monkeypatch.setattr(sys, "stdin", sys.stdin)
    execute, read = _execution([RuntimeError(script.KERNEL_START_FAILURE)])
    script.execute_with_kernel_retries(execute, "the notebook")
    assert read == ["the notebook", "the notebook"]


def test_any_other_failure_is_raised_at_once(monkeypatch):
    monkeypatch.setattr(sys, "stdin", sys.stdin)
    execute, read = _execution([RuntimeError("a cell failed")])
    with pytest.raises(RuntimeError, match="a cell failed"):
        script.execute_with_kernel_retries(execute, "the notebook")
    assert len(read) == 1


def test_kernels_that_keep_dying_are_given_up_after_the_last_start(monkeypatch):
    monkeypatch.setattr(sys, "stdin", sys.stdin)
    execute, read = _execution([RuntimeError(script.KERNEL_START_FAILURE)] * 5)
    with pytest.raises(RuntimeError, match=script.KERNEL_START_FAILURE):
        script.execute_with_kernel_retries(execute, "the notebook")
    assert len(read) == script.KERNEL_STARTS
