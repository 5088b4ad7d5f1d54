"""The Fortran core (``sphchannel._core``, built by f2py), called through one
door: strings go in as UTF-8 bytes, and a call that answers with text
(JSON, or the message of a refusal) returns its length, after which the
text is fetched from the core's reply buffer."""

from __future__ import annotations

import json
from typing import Any

from . import _core

api = _core.sph_api

#: Status codes of the core.
STATUS_OK, STATUS_BAD_INPUT, STATUS_UNSTABLE = 0, 2, 3


def encode(text: str) -> bytes:
    return text.encode("utf-8")


def reply(n_reply: int) -> str:
    """The text of the core's last reply."""
    if n_reply <= 0:
        return ""
    return api.fetch_reply(n_reply).tobytes().decode("utf-8", errors="replace")


def reply_json(n_reply: int) -> Any:
    return json.loads(reply(n_reply))
