"""Small helpers for HTTP errors with a message."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, TypeVar

from fastapi import HTTPException

from db.models import Campaign

if TYPE_CHECKING:  # pragma: no cover
    from sqlalchemy.orm import Session

T = TypeVar("T")


def not_found(what: str, ident: int) -> HTTPException:
    return HTTPException(status_code=404, detail=f"{what} {ident} does not exist")


def get_or_404(s: Session, model: type[T], ident: int, what: str, **get_options: Any) -> T:
    """``s.get(model, ident, **get_options)``, or a 404 naming ``what`` when there is none."""
    row = s.get(model, ident, **get_options)
    if row is None:
        raise not_found(what, ident)
    return row


def campaign_of_kind(s: Session, campaign_id: int, kind: str) -> Campaign:
    """The campaign of ``campaign_id`` (404: none), which must be a ``kind`` campaign (409)."""
    c = get_or_404(s, Campaign, campaign_id, "campaign")
    if c.kind != kind:
        raise HTTPException(409, f"campaign {campaign_id} is a {c.kind} campaign")
    return c
