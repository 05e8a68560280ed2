"""The C physics' parameter table and defaults are generated from the Python metadata
(cosim/fmu/parameter_codegen.py): the committed header is what the generator writes, and the C
compiled from it holds the Python defaults and ranges to the bit."""

import shutil
import subprocess
from dataclasses import fields

import pytest
from strut_physics import QuarterCarParameters, RigParameters, StrutParameters

from cosim.fmu import parameter_codegen

PHYSICS = parameter_codegen.HEADER.parent
CC = shutil.which("cc")

DUMP = r"""
#include <stdio.h>
#define G "\t%.17g"
#include "parameters.h"
#include "rig.h"
#include "quarter_car.h"
int main(void)
{
    StrutParameters s;
    RigParameters r;
    QuarterCarParameters q;
    size_t i;
    strut_parameters_default(&s);
    rig_parameters_default(&r);
    quarter_car_parameters_default(&q);
    for (i = 0; i < STRUT_PARAMETER_COUNT; i++) {
        const StrutParameterInfo *f = &STRUT_PARAMETER_INFO[i];
        const char *member = (const char *)&s + f->offset;
        printf("%s\t%d\t%s" G G "\t%d\t%s\t", f->name, (int)f->kind, f->unit, f->min, f->max, f->low_open,
               f->description);
        if (f->kind == PARAM_REAL) printf("%.17g\n", *(const double *)member);
        else if (f->kind == PARAM_STR) printf("%s\n", *(const char *const *)member);
        else printf("%d\n", *(const int *)member);
    }
    printf("rig" G G "\t%d" G G G G "\n", r.m, r.g, r.F_static_set, r.F_bearing, r.v_bearing, r.tau_actuator,
           r.F_actuator_max);
    printf("quarter_car" G G G G G "\t%d" G "\n", q.m_body, q.m_wheel, q.k_tyre, q.c_tyre, q.g, q.F_static_set,
           q.max_step);
    return 0;
}
"""


def test_the_committed_header_is_what_the_metadata_gives():
    assert parameter_codegen.HEADER.read_text() == parameter_codegen.parameter_table_h(), (
        "parameter_table.h differs from the Python metadata: run python -m cosim.fmu.parameter_codegen")
    assert parameter_codegen.main(["--check"]) == 0


def test_check_fails_on_a_stale_header(tmp_path, monkeypatch, capsys):
    stale = tmp_path / "parameter_table.h"
    stale.write_text(parameter_codegen.parameter_table_h().replace("9420000.0", "9430000.0"))
    monkeypatch.setattr(parameter_codegen, "HEADER", stale)
    assert parameter_codegen.main(["--check"]) == 1
    assert "python -m cosim.fmu.parameter_codegen" in capsys.readouterr().err


def _python_row(f) -> list:
    """The row the C should print for a field: name, kind, unit, min, max, low_open, description, default."""
    meta = f.metadata
    kind = {"float": 0, "int": 1, "bool": 2, "str": 3}[f.type]
    low, high = (float(meta["min"]), float(meta["max"])) if kind in (0, 1) else (0.0, 0.0)
    default = float(f.default) if kind == 0 else f.default if kind == 3 else int(f.default)
    return [f.name, kind, meta["unit"], low, high, int(bool(meta.get("low_open"))), meta["description"], default]


def _c_row(line: str) -> list:
    name, kind, unit, low, high, low_open, description, default = line.split("\t")
    kind = int(kind)
    value = float(default) if kind == 0 else default if kind == 3 else int(default)
    return [name, kind, unit, float(low), float(high), int(low_open), description, value]


@pytest.mark.skipif(CC is None, reason="no C compiler 'cc' on PATH")
def test_the_c_table_holds_the_python_metadata_to_the_bit(tmp_path):
    """%.17g reads back as the same double, so == on the parsed values is equality of the bits."""
    (tmp_path / "dump.c").write_text(DUMP)
    exe = tmp_path / "dump"
    sources = sorted(str(p) for p in PHYSICS.glob("*.c"))
    build = subprocess.run([CC, "-std=c99", "-Wall", "-Wextra", "-Werror", "-O2", "-I", str(PHYSICS),
                            str(tmp_path / "dump.c"), *sources, "-lm", "-o", str(exe)], capture_output=True, text=True)
    assert build.returncode == 0, build.stderr
    lines = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.splitlines()
    assert [_c_row(line) for line in lines[:-2]] == [_python_row(f) for f in fields(StrutParameters)]
    rig, car = RigParameters(), QuarterCarParameters()
    assert [float(v) for v in lines[-2].split("\t")[1:]] == [rig.m, rig.g, 0, rig.F_bearing, rig.v_bearing,
                                                            rig.tau_actuator, rig.F_actuator_max]
    assert [float(v) for v in lines[-1].split("\t")[1:]] == [car.m_body, car.m_wheel, car.k_tyre, car.c_tyre, car.g, 0,
                                                            car.max_step]
