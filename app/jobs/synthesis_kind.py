"""Job kind ``rule_synthesis`` (issue 15): the body of POST /api/v1/rules/synthesis, up to 10^7 samples,
with progress after each block of samples and cooperative cancel before each (docs/theory.md §10).

Registered on import by ``app.jobs.kinds``. The request is validated at submission (ranges, terms,
target; a term that does not vary is refused there), so a bad body is a 422 naming ``input.<field>``.
"""

from __future__ import annotations

from app.jobs.registry import register_kind
from app.schemas.synthesis import RuleSynthesisRequest, RuleSynthesisResult


def check_rule_synthesis(req: RuleSynthesisRequest) -> None:
    from app.services.synthesis import check

    check(req)


def run_rule_synthesis(req: RuleSynthesisRequest, progress, should_cancel) -> dict:
    from app.services.synthesis import synthesize
    from core.studies.synthesis import SynthesisCancelled

    progress(0.0)
    try:
        out = synthesize(req, progress=progress, cancel=should_cancel)
    except SynthesisCancelled:
        return {"cancelled": True}
    return RuleSynthesisResult.model_validate(out).model_dump(mode="json")


register_kind("rule_synthesis", RuleSynthesisRequest, run_rule_synthesis, check_rule_synthesis,
              "design-rule synthesis over up to 10^7 samples (as POST /api/v1/rules/synthesis)",
              result_model=RuleSynthesisResult)
