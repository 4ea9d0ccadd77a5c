"""Exceptions of the ``planners`` package (bad requests and bugs; expected failures are statuses)."""

from __future__ import annotations


class PlannersError(Exception):
    """Root of every error raised by ``planners`` for a bad request."""


class InvalidRequestError(PlannersError):
    """A planning request that cannot be served as given (names the valid choices)."""
