"""PDF render of the M.V. ARCTIC case (issue 14): page count and time of the PDF against the time of
its HTML report in the same run (the ratio is what to compare between machines).

    PYTHONPATH=. python bench/bench_pdf.py
"""

from __future__ import annotations

import io
import json
import time

from pypdf import PdfReader

from app.schemas.cases import CASE_EXAMPLE, CaseRequest
from app.web.pdf import render_pdf
from app.web.report import case_options, render_report


def main(repeat: int = 3) -> None:
    req = CaseRequest.model_validate_json(json.dumps(CASE_EXAMPLE))
    case = {**req.model_dump(mode="json"), "id": "case-bench", "revision": 1, "revisions": 1,
            "created_at": "2026-01-01T00:00:00+00:00", "updated_at": "2026-01-01T00:00:00+00:00", "input_sha256": "0" * 64}
    build = {"version": "bench", "commit": "bench"}
    t_html, t_pdf = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        html = render_report(req.input, "", case_options(case["options"]), case=case, history=[], build=build, pdf=True)
        t1 = time.perf_counter()
        pdf = render_pdf(html, case)
        t2 = time.perf_counter()
        t_html.append(t1 - t0)
        t_pdf.append(t2 - t1)
    pages = len(PdfReader(io.BytesIO(pdf)).pages)
    h, p = min(t_html), min(t_pdf)
    print(f"M.V. ARCTIC case (PC4): {pages} pages, {len(pdf) / 1024:.0f} KiB; HTML {h:.3f} s, PDF {p:.3f} s "
          f"(WeasyPrint / HTML = {p / h:.1f}x)")


if __name__ == "__main__":
    main()
