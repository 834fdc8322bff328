#!/usr/bin/env python3
"""The import graph of ``app/`` and ``core/`` by layer, as a Mermaid picture for docs/architecture.md.

``LAYERS`` is the architecture: each group of modules may import only from its own layer or a lower
one (a later entry is higher). ``tests/test_architecture.py`` fails on any import that goes up a
layer, from ``core`` to ``app``, or into the REST routers (``app.api``) from anywhere but ``app.main``; and
on a picture in docs/architecture.md that no longer matches the code.

Usage: ``python scripts/import_graph.py`` prints the Mermaid block; ``--write`` updates the doc.
"""

from __future__ import annotations

import ast
import sys
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "architecture.md"
BEGIN, END = "<!-- import-graph:begin -->", "<!-- import-graph:end -->"

#: lowest first; a node is the longest prefix listed here (module or package)
LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("core foundation", ("core.__init__", "core.constants", "core.errors", "core.data")),
    ("core physics", ("core.contact", "core.headon", "core.shoulder", "core.rules")),
    ("core studies", ("core.studies",)),
    ("app foundation", ("app.settings", "app.schemas", "app.__init__", "app.db", "app.session")),
    ("app edge conversion", ("app.convert", "app.deadline", "app.errors", "app.observability", "app.sweep")),
    ("app services", ("app.services", "app.jobs")),
    ("app request dependencies", ("app.deps",)),
    ("app adapters", ("app.api", "app.web", "app.docs")),
    ("app command line", ("app.cli", "app.serve")),
    ("app composition", ("app.main",)),
)
#: the REST routers are leaves: only the composition root mounts them (pages and CLI use services)
ROUTERS, ROUTER_USERS = "app.api", ("app.main",)


def node_of(module: str) -> str | None:
    best = None
    for _, prefixes in LAYERS:
        for p in prefixes:
            if (module == p or module.startswith(p + ".")) and (best is None or len(p) > len(best)):
                best = p
    return best


def layer_of(node: str) -> int:
    return next(i for i, (_, prefixes) in enumerate(LAYERS) if node in prefixes)


def module_name(path: Path) -> str:
    name = ".".join(path.relative_to(ROOT).with_suffix("").parts)
    return name if name.count(".") == 1 else name.removesuffix(".__init__")  # app/__init__.py stays app.__init__


def imports(path: Path) -> set[str]:
    """Absolute module names imported by one file (``from . import x`` resolved)."""
    mod = module_name(path)
    package = mod if path.name == "__init__.py" else mod.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                parts = parts[: len(parts) - node.level + 1]
                base = ".".join(p for p in [*parts, base] if p)
            found.add(base)
            found.update(f"{base}.{a.name}" for a in node.names)
    return {m for m in found if m.split(".")[0] in ("app", "core")}


def edges() -> dict[tuple[str, str], list[str]]:
    """(from node, to node) -> the files that make that edge."""
    out: dict[tuple[str, str], list[str]] = defaultdict(list)
    for top in ("app", "core"):
        for path in sorted((ROOT / top).rglob("*.py")):
            src = node_of(module_name(path))
            if src is None:
                continue
            for target in imports(path):
                dst = node_of(target)
                if dst is not None and dst != src:
                    out[(src, dst)].append(str(path.relative_to(ROOT)))
    return {k: sorted(set(v)) for k, v in sorted(out.items())}


def violations() -> list[str]:
    bad = []
    for (src, dst), files in edges().items():
        why = None
        if src.startswith("core") and dst.startswith("app"):
            why = "core imports app"
        elif layer_of(dst) > layer_of(src):
            why = f"'{LAYERS[layer_of(src)][0]}' imports the higher layer '{LAYERS[layer_of(dst)][0]}'"
        elif dst == ROUTERS and src not in ROUTER_USERS:
            why = "only app.main may import the REST routers"
        if why:
            bad.append(f"{src} -> {dst} ({why}): {', '.join(files)}")
    return bad


def mermaid() -> str:
    used = {n for e in edges() for n in e}
    lines = ["```mermaid", "flowchart BT"]
    for i, (title, prefixes) in enumerate(LAYERS):
        members = [p for p in prefixes if p in used]
        if not members:
            continue
        lines.append(f'  subgraph L{i}["{title}"]')
        lines += [f'    {p.replace(".", "_")}["{p}"]' for p in members]
        lines.append("  end")
    lines += [f"  {a.replace('.', '_')} --> {b.replace('.', '_')}" for a, b in edges()]
    lines.append("```")
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    block = mermaid()
    if "--write" in argv:
        text = DOC.read_text(encoding="utf-8")
        head, _, rest = text.partition(BEGIN)
        _, _, tail = rest.partition(END)
        DOC.write_text(f"{head}{BEGIN}\n{block}\n{END}{tail}", encoding="utf-8")
        print(f"updated {DOC.relative_to(ROOT)}")
    else:
        print(block)
    for v in violations():
        print("layer violation:", v, file=sys.stderr)
    return 1 if violations() else 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
