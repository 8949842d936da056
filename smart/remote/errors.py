"""The remote cell's root exception."""

from smart.errors import SmartError


class RemoteError(SmartError):
    """A served cell refused the task, went silent, or answered what the task cannot use."""
