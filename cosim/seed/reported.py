"""What the seed (Giliomee 2005) reports, as data: the numbers its text gives, each with its place.

The seed's figures did not survive; these are the results stated in its prose. ``reference_data/
seed_results.csv`` is written from this table (``reference_data/regenerate.py``) and a test
keeps the two equal. ``strut-cosim demo`` puts each beside what the model gives.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields


@dataclass(frozen=True)
class SeedResult:
    id: str
    test: str
    configuration: str   # spring / damper setting, as the seed names it
    quantity: str
    value: float | None  # the number the seed gives (None where it states a finding, not a number)
    unit: str
    statement: str       # the seed's words
    source: str          # section, figure or table


SEED_RESULTS: tuple[SeedResult, ...] = (
    SeedResult("step_fn_spring_on", "43 mm step, SDOF rig", "spring on", "natural frequency", 1.5, "Hz",
               "an effective natural frequency of approximately 1,5Hz", "section 4.6.1, Figure 4-12"),
    SeedResult("step_fn_spring_off", "43 mm step, SDOF rig", "spring off", "natural frequency", 1.0, "Hz",
               "the natural frequency is in the region of 1Hz", "section 4.6.1, Figure 4-12"),
    SeedResult("step_damper_off_underdamped", "43 mm step, SDOF rig", "damper off", "damping", None, "",
               "the two cases where the damper is in the off state indicates that the system is under damped",
               "section 4.6.1, Figure 4-12"),
    SeedResult("step_damper_on_one_cycle", "43 mm step, SDOF rig", "damper on", "damping", None, "",
               "for the damper on state, the motion is damped out within one cycle", "section 4.6.1, Figure 4-12"),
    SeedResult("belgian_rms_spring_off_damper_on", "Belgian paving, 25 km/h", "spring off, damper on",
               "RMS body acceleration", 0.72, "m/s2", "The RMS acceleration for the spring off state is 0.72m/s^2",
               "section 4.6.2, Figure 4-13"),
    SeedResult("belgian_rms_spring_on_damper_on", "Belgian paving, 25 km/h", "spring on, damper on",
               "RMS body acceleration", 1.36, "m/s2", "and for the on state 1.36m/s^2", "section 4.6.2, Figure 4-13"),
    SeedResult("belgian_spring_improvement", "Belgian paving, 25 km/h", "spring off vs on, damper on",
               "RMS body acceleration reduction", 47.0, "%", "An improvement of 47% was therefore achieved",
               "section 4.6.2, Figure 4-13"),
    SeedResult("belgian_rms_damper_on_spring_off", "Belgian paving, 25 km/h", "spring off, damper on",
               "RMS body acceleration", 1.48, "m/s2", "The RMS acceleration for the passive on state is 1,48m/s^2",
               "section 4.6.2, Figure 4-14"),
    SeedResult("belgian_rms_karnopp_spring_off", "Belgian paving, 25 km/h", "spring off, damper Karnopp",
               "RMS body acceleration", 0.83, "m/s2", "and for the semi-active case 0,83m/s^2",
               "section 4.6.2, Figure 4-14"),
    SeedResult("belgian_karnopp_improvement", "Belgian paving, 25 km/h", "damper Karnopp vs on, spring off",
               "RMS body acceleration reduction", 44.0, "%",
               "An improvement of 44%, in vertical acceleration levels was therefore achieved",
               "section 4.6.2, Figure 4-14"),
    SeedResult("sweep_resonance_band", "sine sweep, 15 mm, 0.1-15 Hz, 78 s", "all configurations",
               "resonance frequency", None, "Hz", "all the configurations show a resonance between 1Hz and 2Hz",
               "section 4.6.3, Figure 4-15"),
    SeedResult("sweep_best_isolation", "sine sweep, 15 mm, 0.1-15 Hz, 78 s", "spring off, damper off",
               "transmissibility above resonance", None, "",
               "the spring off damper off configuration offers the best vibration isolation at higher frequencies",
               "section 4.6.3, Figure 4-15"),
    SeedResult("sweep_spring_on_damper_off_abort", "sine sweep, 15 mm, 0.1-15 Hz, 78 s", "spring on, damper off",
               "resonance", None, "", "resulted in severe resonance, which caused the test to abort due to high "
               "actuator force", "section 4.6.3, Figure D-24"),
    SeedResult("ride_height_raise", "Belgian paving, 20 km/h", "spring height adjustment, damper off",
               "ride height increase within 20 s", 25.0, "mm",
               "The vehicle ride height was increased by 25mm within a period of 20 seconds",
               "section 4.6.4, Figure 4-16"),
    SeedResult("thermal_hysteresis", "real-gas spring, sine 10-30 mm", "characterisation", "hysteresis loop",
               None, "", "the hysteresis loop is only really visible for an excitation frequency of 0.25Hz",
               "section 3.4, Table 3-1"),
    SeedResult("polytropic_exponent_range", "real-gas spring, sine 10-30 mm, 0.25-4 Hz", "characterisation",
               "polytropic exponent", None, "", "Figure 3-13: polytropic exponent as a function of excitation "
               "frequency and amplitude (about 1.5 to 1.63; Table 3-1 labels n = 1.518 to 1.629)",
               "section 3.4, Figure 3-13, Table 3-1"),
    SeedResult("anelastic_match", "real gas against anelastic model, sine 10-30 mm, 0.25-4 Hz", "characterisation",
               "force-displacement loop", None, "", "the anelastic model was able to match the real gas thermal time "
               "constant model predictions for steady state conditions at higher excitation frequencies",
               "chapter 6 conclusions; section 3.4, Table 3-1"),
    SeedResult("cpu_time", "full SDOF model", "", "CPU time per 10 s simulated", 450.0, "s",
               "The CPU times for the full SDOF model were between 5 and 10 minutes for approximately 10s of real "
               "time input (333 MHz Pentium II)", "section 3.5"),
)

COLUMNS = tuple(f.name for f in fields(SeedResult))


def by_id(result_id: str) -> SeedResult:
    for result in SEED_RESULTS:
        if result.id == result_id:
            return result
    raise KeyError(f"no seed result {result_id!r}; known: {[r.id for r in SEED_RESULTS]}")


def seed_results_frame():
    import pandas as pd  # noqa: PLC0415

    return pd.DataFrame([asdict(r) for r in SEED_RESULTS], columns=list(COLUMNS))
