"""The error of an option whose optional package is not installed."""

from __future__ import annotations


class MissingPackage(ValueError):
    """An option needs a package that is not installed; the message says what to install."""
