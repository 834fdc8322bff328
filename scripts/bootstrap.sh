#!/usr/bin/env bash
# Shared set-up: a virtual environment in .venv with the pinned dependencies (constraints.txt).
# Usage: source scripts/bootstrap.sh [extras]   (extras: "test" for the test tools)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# WeasyPrint (the case report PDF) needs pango, harfbuzz and a font: from apt when root and missing
if ! ldconfig -p 2>/dev/null | grep -q libpango-1.0 && [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libpango-1.0-0 libpangoft2-1.0-0 \
      libharfbuzz-subset0 fonts-dejavu-core poppler-utils >/dev/null) \
    || echo "warning: could not install pango for WeasyPrint; the PDF report will not be available" >&2
fi
PY="${PYTHON:-python3.11}"
command -v "$PY" >/dev/null 2>&1 || PY=python3
if [ ! -x "$ROOT/.venv/bin/python" ]; then
  "$PY" -m venv "$ROOT/.venv"
fi
EXTRAS="${1:-}"
SPEC="$ROOT"
[ -n "$EXTRAS" ] && SPEC="$ROOT[$EXTRAS]"
STAMP="$ROOT/.venv/.installed-${EXTRAS:-base}"
if [ ! -f "$STAMP" ] || [ "$ROOT/pyproject.toml" -nt "$STAMP" ] || [ "$ROOT/constraints.txt" -nt "$STAMP" ]; then
  "$ROOT/.venv/bin/python" -m pip install --quiet --disable-pip-version-check -c "$ROOT/constraints.txt" \
    --config-settings editable_mode=compat -e "$SPEC"
  touch "$STAMP"
fi
