"""Errors raised by the bag reader and writer."""

from __future__ import annotations

from suspension_ros.core.errors import SuspensionError


class BagError(SuspensionError):
    """A bag cannot be written or read as a run.

    The message names the bag path and, where it applies, the topic, what was expected and what
    was found, so that a user can act on it (pick a namespace, rename a topic, choose a new path).
    """
