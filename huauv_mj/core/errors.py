"""The project's parameter error, in a module of its own so that every parameter module
(standard library only) can raise it."""

from __future__ import annotations

__all__ = ["ParameterError"]


class ParameterError(ValueError):
    """A parameter is out of its domain. The message names the field and the value."""
