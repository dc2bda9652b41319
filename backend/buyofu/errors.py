"""Errors the core raises for bad input. Each names the file, the place and what was expected."""

from __future__ import annotations


class MotionFormatError(ValueError):
    """A capture (or a map, or a truth file) could not be read.

    ``str(err)`` is one line: ``FILE: WHERE: MESSAGE`` (``WHERE`` is a line, byte or field
    and may be empty). It is safe to show to a user: no traceback, no internals.
    """

    def __init__(self, file: str, where: str, message: str) -> None:
        self.file = str(file)
        self.where = where
        self.message = message
        super().__init__(self.__str__())

    def __str__(self) -> str:
        parts = [self.file]
        if self.where:
            parts.append(self.where)
        parts.append(self.message)
        return ": ".join(parts)

    def to_dict(self) -> dict[str, str]:
        """The error as data, for a JSON report.

        Returns
        -------
        dict of str to str
            ``{"file", "where", "message"}``; ``where`` may be empty.
        """
        return {"file": self.file, "where": self.where, "message": self.message}


class ParameterError(ValueError):
    """A segmentation parameter or a body-part request is invalid."""
