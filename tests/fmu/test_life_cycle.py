"""The FMUs (the Python flavour; both flavours where a test takes `either_fmus`).
Life cycle: reset, independent instances, instantiate/free cycles,
the slave namespace's reference count."""

import math
import os
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from drivers import sine_drive
from hosting import EMIT, host_result

from cosim.fmu.hosting import RIG, STRUT, FmuError, FmuInstance

ROOT = Path(__file__).resolve().parents[2]


def test_reset_gives_a_fresh_instance(either_fmus):
    with FmuInstance(either_fmus[STRUT]) as fresh:
        fresh.initialize(0.0)
        expected = sine_drive(fresh, 100)
    with FmuInstance(either_fmus[STRUT]) as fmu:
        fmu.initialize(0.0, p_static=7e6, spring_cmd_start=1)
        sine_drive(fmu, 100)
        fmu.reset()
        fmu.initialize(0.0)
        np.testing.assert_array_equal(sine_drive(fmu, 100), expected)
        fmu.reset()
        with pytest.raises(FmuError):
            fmu.initialize(0.0, p_static=-1.0)
        fmu.reset()  # out of the error state
        fmu.initialize(0.0)
        np.testing.assert_array_equal(sine_drive(fmu, 100), expected)


def test_two_instances_in_one_process_are_independent(either_fmus):
    solo = {}
    for amplitude in (0.01, 0.03):
        with FmuInstance(either_fmus[STRUT]) as fmu:
            fmu.initialize(0.0)
            solo[amplitude] = sine_drive(fmu, 200, amplitude=amplitude)
    with FmuInstance(either_fmus[STRUT], "a") as a, FmuInstance(either_fmus[STRUT], "b") as b:
        a.initialize(0.0)
        b.initialize(0.0)
        rows_a, rows_b = [], []
        for k in range(200):  # interleaved, one step each
            rows_a.append(sine_drive(a, 1, amplitude=0.01, k0=k)[0])
            rows_b.append(sine_drive(b, 1, amplitude=0.03, k0=k)[0])
        np.testing.assert_array_equal(np.array(rows_a), solo[0.01])
        np.testing.assert_array_equal(np.array(rows_b), solo[0.03])


def test_a_hundred_instantiate_free_cycles_run_clean(built_fmus):
    forces = []
    for cycle in range(100):
        with FmuInstance(built_fmus[STRUT], f"cycle{cycle}") as fmu:
            fmu.initialize(0.0)
            forces.append(sine_drive(fmu, 3)[-1, 0])
            assert fmu.messages == []
    assert len(set(forces)) == 1 and math.isfinite(forces[0])


def test_slave_namespace_reference_count_stays_true_through_instantiations_and_teardown(built_fmus):
    """pythonfmu 0.7 releases a reference to the slave script's namespace at every instantiation
    that it never took; the scripts give it one back. The count must neither drift with the number
    of instantiations nor collapse when interpreter teardown replaces the namespace's values with
    None (the first fix held the references in a list, whose release at exit freed the namespace
    while in use: a heap-corruption abort at exit). Run in a child: the teardown destroys the module."""
    script = textwrap.dedent(f"""
        import sys
        sys.path[:0] = {[str(ROOT), str(ROOT / "fmu_src")]!r}
        from cosim.fmu.hosting import FmuInstance
        counts = []
        for cycle in range(15):
            with FmuInstance({str(built_fmus[RIG])!r}) as rig, FmuInstance({str(built_fmus[STRUT])!r}) as strut:
                rig.initialize(0.0)
                strut.initialize(0.0)
                strut.fmu.reset()
            names = sorted(k for k in sys.modules
                           if k.startswith(("hydropneumatic_strut_slave", "sprung_mass_rig_slave")))
            counts.append([sys.getrefcount(sys.modules[k].__dict__) for k in names])
        assert len(names) == 2 and all(c == counts[0] for c in counts), counts
        for name in names:
            namespace = sys.modules[name].__dict__
            before = sys.getrefcount(namespace)
            for key in list(namespace):  # what the interpreter's teardown does to a module
                namespace[key] = None
            assert sys.getrefcount(namespace) == before, (name, before, sys.getrefcount(namespace))
        emit({{"balanced": counts[-1]}})
    """)
    result = host_result([sys.executable, "-c", EMIT + script], env={**os.environ, "PYTHONMALLOC": "debug"})
    assert len(result["balanced"]) == 2


