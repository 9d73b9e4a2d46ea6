"""The one exception type for problems a user can cause (bad input, bad options).

The CLI turns it into one line on stderr and exit code 1; anything else is a bug.
"""

from __future__ import annotations


class CloudbakeError(Exception):
    """Bad input or options: names the file, the prim path and what is wrong."""

    exit_code = 1  #: what the CLI exits with

    def __init__(self, message: str, *, file: str | None = None, prim: str | None = None):
        self.message = message
        self.file = file
        self.prim = prim
        super().__init__(str(self))

    def __str__(self) -> str:
        where = ": ".join(part for part in (self.file, self.prim) if part)
        return f"{where}: {self.message}" if where else self.message


class CannotCompare(CloudbakeError):
    """`compare` could not do its job (a --diff folder it cannot make, a file it cannot
    read): exit 3, so CI never mistakes it for a comparison that failed (exit 1)."""

    exit_code = 3
