"""Functions in cosim/ stay short (at most 50 lines, from ``def`` to the last line): a longer one
works out more than one thing, and gets named helpers instead."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LIMIT = 50


def function_lengths(source: str) -> list[tuple[str, int, int]]:
    """(qualified name, first line, lines from ``def`` to the last line) of every function, methods
    and nested functions included."""
    found = []

    def visit(node, prefix):
        for child in ast.iter_child_nodes(node):
            name = prefix
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                name = f"{prefix}{child.name}."
                if not isinstance(child, ast.ClassDef):
                    found.append((name[:-1], child.lineno, child.end_lineno - child.lineno + 1))
            visit(child, name)

    visit(ast.parse(source), "")
    return found


def test_no_function_in_cosim_exceeds_the_limit():
    long = [f"{path.relative_to(ROOT)}:{line} {name} ({lines} lines)"
            for path in sorted((ROOT / "cosim").rglob("*.py"))
            for name, line, lines in function_lengths(path.read_text(encoding="utf-8")) if lines > LIMIT]
    assert not long, f"functions over {LIMIT} lines; split them into named helpers:\n" + "\n".join(long)


@pytest.mark.parametrize("body, lines", [(1, 2), (LIMIT - 1, LIMIT), (LIMIT, LIMIT + 1)])
def test_the_count_runs_from_def_to_the_last_line_of_nested_and_decorated_functions(body, lines):
    inner = "".join("        x = 1\n" for _ in range(body - 1)) + "        return x\n"
    source = f"class C:\n    @staticmethod\n    def f():\n{inner}\n\ndef g():\n    def h():\n        pass\n"
    found = {name: n for name, _, n in function_lengths(source)}
    assert found["C.f"] == lines and found["g.h"] == 2 and found["g"] == 3
