"""One installable package (issue 12): the wheel, installed (not editable) into a fresh venv with the
pinned constraints and started from an empty directory, serves every page and every stylesheet and
script those pages link: its templates and static files are package data, not the checkout's."""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from html.parser import HTMLParser
from pathlib import Path

import pytest

from app.schemas.headon import ARCTIC_EXAMPLE
from app.web.forms import form_values, share_query

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.e2e


class _Assets(HTMLParser):
    """``<link href>`` and ``<script src>`` of a page."""

    def __init__(self):
        super().__init__()
        self.urls: list[str] = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "link" and a.get("href"):
            self.urls.append(a["href"])
        elif tag == "script" and a.get("src"):
            self.urls.append(a["src"])


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _get(url: str) -> tuple[int, str]:
    try:
        with urllib.request.urlopen(url, timeout=60) as r:
            return r.status, r.read().decode("utf-8", "replace")
    except urllib.error.HTTPError as e:
        return e.code, e.read().decode("utf-8", "replace")


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(venv python, its uvicorn): the wheel built from this checkout, installed with the constraints."""
    tmp = tmp_path_factory.mktemp("wheel")
    # build from a clean copy of the tree: no stale build/ or *.egg-info of earlier in-tree builds
    src = tmp / "src"
    shutil.copytree(ROOT, src, symlinks=True, ignore=shutil.ignore_patterns(
        ".git", ".venv", "build", "dist", "*.egg-info", "__pycache__", "var", ".hypothesis", "test-artifacts"))
    env = _clean_env(tmp)
    dist = tmp / "dist"
    pip = ["-m", "pip", "--quiet", "--disable-pip-version-check"]
    subprocess.run([sys.executable, *pip, "wheel", "--no-deps", "--wheel-dir", str(dist), str(src)],
                   cwd=tmp, env=env, check=True, timeout=1200)
    (wheel,) = dist.glob("fmax-*.whl")
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    py = venv / "bin" / "python"
    subprocess.run([str(py), *pip, "install", "-c", str(ROOT / "constraints.txt"), str(wheel)],
                   cwd=tmp, env=env, check=True, timeout=1200)
    return py, venv / "bin" / "fmax"


def _clean_env(tmp: Path) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if not k.startswith("FMAX_") and k != "PYTHONPATH"}
    env.update(FMAX_DATA_DIR=str(tmp / "data"), PYTHONDONTWRITEBYTECODE="1")
    return env


def test_the_wheel_carries_templates_and_static_files(installed, tmp_path):
    py, _ = installed
    code = ("import json, app, app.web.templating as t; from importlib import resources; "
            "w = resources.files('app.web'); "
            "print(json.dumps({'app': app.__file__, 'templates': sorted(p.name for p in (w / 'templates').iterdir()), "
            "'static': sorted(p.name for p in (w / 'static').iterdir()), 'link': (w / 'templates').is_symlink()}))")
    out = subprocess.run([str(py), "-c", code], cwd=tmp_path, env=_clean_env(tmp_path), capture_output=True,
                         text=True, check=True)
    info = json.loads(out.stdout)
    assert "site-packages" in info["app"] and not info["app"].startswith(str(ROOT))
    assert not info["link"]  # the files themselves, not the checkout's symlink
    assert {"base.html", "form.html", "report.html", "studies.html", "jobs"} <= set(info["templates"])
    assert {"fmax.css", "fmax.js", "jobs.js"} <= set(info["static"])


def test_installed_service_serves_every_page_and_asset(installed, tmp_path):
    _, fmax = installed
    empty = tmp_path / "empty"
    empty.mkdir()
    port = _free_port()
    proc = subprocess.Popen([str(fmax), "serve", "--host", "127.0.0.1", "--port", str(port), "--workers", "2"], cwd=empty,
                            env=_clean_env(tmp_path), start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    base = f"http://127.0.0.1:{port}"
    try:
        while True:  # until it answers (or dies)
            try:
                urllib.request.urlopen(base + "/healthz", timeout=1).read()
                break
            except OSError:
                assert proc.poll() is None, proc.stderr.read().decode()[-3000:]
                time.sleep(0.2)
        status, form = _get(base + "/?example=arctic")
        assert status == 200 and 'value="196.6"' in form
        report_query = share_query(form_values(ARCTIC_EXAMPLE))  # the report link of the ARCTIC example
        pages = {"/": None, "/?example=arctic": None, f"/report?{report_query}": "id=\"share-link\"",
                 "/studies": None, "/shoulder": None, "/docs": None}
        assets: set[str] = set()
        for path, marker in pages.items():
            status, html = _get(base + path)
            assert status == 200, (path, html[:500])
            if marker:
                assert marker in html, path
            parser = _Assets()
            parser.feed(html)
            assets.update(u for u in parser.urls if u.startswith("/"))
        assert "/static/web/fmax.js" in assets and "/docs-static/swagger-ui-bundle.js" in assets
        for url in sorted(assets):
            status, _ = _get(base + url)
            assert status == 200, url
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)

