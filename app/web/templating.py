"""The one Jinja environment of every HTML page, and the package's static files.

Templates and static files are package data of ``app.web`` (``app/web/templates`` links to the
top-level ``templates/``, their single source; the wheel carries the files themselves), found
through the import system, so an installed service needs no checkout and no working directory.
"""

from __future__ import annotations

from importlib import resources

from fastapi.responses import HTMLResponse
from jinja2 import Environment, PackageLoader, StrictUndefined
from markupsafe import Markup
from starlette.staticfiles import StaticFiles

from app import __version__
from app.web.forms import CHOICE_UNITS, FIELDS, FORM_ERROR, GROUPS, VALUE_UNITS
from app.web.sections import POLAR_CHOICES

STATIC_URL = "/static/web"  #: where ``static_files()`` is mounted
#: media types pinned (the platform's mime table varies: python:3.11-slim says application/javascript)
MEDIA_TYPES = {".js": "text/javascript; charset=utf-8", ".css": "text/css; charset=utf-8", ".svg": "image/svg+xml"}

env = Environment(loader=PackageLoader("app.web", "templates"), autoescape=True, undefined=StrictUndefined,
                  trim_blocks=True, lstrip_blocks=True)


def static_text(name: str) -> str:
    return (resources.files("app.web") / "static" / name).read_text(encoding="utf-8")


_CSS = static_text("fmax.css")


def inline_css() -> Markup:
    # our own stylesheet (no user input): not HTML-escaped, <style> is a raw-text element
    return Markup(_CSS)


env.globals.update(
    version=__version__, inline_css=inline_css, layout="base.html",
    # the head-on form (app.web.forms) and the report options (app.web.sections)
    groups=GROUPS, polar_choices=POLAR_CHOICES, FORM_ERROR=FORM_ERROR, choice_units=CHOICE_UNITS, value_units=VALUE_UNITS,
    CHOICE_VALUE_IDS={r: FIELDS[v].dom_id for v, r in VALUE_UNITS.items()},
)


def render_text(name: str, **ctx) -> str:
    return env.get_template(name).render(**ctx)


def render(name: str, status_code: int = 200, **ctx) -> HTMLResponse:
    return HTMLResponse(render_text(name, **ctx), status_code=status_code)


class WebStaticFiles(StaticFiles):
    """``app/web/static`` (no CDN; the CSS is also inlined into every page), cached for an hour."""

    def file_response(self, full_path, stat_result, scope, status_code=200):
        response = super().file_response(full_path, stat_result, scope, status_code)
        media = MEDIA_TYPES.get(str(full_path)[str(full_path).rfind("."):])
        if media:
            response.headers["content-type"] = media
        response.headers["cache-control"] = "public, max-age=3600"
        return response


def static_files() -> StaticFiles:
    return WebStaticFiles(packages=[("app.web", "static")])
