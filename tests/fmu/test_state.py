"""The FMUs (the Python flavour; both flavours where a test takes `either_fmus`).
FMU state: get/set and serialise, pending valve switches, foreign states refused."""

import math

import numpy as np
from drivers import sine_drive

from cosim.fmu.hosting import RIG, STRUT, FmuError, FmuInstance


def test_state_round_trip_covers_pending_valve_switches(either_fmus):
    spring = lambda k: 1 if k >= 200 else 0  # noqa: E731 - commanded at 0.2 s, lands ~0.085 s later
    with FmuInstance(either_fmus[STRUT]) as fmu, FmuInstance(either_fmus[STRUT], "other") as other:
        fmu.initialize(0.0)
        sine_drive(fmu, 210, spring=spring)
        assert fmu.get("spring_state") == 0  # the switch is still pending
        state = fmu.get_state()
        first = sine_drive(fmu, 150, k0=210, spring=lambda k: 1)
        assert first[-1, -1] == 1  # ... and it landed during the run
        fmu.set_state(state)
        again = sine_drive(fmu, 150, k0=210, spring=lambda k: 1)
        np.testing.assert_array_equal(again, first)
        # Serialised, then restored into another instance of other parameters: the state brings its own.
        data = fmu.serialize_state(state)
        other.initialize(0.0, p_static=8e6)
        other.set_state(other.deserialize_state(data))
        np.testing.assert_array_equal(sine_drive(other, 150, k0=210, spring=lambda k: 1), first)
        fmu.free_state(state)


def _restore(fmu: FmuInstance, data: bytes) -> str:
    """Restore a serialised state; the message it was refused with. The native flavour refuses a bad
    one at fmi2DeSerializeFMUstate, the Python one (pythonfmu defers the reading) at fmi2SetFMUstate."""
    try:
        fmu.set_state(fmu.deserialize_state(data))
    except FmuError as refused:
        return str(refused)
    assert "keeps the state it had" in fmu.messages[-1], fmu.messages[-2:]
    return " ".join(fmu.messages[-2:])


def test_an_unreadable_or_foreign_state_is_refused_and_the_instance_keeps_its_own(either_fmus, either_flavour):
    with FmuInstance(either_fmus[STRUT]) as reference:
        reference.initialize(0.0)
        expected = sine_drive(reference, 60)
    with FmuInstance(either_fmus[STRUT]) as fmu, FmuInstance(either_fmus[RIG]) as rig:
        fmu.initialize(0.0)
        rig.initialize(0.0)
        before = sine_drive(fmu, 30)
        good = fmu.serialize_state(fmu.get_state())
        unreadable = _restore(fmu, b"not a state at all, not at all")
        foreign = _restore(fmu, rig.serialize_state(rig.get_state()))
        if either_flavour == "native":
            assert "no native FMU state" in unreadable and "belongs to the FMU with GUID" in foreign
            damaged = good[:-9] + bytes([good[-9] ^ 1]) + good[-8:]
            assert "checksum" in _restore(fmu, damaged)
        else:
            assert "cannot read the serialised FMU state" in unreadable and "keeps the state it had" in foreign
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


