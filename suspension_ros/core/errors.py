"""Errors raised by the simulation core."""

from __future__ import annotations


class SuspensionError(Exception):
    """Base class of every error this package raises on purpose."""


class ParameterError(SuspensionError, ValueError):
    """A parameter value has the wrong type or lies outside its allowed range.

    The message names the source (file or override), the node section, the key, the value
    given, the allowed range and the unit, so that a user can fix it without reading code.
    """


class ScenarioError(SuspensionError):
    """A scenario file cannot be read or has the wrong structure."""
