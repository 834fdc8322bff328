"""The layers of the code (docs/architecture.md): no import goes up a layer, core never imports app."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _graph():
    spec = importlib.util.spec_from_file_location("import_graph", ROOT / "scripts" / "import_graph.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("import_graph", mod)
    spec.loader.exec_module(mod)
    return mod


def test_every_app_and_core_module_has_a_layer():
    g = _graph()
    orphans = [str(p.relative_to(ROOT)) for top in ("app", "core") for p in (ROOT / top).rglob("*.py")
               if g.node_of(g.module_name(p)) is None]
    assert orphans == []


def test_no_import_goes_up_a_layer_or_from_core_to_app():
    assert _graph().violations() == []


def test_layer_checker_catches_a_back_edge(monkeypatch):
    """The checker itself: planted core -> app, services -> web and web -> api edges are each reported."""
    g = _graph()
    planted = {("core.headon", "app.convert"): ["core/headon/x.py"], ("app.services", "app.web"): ["app/services/y.py"],
               ("app.web", "app.api"): ["app/web/z.py"]}
    monkeypatch.setattr(g, "edges", lambda: planted)
    found = g.violations()
    assert len(found) == 3
    assert "core imports app" in found[0]
    assert "higher layer" in found[1]
    assert "only app.main may import the REST routers" in found[2]


def test_architecture_picture_matches_the_code():
    g = _graph()
    text = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    assert g.mermaid() in text, "docs/architecture.md is stale: run scripts/import_graph.py --write"
