"""The errors a user's input can raise, in a module of their own so that
every layer (the case, the shipped cases, the sweep file) can raise them
without importing each other."""


class CaseError(ValueError):
    """A case file or an override was rejected; the message says which
    setting, the value given and what is accepted."""
