"""The seed's questions at scale, for ``strut-cosim demo --studies``: four sweeps on local workers.

- ``seed-ride-height``: the ride-height raise of both laws (and the passive reference) over 50
  Belgian-paving roads at 20 km/h;
- ``seed-karnopp-contrast``: Karnopp's gain over the hard damper against the damper's
  soft-to-hard contrast (the hard curve ``D_off + c (D_on - D_off)``, c = 1 the built-in one);
- ``seed-karnopp-soft``: the same gain against the soft table's scale instead, compression and
  rebound apart (``damper_scale_soft_compression`` x ``damper_scale_soft_rebound``);
- ``seed-step-tau``: the 43 mm step's natural frequency against ``tau_thermal``, spring soft and
  stiff (what heat exchange would make the stiff spring the seed's 1.5 Hz).

The specs are written here as TOML (docs/studies.md) and run with :func:`cosim.studies.sweep.run_sweep`;
:func:`run_seed_studies` returns each study's results table, which :mod:`cosim.seed.reproduce` reads.
"""

from __future__ import annotations

from pathlib import Path

from cosim.common.executors import ExecutorSpec
from cosim.common.files import atomic_path, writable_folder
from cosim.fmu.build import DEFAULT_OUT
from cosim.studies.sweep import run_sweep

RIDE_HEIGHT_ROADS = 50
SPECS = {
    "seed-ride-height": f"""
[study]
name = "seed-ride-height"
description = "ride-height raise of both laws over {RIDE_HEIGHT_ROADS} Belgian-paving roads at 20 km/h, damper soft"
seed = 2005
realisations = {RIDE_HEIGHT_ROADS}
metrics = ["ride_height_m", "rms_a_body"]

[run]
protocol = "belgian"
speed_kmh = 20.0
h = 0.002

[[configurations]]
label = "height law"
spring = "ride-height"
damper = "off"

[[configurations]]
label = "pressure law"
spring = "ride-height-pressure"
damper = "off"

[[configurations]]
label = "passive soft"
spring = "off"
damper = "off"
""",
    "seed-karnopp-contrast": """
[study]
name = "seed-karnopp-contrast"
description = "Karnopp gain over the hard damper against the soft-to-hard contrast, Belgian paving at 25 km/h"
seed = 1989
realisations = 8
metrics = ["rms_a_body"]
baseline = "damper hard"

[run]
protocol = "belgian"
speed_kmh = 25.0
h = 0.002

[[configurations]]
label = "damper hard"
spring = "off"
damper = "on"

[[configurations]]
label = "Karnopp"
spring = "off"
damper = "karnopp"

[vary.damper_contrast]
values = [1.0, 1.5, 2.0, 3.0, 4.0]
""",
    # The soft table scaled instead of the hard one (the strut's damper_scale_soft_* factors), with
    # the measured valve delays (the defaults): the same roads as seed-karnopp-contrast (seed 1989).
    "seed-karnopp-soft": """
[study]
name = "seed-karnopp-soft"
description = "Karnopp gain over the hard damper against the soft table's scale, compression x rebound, 25 km/h"
seed = 1989
realisations = 8
metrics = ["rms_a_body"]
baseline = "damper hard"

[run]
protocol = "belgian"
speed_kmh = 25.0
h = 0.002

[[configurations]]
label = "damper hard"
spring = "off"
damper = "on"

[[configurations]]
label = "Karnopp"
spring = "off"
damper = "karnopp"

[vary.damper_scale_soft_compression]
values = [1.0, 0.5, 0.25]

[vary.damper_scale_soft_rebound]
values = [1.0, 0.5, 0.25]
""",
    "seed-step-tau": """
[study]
name = "seed-step-tau"
description = "43 mm step natural frequency against tau_thermal, spring soft and stiff, damper soft"
metrics = ["natural_frequency_Hz", "damping_ratio"]

[run]
protocol = "step-43"

[[configurations]]
label = "spring soft"
spring = "off"
damper = "off"

[[configurations]]
label = "spring stiff"
spring = "on"
damper = "off"

[vary.tau_thermal]
low = 0.02
high = 30.0
count = 12
log = true
""",
}


def run_seed_studies(out: Path | str, jobs: int = 2, fmu_dir: Path = DEFAULT_OUT, flavour: str = "native",
                     progress: bool = False) -> dict:
    """Run the three studies under ``<out>/studies/`` on ``jobs`` local processes (resumable: a
    re-run reuses the finished cases); returns each study's results table by name."""
    folder = writable_folder(Path(out) / "studies")
    tables = {}
    for name, text in SPECS.items():
        spec = folder / f"{name}.toml"
        with atomic_path(spec) as partial:
            partial.write_text(text.lstrip(), encoding="utf-8")
        outcome = run_sweep(spec, folder, ExecutorSpec("local", jobs), fmu_dir, flavour, progress, plot=False)
        tables[name] = outcome.results
    return tables
