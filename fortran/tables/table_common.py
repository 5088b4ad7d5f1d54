"""What the table generators share: the error a table is refused with, and
the longest line they write."""

from __future__ import annotations

LINE = 96  # longest generated line (gfortran's free-form limit is 132)


class TableError(ValueError):
    pass
