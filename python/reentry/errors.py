"""The exceptions of the reentry package.

Every message is whole (what was being done, then why); the attributes carry the same
facts for programs.
"""

from __future__ import annotations

from typing import Optional


class SpecError(ValueError):
    """A campaign spec that does not validate.

    Attributes:
        path: the spec file.
        line, column: 1-based position of the offending key or value (None if unknown).
        field: dotted path of the offending field, e.g. ``factors.alpha_deg.count``.
        reason: what is wrong and what is allowed (the message without the position).
    """

    def __init__(
        self,
        message: str,
        path: str,
        line: Optional[int] = None,
        column: Optional[int] = None,
        field: Optional[str] = None,
        reason: Optional[str] = None,
    ) -> None:
        super().__init__(message)
        self.path = path
        self.line = line
        self.column = column
        self.field = field
        self.reason = reason if reason is not None else message


class OptionError(ValueError):
    """An option of ``fly`` or ``fly_many`` that is out of range or does not apply.

    Attributes:
        option: the keyword (or column) the message is about, e.g. ``gamma_deg``.
        row: for ``fly_many``, the row of the input table (None for ``fly``).
    """

    def __init__(self, message: str, option: str, row: Optional[int] = None) -> None:
        super().__init__(message)
        self.option = option
        self.row = row


class CampaignError(RuntimeError):
    """A campaign directory that cannot be run, read or reported: incomplete, damaged,
    foreign, locked by another run, or unreadable.

    Attributes:
        directory: the campaign output directory.
        exit_code: the exit code the ``reentry`` command gives for the same condition
            (2: bad input such as an incomplete or foreign directory or a held lock,
            1: a run-time failure such as an I/O error).
    """

    def __init__(self, message: str, directory: str, exit_code: int) -> None:
        super().__init__(message)
        self.directory = directory
        self.exit_code = exit_code
