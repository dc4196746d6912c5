"""Errors and exit codes of emuscl.

Two kinds of failure reach the user:

* :class:`InputError` -- the deck, a table it names, or the command line is wrong. Its
  message is one line naming the file and the field, e.g.
  ``deck.toml: layers[1].state.rho: must be > 0``. The CLI prints it and exits with
  :data:`BAD_INPUT`.
* :class:`NumericalFailure` -- the computation broke down (non-finite state, root
  finder failure, tangled zones). The message says when and where; ``details`` may carry
  the states involved. The CLI exits with :data:`NUMERICAL`.

Recoverable oddities of the input (a solid state put on its yield line) are reported as
:class:`InputWarning` through :mod:`warnings`.
"""

from __future__ import annotations

# Exit codes of the ``emuscl`` command (DESIGN.md, "Exit codes and errors").
OK = 0
BAD_INPUT = 2
NUMERICAL = 3
INTERRUPTED = 130


class InputError(Exception):
    """Bad input: a one-line message ``FILE: field.path: what is wrong``."""

    def __init__(self, message: str):
        # One line, whatever the caller passed: newlines would break the CLI contract.
        message = " ".join(str(message).split("\n")).strip()
        super().__init__(message)
        self.message = message

    def __str__(self) -> str:
        return self.message


class NumericalFailure(Exception):
    """The numerical method failed; ``details`` holds the time, location and states."""

    def __init__(self, message: str, details: dict | None = None):
        super().__init__(message)
        self.message = str(message)
        self.details = dict(details) if details else {}

    def __str__(self) -> str:
        return self.message


class InputWarning(UserWarning):
    """An input was accepted after a small correction (named in the message)."""
