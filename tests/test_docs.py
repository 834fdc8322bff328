"""The repository's own documentation: the equation index matches the code, citations resolve."""

from __future__ import annotations

import importlib.util
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, ROOT / "scripts" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault(name, mod)
    spec.loader.exec_module(mod)
    return mod


def test_equation_index_is_generated_from_the_code():
    eqi = _load("equation_index")
    assert (DOCS / "equations.md").read_text(encoding="utf-8") == eqi.render(eqi.index()), \
        "docs/equations.md is stale: run scripts/equation_index.py"


def test_equation_reference_parser_expands_lists_and_ranges():
    eqi = _load("equation_index")
    assert eqi.equations_in("Eqs 5, 38, 64-65 and eq 70.") == {5, 38, 64, 65, 70}
    assert eqi.equations_in("report eqs 39-42, 56-60") == {39, 40, 41, 42, 56, 57, 58, 59, 60}
    assert eqi.equations_in("1996-2007 no equations here") == set()


def test_head_on_equations_each_have_an_implementation():
    """Every equation of the head-on method (report eqs 7-13, 29-38, 43-70) names a function."""
    eqi = _load("equation_index")
    idx = eqi.index()
    wanted = [7, 9, 11, 13, 29, 31, 35, 38, 52, 53, 61, 64, 65, 66, 67, 68, 69, 70]
    assert [eq for eq in wanted if eq not in idx] == []


_CITATION = re.compile(r"docs/([\w.-]+\.md)(?:\s*§\s*(\d+))?")


def _citing_files():
    for top in ("app", "core", "templates", "tests", "scripts", "bench"):
        for p in (ROOT / top).rglob("*"):
            if p.suffix in {".py", ".html", ".js", ".css", ".toml"} and "__pycache__" not in p.parts:
                yield p
    yield ROOT / "README.md"


def test_every_docs_citation_resolves_to_a_file_and_section():
    missing = []
    for path in _citing_files():
        for doc, section in _CITATION.findall(path.read_text(encoding="utf-8", errors="replace")):
            target = DOCS / doc
            if not target.exists():
                missing.append(f"{path.relative_to(ROOT)}: docs/{doc}")
            elif section and not re.search(rf"^#+\s*§?{section}\b", target.read_text(encoding="utf-8"), re.M):
                missing.append(f"{path.relative_to(ROOT)}: docs/{doc} §{section}")
    assert missing == []


def test_nothing_cites_notes_outside_the_repository():
    """The code once cited THEORY.md and API.md, which are not in the repository."""
    outside = re.compile(r"\bTHEORY(?:-shoulder)?(?:\.md)?\b|\bAPI\.md\b|\bDESIGN\.md\b")
    hits = [f"{p.relative_to(ROOT)}:{i}" for p in _citing_files() if p != Path(__file__).resolve()
            for i, line in enumerate(p.read_text(encoding="utf-8", errors="replace").splitlines(), 1)
            if outside.search(line)]
    assert hits == []
