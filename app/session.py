"""The signed session cookie of the HTML job pages (API keys on): an API key entered once in a page
becomes ``fmax_session`` = itsdangerous-signed ``{"owner", "csrf"}`` (HttpOnly, SameSite=Strict,
expiring after FMAX_SESSION_MAX_AGE_S). The key itself is never stored in the cookie; ``csrf`` is the
token that the pages' forms and scripts send back (form field ``csrf_token`` / header
``X-CSRF-Token``), so another site cannot make a logged-in browser submit or cancel jobs."""

from __future__ import annotations

import hashlib
import hmac
import secrets

from itsdangerous import BadSignature, URLSafeTimedSerializer

SESSION_COOKIE = "fmax_session"
CSRF_HEADER = "x-csrf-token"
CSRF_FIELD = "csrf_token"


def _secret(settings) -> bytes:
    """FMAX_SESSION_SECRET, or one derived from the API keys (all workers of one service agree)."""
    explicit = getattr(settings, "session_secret", None)
    if explicit:
        return explicit.encode()
    return hashlib.sha256(b"fmax-session:" + (settings.api_keys or "").encode()).digest()


def _serializer(settings) -> URLSafeTimedSerializer:
    return URLSafeTimedSerializer(_secret(settings), salt="fmax-session")


def make_session(settings, owner: str) -> tuple[str, str]:
    """(cookie value, csrf token) of a new session of ``owner``."""
    csrf = secrets.token_urlsafe(24)
    return _serializer(settings).dumps({"owner": owner, "csrf": csrf}), csrf


def read_session(settings, raw: str) -> dict | None:
    max_age = getattr(settings, "session_max_age_s", 8 * 3600)
    try:
        data = _serializer(settings).loads(raw, max_age=max_age)
    except BadSignature:  # also SignatureExpired
        return None
    return data if isinstance(data, dict) and "owner" in data else None


def csrf_ok(session: dict | None, token: str | None) -> bool:
    return bool(session and token and hmac.compare_digest(str(session.get("csrf", "")), token))
