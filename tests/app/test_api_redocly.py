"""``redocly lint`` (recommended rules) of the service's OpenAPI document is clean (issue 13); the
waived findings, each with its reason, are in .redocly.lint-ignore.yaml. The CLI is pinned and
installed by scripts/test into .ci-tools (``npm install --prefix .ci-tools @redocly/cli@2.83.0``);
FMAX_REDOCLY may point at another install. No skip: a missing CLI fails with the command to run."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
REDOCLY_VERSION = "2.83.0"


def redocly() -> str:
    path = os.environ.get("FMAX_REDOCLY") or str(ROOT / ".ci-tools" / "node_modules" / ".bin" / "redocly")
    assert Path(path).exists(), (
        f"redocly CLI not found at {path}: run `npm install --prefix .ci-tools @redocly/cli@{REDOCLY_VERSION}` "
        "(scripts/test does) or set FMAX_REDOCLY")
    return path


def test_redocly_lint_of_the_openapi_document_is_clean(tmp_path):
    from app.main import create_app

    (tmp_path / "openapi.json").write_text(json.dumps(create_app().openapi()))
    for name in ("redocly.yaml", ".redocly.lint-ignore.yaml"):
        shutil.copy(ROOT / name, tmp_path / name)
    out = subprocess.run([redocly(), "lint", "--config", "redocly.yaml", "--format", "stylish"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=600, env={**os.environ, "REDOCLY_TELEMETRY": "off",
                                                                             "REDOCLY_SUPPRESS_UPDATE_NOTICE": "true"})
    text = out.stdout + out.stderr
    assert out.returncode == 0, text
    findings = [ln for ln in text.splitlines() if ("warning" in ln.lower() or "error" in ln.lower())
                and "node.js" not in ln.lower() and "║" not in ln]  # not the CLI's Node.js notice
    assert "your api description is valid" in text.lower() and not findings, text
