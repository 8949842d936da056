"""Errors of operator input: a bad recorded file, a missing device."""

from smart.errors import SmartError


class OperatorInputError(SmartError):
    """Operator input cannot be read: the message says where and why."""
