"""The errors a user's input can raise, in a module of their own so that
every layer (the case, the shipped cases, the sweep file) can raise them
without importing each other."""

from __future__ import annotations

import re

#: A setting named in a refusal: ``setting NAME = ...``, ``settings NAME = ...
#: and ...``, ``setting NAME has no value``, ``... belongs in``, ``... differs``,
#: or quoted (``unknown setting "NAME"``).
_NAMED = re.compile(r'\bsettings? (?:"(\w+)"|(\w+)(?= = | has | belongs | differs ))')


class CaseError(ValueError):
    """A case, an override, a checkpoint or an output folder was refused;
    the message says which setting, the value given and what is accepted.

    Attributes
    ----------
    kind : str
        What was refused, for a program (or a test) to tell refusals apart
        without reading the sentence: ``'file'`` (a file cannot be opened
        or read), ``'syntax'`` (a case file or an override cannot be
        parsed), ``'name'`` (an unknown setting or group, or a setting in
        the wrong group), ``'value'`` (a setting's type, range or choices),
        ``'combination'`` (settings that do not go together: the geometry,
        the bodies, the drive), ``'limit'`` (a time-step or Mach limit, or
        the run's size: particles, steps, output times), ``'restart'`` (a
        checkpoint that is damaged or does not fit the case), ``'output'``
        (a folder that cannot be made or written), ``'input'`` (another
        bad argument of the API). Every kind is exit status 2 at the
        command lines.
    setting : str or None
        The setting the message names first (for an unknown one, the name
        given), or None.
    """

    def __init__(self, message: str, kind: str = "input"):
        super().__init__(message)
        self.kind = kind

    @property
    def setting(self) -> str | None:
        named = _NAMED.search(str(self))
        return (named.group(1) or named.group(2)) if named else None
