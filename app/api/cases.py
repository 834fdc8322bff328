"""Cases: thin router over ``app.services.cases`` (docs/api.md "Cases")."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Body, HTTPException, Path, Query, Response

from app.deps import Cases, Owner
from app.schemas.cases import CASE_EXAMPLE, CaseList, CaseRequest, CaseResult
from app.services.cases import CaseNotFound, create_case, update_case

router = APIRouter(prefix="/api/v1/cases", tags=["cases"])
EXAMPLES = {"arctic": {"summary": "M.V. ARCTIC, 4 kn, PC4 rule comparison", "value": CASE_EXAMPLE}}


def _404(exc: CaseNotFound) -> HTTPException:
    return HTTPException(404, str(exc))


@router.post("", operation_id="cases_create", status_code=201, response_model=CaseResult,
             summary="Save a new case (revision 1)", responses={201: {"description": "created; Location is the case"},
                                                                 401: {}, 422: {}})
def cases_create(owner: Owner, store: Cases, response: Response,
                 body: CaseRequest = Body(openapi_examples=EXAMPLES)) -> dict:
    case = create_case(store, body, owner)
    response.headers["Location"] = f"/api/v1/cases/{case['id']}"
    return case


@router.get("", operation_id="cases_list", response_model=CaseList, summary="The caller's cases, newest first",
            responses={401: {}, 422: {}})
def cases_list(owner: Owner, store: Cases, limit: Annotated[int, Query(ge=1, le=500)] = 50,
               offset: Annotated[int, Query(ge=0)] = 0) -> dict:
    items, total = store.list(owner, limit, offset)
    return {"items": items, "total": total}


@router.get("/{case_id}", operation_id="cases_get", response_model=CaseResult, summary="The latest revision of a case",
            responses={401: {}, 404: {"description": "no such case for this API key"}})
def cases_get(case_id: str, owner: Owner, store: Cases) -> dict:
    try:
        return store.get(case_id, owner)
    except CaseNotFound as e:
        raise _404(e) from None


@router.put("/{case_id}", operation_id="cases_update", response_model=CaseResult,
            summary="Save a new revision of a case (earlier revisions are kept unchanged)",
            responses={401: {}, 404: {"description": "no such case for this API key"}, 422: {}})
def cases_update(case_id: str, owner: Owner, store: Cases, body: CaseRequest = Body(openapi_examples=EXAMPLES)) -> dict:
    try:
        return update_case(store, case_id, body, owner)
    except CaseNotFound as e:
        raise _404(e) from None


@router.get("/{case_id}/revisions/{revision}", operation_id="cases_revision", response_model=CaseResult,
            summary="One revision exactly as it was saved",
            responses={401: {}, 404: {"description": "no such case or revision for this API key"}, 422: {}})
def cases_revision(case_id: str, revision: Annotated[int, Path(ge=1)], owner: Owner, store: Cases) -> dict:
    try:
        return store.get(case_id, owner, revision)
    except CaseNotFound as e:
        raise _404(e) from None
