"""The report as PDF: the same HTML as ``GET /cases/{id}``, rendered by WeasyPrint with CSS paged media.

A4; every page has a running header (title, case id, revision, the first 12 hex of input_sha256) and
the footer "Page i of N". The header text goes into a separate stylesheet as a CSS string (escaped),
never into the HTML, so nothing a user typed can change the document's markup.
"""

from __future__ import annotations


def css_string(text: str) -> str:
    """A CSS string literal of ``text``: backslash, quote, newline and every non-ASCII-printable escaped."""
    out = []
    for ch in text:
        if ch.isascii() and ch.isprintable() and ch not in '"\\<>':
            out.append(ch)
        else:
            out.append(f"\\{ord(ch):x} ")
    return '"' + "".join(out) + '"'


def running_header(case: dict) -> str:
    return f"{case['title']} · {case['id']} · revision {case['revision']} · sha256 {case['input_sha256'][:12]}"


def page_css(case: dict) -> str:
    head = css_string(running_header(case))
    return f"""
@page {{
  size: A4; margin: 18mm 13mm 16mm;
  @top-left {{ content: {head}; font-family: "DejaVu Sans", sans-serif; font-size: 7.5pt; color: #333; }}
  @bottom-right {{ content: "Page " counter(page) " of " counter(pages); font-family: "DejaVu Sans", sans-serif; font-size: 8pt; color: #333; }}
  @bottom-left {{ content: "fmax"; font-family: "DejaVu Sans", sans-serif; font-size: 7pt; color: #555; }}
}}
figure, table.titleblock, svg {{ break-inside: avoid; page-break-inside: avoid; }}
"""


class PdfUnavailable(RuntimeError):
    """WeasyPrint or its system libraries (pango, harfbuzz) are not installed on this host."""


def render_pdf(html: str, case: dict, base_url: str = "") -> bytes:
    """PDF bytes of the report ``html`` of ``case`` (a saved revision's dict)."""
    try:
        from weasyprint import CSS, HTML
    except (ImportError, OSError) as exc:  # OSError: libpango not found
        raise PdfUnavailable(f"the PDF renderer is not available on this server ({exc}); the HTML report "
                             "prints to A4 from the browser") from None

    return HTML(string=html, base_url=base_url or None).write_pdf(stylesheets=[CSS(string=page_css(case))])


__all__ = ["PdfUnavailable", "css_string", "page_css", "render_pdf", "running_header"]
