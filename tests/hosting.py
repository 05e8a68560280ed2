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
import textwrap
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


# Random sets (NaN, inf, huge, out of range), steps (bad sizes), state restores and resets on one FMU,
# for a child process: argv FMU path and seed; prints RESULT {"refused": n} or {"non_finite": ...}.
FUZZ_SCRIPT = textwrap.dedent("""
    import math, random, sys
    from cosim.fmu.hosting import FmuError, FmuInstance
    path, seed = sys.argv[1], int(sys.argv[2])
    rng = random.Random(seed)
    values = [0.0, 0.01, -0.05, 0.2, -0.2, 1e300, -1e300, float("nan"), float("inf"), 5.0, -3.0, 3e4]
    fmu = FmuInstance(path, "fuzz")
    variables = fmu.md.modelVariables
    reals = [v.name for v in variables if v.type == "Real" and v.causality in ("input", "parameter")]
    integers = [v.name for v in variables if v.type == "Integer" and v.causality in ("input", "parameter")]
    strings = [v.name for v in variables if v.type == "String"]
    outputs = [v.name for v in variables if v.causality == "output"]
    fmu.initialize(0.0)
    t, h, states, failures = 0.0, 1e-3, [], 0
    for op in range(1500):
        kind = rng.random()
        try:
            if kind < 0.35:
                fmu.set(**{rng.choice(reals): rng.choice(values)})
            elif kind < 0.45 and integers:
                fmu.set(**{rng.choice(integers): rng.choice([0, 1, 2, -1])})
            elif kind < 0.47 and strings:
                fmu.set(**{rng.choice(strings): rng.choice(["bwr", "ideal", "nonsense", ""])})
            elif kind < 0.75:
                fmu.do_step(t, rng.choice([h, h, 2 * h, 0.0, -h, float("nan")]))
                t += h
            elif kind < 0.82:
                states.append(fmu.get_state())
            elif kind < 0.86 and states:
                fmu.set_state(rng.choice(states))
            elif kind < 0.88:
                fmu.set_state(fmu.deserialize_state(fmu.serialize_state(fmu.get_state())))
            elif kind < 0.90:
                fmu.reset()
                states = []
                fmu.initialize(0.0, **({reals[-1]: float("nan")} if rng.random() < 0.3 else {}))
        except FmuError:
            failures += 1
        for name in outputs:
            value = fmu.get(name)
            if not math.isfinite(value):
                emit({"non_finite": f"{name} = {value} after operation {op}"}, skip_teardown=True)
    fmu.free()
    emit({"refused": failures})
""")
