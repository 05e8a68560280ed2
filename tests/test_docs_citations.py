"""The repository stands on its own: every citation of docs/model.md or docs/interface.md names a
section that exists, and no file names a design page outside the repository."""

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAGES = ("model", "interface")
# "docs/model.md, section 4", "docs/model.md section 2.5", "docs/interface.md (section 6)", "sections 2.1 and 6"
NUMBER = r"(\d+(?:\.\d+)?)"
CITATION = re.compile(r"docs/(model|interface)\.md`{0,2}[,(\s]*sections?\s+" + NUMBER + r"(?:\s+and\s+" + NUMBER + ")?")
# Written so that this file does not match itself.
OUTSIDE = re.compile(r"\.\./share[d]|shared/desig[n]|MODE[L]\.md|INTERFAC[E]\.md|STYL[E]\.md")


def tracked_text_files() -> list[Path]:
    try:
        names = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("not a git checkout: no list of tracked files")
    suffixes = {".py", ".md", ".c", ".h", ".toml", ".txt", ".json", ".cfg", ".yml", ".yaml", ""}
    return [ROOT / name for name in names.splitlines()
            if Path(name).suffix in suffixes and (ROOT / name).is_file()]


def anchors(page: str) -> set[str]:
    text = (ROOT / "docs" / f"{page}.md").read_text(encoding="utf-8")
    return {m.replace("-", ".") for m in re.findall(r'<a id="section-([\d-]+)"></a>', text)}


def test_every_cited_section_exists():
    known = {page: anchors(page) for page in PAGES}
    assert {"1", "2", "3", "4", "5", "6", "7"} <= known["model"] and {"1", "6", "7"} <= known["interface"]
    missing = []
    for path in tracked_text_files():
        text = path.read_text(encoding="utf-8", errors="replace")
        for match in CITATION.finditer(text):
            page, *sections = match.groups()
            missing += [f"{path.relative_to(ROOT)}: docs/{page}.md, section {s}"
                        for s in sections if s and s not in known[page]]
    assert missing == []


def test_no_file_names_a_design_page_outside_the_repository():
    hits = [f"{path.relative_to(ROOT)}:{number}"
            for path in tracked_text_files()
            for number, line in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), 1)
            if OUTSIDE.search(line)]
    assert hits == []
