"""The errors of a batch: a variant's error, named by its place in the batch and its source."""

from __future__ import annotations

from suspension_ros.core.closed_loop import DivergenceError
from suspension_ros.core.errors import SuspensionError


class VariantDivergenceError(DivergenceError):
    """Variant ``variant`` of a batch diverged: ``simulate``'s error for it, with its place.

    The message is ``variant I of N in the batch: `` followed by ``simulate``'s message (which
    starts with the scenario's source); ``step``, ``time_s`` and ``variables`` are ``simulate``'s.

    Attributes
    ----------
    variant : int
        Index of the scenario in the sequence given to the batch.
    source : str
        The scenario's source (its file and overrides).
    cause : DivergenceError
        The error ``simulate`` raised for the scenario alone.
    """

    def __init__(self, cause: DivergenceError, variant: int, count: int, source: str) -> None:
        super().__init__(
            f'variant {variant} of {count} in the batch: {cause}',
            cause.step,
            cause.time_s,
            cause.variables,
        )
        self.variant = variant
        self.source = source
        self.cause = cause


def name_variant(exc: SuspensionError, variant: int, count: int, source: str) -> SuspensionError:
    """``exc`` (what ``simulate`` raised for one scenario) told apart as variant ``variant``.

    A :class:`DivergenceError` becomes a :class:`VariantDivergenceError`; any other error keeps
    its type and gets a note naming the variant (shown under its traceback).
    """
    if isinstance(exc, DivergenceError):
        error = VariantDivergenceError(exc, variant, count, source)
        error.__cause__ = exc
        return error
    exc.add_note(f'variant {variant} of {count} in the batch ({source})')
    return exc
