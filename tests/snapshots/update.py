"""Append new FMU variables to the value-reference snapshots; refuse to change existing ones.

    python tests/snapshots/update.py

Value references are a contract with users' tools: an existing entry never changes. If this
script refuses, the table was reordered or a variable renamed: undo that instead.
"""

import json
import sys
from pathlib import Path

from strut_fmi.registry import FMUS

HERE = Path(__file__).resolve().parent


def main() -> int:
    status = 0
    for fmu in FMUS:
        name, table = fmu.model_identifier, fmu.variables
        path = HERE / f"{name}_variables.json"
        current = [[vr, v.name, v.type, v.causality] for vr, v in enumerate(table)]
        old = json.loads(path.read_text()) if path.exists() else []
        if current[: len(old)] != old:
            first = next(i for i, entry in enumerate(old) if i >= len(current) or current[i] != entry)
            now = current[first] if first < len(current) else "nothing"
            print(f"{path.name}: entry {old[first]} would become {now}; refusing", file=sys.stderr)
            status = 1
            continue
        path.write_text(json.dumps(current, indent=None).replace("], [", "],\n [") + "\n")
        print(f"{path.name}: {len(old)} kept, {len(current) - len(old)} appended")
    return status


if __name__ == "__main__":
    sys.exit(main())
