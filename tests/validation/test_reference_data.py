"""``reference_data/``: the seed's programme as traces, its reported results as a table, and the
regression cases' labels (reference outputs, simulated, with the version and the script that made them)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from cosim.validation import programme
from cosim.seed.reported import SEED_RESULTS, seed_results_frame
from cosim.harness.traces import load_trace
from cosim.inputs.protocols import protocol as named_protocol

FOLDER = Path(__file__).resolve().parents[2] / "reference_data"


def test_seed_results_table_is_the_one_in_the_code_and_every_row_has_its_source():
    on_disk = pd.read_csv(FOLDER / "seed_results.csv", dtype=str, keep_default_na=False)
    expected = seed_results_frame().astype(object).where(seed_results_frame().notna(), "").astype(str)
    assert on_disk.to_dict("records") == expected.to_dict("records")
    assert all(r.source for r in SEED_RESULTS) and len({r.id for r in SEED_RESULTS}) == len(SEED_RESULTS)
    # The numbers the issue names, as the seed's text gives them.
    values = {r.id: r.value for r in SEED_RESULTS}
    assert (values["belgian_spring_improvement"], values["belgian_karnopp_improvement"]) == (47.0, 44.0)
    assert (values["belgian_rms_spring_off_damper_on"], values["belgian_rms_spring_on_damper_on"]) == (0.72, 1.36)
    assert values["ride_height_raise"] == 25.0 and values["step_fn_spring_on"] == 1.5


def test_programme_index_lists_every_case_and_each_file_exists():
    index = pd.read_csv(FOLDER / "programme.csv")
    assert list(index["file"]) == [f"{c.name}.csv.gz" for c in programme.CASES]
    for name in index["file"]:
        assert (FOLDER / "cases" / name).exists(), name
    # The seed's configuration tables are all there: Table 5-1 (10), Table D-3 (8), Table D-1 + E-15 (8).
    assert sorted(index.loc[index["protocol"] == "belgian-25", "configuration"].astype(int)) == list(range(1, 11))
    assert (index["protocol"] == "sweep").sum() == 8 and (index["protocol"] == "step-30").sum() == 8
    assert {"workspace-0.001", "workspace-0.01", "workspace-0.1", "step-43", "step-60", "belgian-20"} <= \
        set(index["protocol"])


@pytest.mark.parametrize("spec", programme.CASES, ids=[c.name for c in programme.CASES])
def test_every_case_is_labelled_reference_with_version_script_and_tolerances(spec):
    trace = load_trace(FOLDER / "cases" / f"{spec.name}.csv.gz")
    side = trace.sidecar
    assert side["provenance"]["kind"] == "reference" and "NOT measured" in side["provenance"]["note"]
    assert side["provenance"]["version"] and side["provenance"]["script"] == "reference_data/regenerate.py"
    assert side["provenance"]["inputs"]["protocol"] == spec.protocol and side["provenance"]["seed_source"]
    assert side["rig"]["mode"] == spec.mode and side["rig"]["h"] == spec.h
    assert side["rig"]["preset"] == named_protocol(spec.protocol).preset
    inputs = ("z_road", "v_road") if spec.mode == "sdof" else ("x", "v")
    assert set(inputs + ("spring_cmd", "damper_cmd")) <= set(trace.columns)
    outputs = programme.REFERENCE_OUTPUTS[spec.mode]
    assert set(side["tolerances"]["signals"]) == set(outputs)
    assert side["tolerances"]["window"] == [trace.frame["time"].iloc[0], trace.frame["time"].iloc[-1]]
    for name in outputs:
        assert {"abs", "rel", "time"} <= set(side["tolerances"]["signals"][name])
    frame = trace.frame
    assert np.allclose(np.diff(frame["time"]), spec.dt)
    # Fixed settings are constant valve signals; a law's signals switch.
    for valve, setting in (("spring_cmd", spec.spring), ("damper_cmd", spec.damper)):
        if setting in ("off", "on"):
            assert (frame[valve] == {"off": 0, "on": 1}[setting]).all()
        else:
            assert frame[valve].nunique() == 2, f"{valve} of {spec.name} never switches"


def test_inputs_are_the_protocols_signals():
    # The stored inputs of a step are the protocol's actuator step, sampled.
    from cosim.inputs.protocols import protocol

    trace = load_trace(FOLDER / "cases" / "step-30_spring-off_damper-off.csv.gz")
    t = trace.frame["time"].to_numpy()
    d, v = protocol("step-30").motion.on_grid(t)
    assert np.allclose(trace.frame["z_road"], d, rtol=1e-6, atol=1e-9)
    assert np.allclose(trace.frame["v_road"], v, rtol=1e-6, atol=1e-9)
