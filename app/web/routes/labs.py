"""``GET /api/labs``: the lab registry, as the landing page and API clients see it."""

from __future__ import annotations

from functools import lru_cache
from typing import Any

from fastapi import APIRouter, HTTPException

from app import session as session_api
from app.lab.spec import excerpt
from app.web.schemas import answers

router = APIRouter(prefix="/api/labs", tags=["labs"])


@lru_cache(maxsize=1)
def catalogue() -> dict[str, dict[str, Any]]:
    """Every lab's spec as JSON, plus the URL of its page, by id."""
    out = {}
    for lab_id in session_api.lab_ids():
        spec = session_api.lab_spec(lab_id).as_dict()
        spec["page"] = f"/labs/{lab_id}/"
        out[lab_id] = spec
    return out


def known(lab_id: str) -> bool:
    return lab_id in catalogue()


@router.get("", summary="All labs: id, title, lecture section, summary, params, signals, plots")
def list_labs() -> list[dict[str, Any]]:
    return list(catalogue().values())


@router.get("/{lab_id}", summary="One lab's full spec", responses=answers(404))
def get_lab(lab_id: str) -> dict[str, Any]:
    labs = catalogue()
    if lab_id not in labs:
        raise HTTPException(404, f"unknown lab {excerpt(lab_id)}; labs: {sorted(labs)}")
    return labs[lab_id]
