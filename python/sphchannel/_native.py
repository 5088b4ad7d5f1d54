"""The Fortran core (``sphchannel._core``, built by f2py), called through one
door: strings go in as UTF-8 bytes, and a call that answers with text
(JSON, or the message of a refusal) returns its length, after which the
text is fetched from the core's reply buffer."""

from __future__ import annotations

import json
from typing import Any

from . import _core
from .errors import CaseError

api = _core.sph_api

#: Status codes of the core: success, a run gone unstable; any other is a
#: refusal, whose kind the core names (refusal).
STATUS_OK, STATUS_UNSTABLE = 0, 3


def encode(text: str) -> bytes:
    return text.encode("utf-8")


def reply(n_reply: int) -> str:
    """The text of the core's last reply."""
    if n_reply <= 0:
        return ""
    return api.fetch_reply(n_reply).tobytes().decode("utf-8", errors="replace")


def reply_json(n_reply: int) -> Any:
    return json.loads(reply(n_reply))


def refusal(status: int, n_reply: int) -> CaseError:
    """The core's refusal (status, and the reply of the refusing call) as a
    CaseError of its kind (fortran/base/sph_refusals.f90)."""
    message = reply(n_reply)
    return CaseError(message, reply(api.refusal_kind(status)))
