"""One input-error hierarchy for core (and the edges that validate input).

Every invalid or physically impossible input raises a subclass of :class:`FmaxInputError`, a
``ValueError`` carrying

- ``field``: the dotted path of the offending input in API terms (``ship.length_m``, ``law.c2``), and
- ``reason``: the human sentence saying what is wrong.

``str(error)`` is the reason alone; :attr:`FmaxInputError.located` is ``"field: reason"``. The HTTP
edge maps the base class to one 422 response naming the field.
"""

from __future__ import annotations

__all__ = ["FmaxInputError", "PhysicalInputError", "ShoulderInputError", "RuleInputError", "located"]


class FmaxInputError(ValueError):
    """Invalid input; ``field`` is the dotted path of the input at fault, ``reason`` says why."""

    def __init__(self, field: str, reason: str):
        super().__init__(reason)
        self.field = field
        self.reason = reason

    def __str__(self) -> str:
        return self.reason

    @property
    def located(self) -> str:
        """``"field: reason"``."""
        return f"{self.field}: {self.reason}"


class PhysicalInputError(FmaxInputError):
    """A head-on case that the model cannot represent (docs/theory.md §1-6)."""


class ShoulderInputError(FmaxInputError):
    """Invalid shoulder-impact input (docs/theory.md §7)."""


class RuleInputError(FmaxInputError):
    """Input outside the domain of the IACS UR I2 formulas."""


def located(exc: BaseException) -> str:
    """``"field: reason"`` for an input error, else ``str(exc)``."""
    return exc.located if isinstance(exc, FmaxInputError) else str(exc)
