"""The FMUs (the Python flavour; both flavours where a test takes `either_fmus`).
FMU state: get/set and serialise, pending valve switches, foreign states refused."""

import math

import numpy as np
from drivers import sine_drive

from cosim.fmu.hosting import RIG, STRUT, FmuInstance


def test_state_round_trip_covers_pending_valve_switches(built_fmus):
    spring = lambda k: 1 if k >= 200 else 0  # noqa: E731 - commanded at 0.2 s, lands ~0.085 s later
    with FmuInstance(built_fmus[STRUT]) as fmu, FmuInstance(built_fmus[STRUT], "other") as other:
        fmu.initialize(0.0)
        sine_drive(fmu, 210, spring=spring)
        assert fmu.get("spring_state") == 0  # the switch is still pending
        state = fmu.get_state()
        first = sine_drive(fmu, 150, k0=210, spring=lambda k: 1)
        assert first[-1, -1] == 1  # ... and it landed during the run
        fmu.set_state(state)
        again = sine_drive(fmu, 150, k0=210, spring=lambda k: 1)
        np.testing.assert_array_equal(again, first)
        # Serialised, then restored into another instance.
        data = fmu.serialize_state(state)
        other.initialize(0.0)
        other.set_state(other.deserialize_state(data))
        np.testing.assert_array_equal(sine_drive(other, 150, k0=210, spring=lambda k: 1), first)
        fmu.free_state(state)


def test_an_unreadable_or_foreign_state_is_refused_and_the_instance_keeps_its_own(built_fmus):
    with FmuInstance(built_fmus[STRUT]) as reference:
        reference.initialize(0.0)
        expected = sine_drive(reference, 60)
    with FmuInstance(built_fmus[STRUT]) as fmu, FmuInstance(built_fmus[RIG]) as rig:
        fmu.initialize(0.0)
        rig.initialize(0.0)
        before = sine_drive(fmu, 30)
        fmu.set_state(fmu.deserialize_state(b"not a state"))
        fmu.set_state(fmu.deserialize_state(rig.serialize_state(rig.get_state())))
        assert sum("setFMUstate" in m and "keeps the state it had" in m for m in fmu.messages) == 2, fmu.messages
        assert any("cannot read the serialised FMU state" in m for m in fmu.messages)
        after = sine_drive(fmu, 30, k0=30)
        np.testing.assert_array_equal(np.vstack([before, after]), expected)


def test_rig_state_round_trip_includes_its_force_extrapolation(either_fmus):
    def run(rig, k0, n):
        out = []
        for k in range(k0, k0 + n):
            rig.set(F_strut=31254.66 + 500.0 * math.sin(0.01 * k**1.5), z_road=1e-4 * k, v_road=0.1)
            rig.do_step(k * 1e-3, 1e-3)
            out.append((rig.get("z_body"), rig.get("a_body"), rig.get("x")))
        return np.array(out)

    with FmuInstance(either_fmus[RIG]) as rig:
        rig.initialize(0.0)
        run(rig, 0, 50)
        state = rig.get_state()
        first = run(rig, 50, 50)
        rig.set_state(state)
        np.testing.assert_array_equal(run(rig, 50, 50), first)


