"""Case request and result models (docs/api.md "Cases"): a named, revisioned head-on input with its options.

``CaseRequest`` is the body of ``POST``/``PUT /api/v1/cases`` and also the case file that the report
offers for download (``<case-id>-r<n>-input.json``): uploading that file back recreates the case.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from app.schemas.common import Out, Strict
from app.schemas.headon import ARCTIC_EXAMPLE, HeadOnRequest

NAME_MAX = 300
NOTES_MAX = 20_000
POLAR_CLASS_CHOICES = ("none", "PC1", "PC2", "PC3", "PC4", "PC5", "PC6", "PC7")

Name = Field("", max_length=NAME_MAX)


class CaseOptions(Strict):
    """What the case's report contains beyond the analytical solution."""

    polar_class: Literal["none", "PC1", "PC2", "PC3", "PC4", "PC5", "PC6", "PC7"] = Field(
        "none", description="IACS UR I2 Polar Class of the rule comparison; none: no rule section")
    numerical: Literal["none", "irreversible", "two-way", "both"] = Field(
        "none", description="numerical 2D ram beside the analytical solution (docs/theory.md §6); the report runs both "
                            "crushing modes whenever it runs one")
    c2_study: bool = Field(False, description="Fmax against the pressure-area exponent C2 (docs/theory.md §6, eq 70)")


class CaseRequest(Strict):
    """A case: identity (title and names, not hashed), the head-on input and the options (hashed)."""

    title: str = Field(min_length=1, max_length=NAME_MAX, description="required; shown on every report page")
    ship_name: str = Name
    project: str = Name
    class_notation: str = Name
    author: str = Name
    checker: str = Name
    notes: str = Field("", max_length=NOTES_MAX)
    analysis: Literal["headon"] = "headon"
    input: HeadOnRequest
    options: CaseOptions = Field(default_factory=CaseOptions)


class CaseResult(CaseRequest):
    """A saved revision: the body as stored (defaults filled) with its identity and hash."""

    model_config = {"extra": "forbid", "strict": False}

    id: str
    revision: int = Field(ge=1)
    created_at: str = Field(description="when the case was created (UTC, ISO 8601)")
    updated_at: str = Field(description="when this revision was saved (UTC, ISO 8601)")
    input_sha256: str = Field(description='SHA-256 of the canonical JSON of {"analysis", "input", "options"}')
    revisions: int = Field(ge=1, description="how many revisions the case has")


class CaseList(Out):
    items: list[CaseResult]
    total: int


CASE_EXAMPLE = {
    "title": "Ramming, PC4 bow, design speed", "ship_name": "M.V. ARCTIC", "project": "Refit 2027",
    "class_notation": "PC4", "author": "A. Engineer", "checker": "B. Checker", "notes": "",
    "analysis": "headon", "input": ARCTIC_EXAMPLE,
    "options": {"polar_class": "PC4", "numerical": "none", "c2_study": False},
}

__all__ = ["CASE_EXAMPLE", "CaseList", "CaseOptions", "CaseRequest", "CaseResult"]
