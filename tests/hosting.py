"""Run a script that hosts FMUs in a child process, and judge it by what it printed.

A Python process that has hosted pythonfmu FMUs can abort while the interpreter tears down,
after the script has finished and printed its results (pythonfmu issue #228; measured: about 1 run
in 8). A test that judged the child by its exit code would then pass or fail on chance. So each
child prints its result as one line ``RESULT <json>`` and flushes it; a test asserts on that
result, and an abort after it is reported as a warning (``TeardownAbort``), never as the verdict.
A child that dies before printing its result fails the test, with its output.
"""

from __future__ import annotations

import json
import subprocess
import warnings

MARKER = "RESULT "

# The lines a child script ends with: print the result, then leave through the same exit the
# console script takes when asked (``skip_teardown``).
EMIT = """
def emit(result, skip_teardown=False):
    import json, os, sys
    print("RESULT " + json.dumps(result), flush=True)
    sys.stderr.flush()
    if skip_teardown:
        os._exit(0)
"""


class TeardownAbort(UserWarning):
    """A child process aborted at interpreter exit after printing its result."""


def host_result(command: list[str], timeout: float = 300, **kwargs) -> dict:
    """Run ``command``; return the JSON it printed after ``RESULT``, or fail with its output."""
    run = subprocess.run(command, capture_output=True, text=True, timeout=timeout, **kwargs)
    lines = [line for line in run.stdout.splitlines() if line.startswith(MARKER)]
    assert lines, (f"the host printed no result (exit code {run.returncode}):\n"
                   f"{run.stdout[-2000:]}\n{run.stderr[-2000:]}")
    result = json.loads(lines[-1][len(MARKER):])
    result["_stdout"] = run.stdout
    if run.returncode != 0:
        warnings.warn(TeardownAbort(
            f"{command[1] if len(command) > 1 else command[0]}: exit code {run.returncode} after printing "
            f"its result (interpreter teardown); stderr tail: {run.stderr[-300:]!r}"), stacklevel=2)
    return result
