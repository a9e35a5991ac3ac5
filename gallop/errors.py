"""Typed errors of gallop. The CLI maps each to a one-line message and an exit code.

Public names: GallopError, ConfigError, GaitError, InputError, StorageError.
"""


class GallopError(Exception):
    """Base of every error gallop raises on purpose (exit code 2)."""

    exit_code = 2


class ConfigError(GallopError):
    """The configuration has an unknown key, a wrong type or an impossible value."""


class GaitError(GallopError):
    """An unknown gait id or an inconsistent gait definition."""


class InputError(GallopError):
    """A command-line value is out of range or a required file is missing."""


class StorageError(GallopError):
    """An HDF5 file is missing, corrupt, or not a gallop solution."""
