"""What a reader returns: the rooms it built and everything it skipped, with why.

Nothing is dropped silently: a reader that cannot use an item (a piece outside
every room, an unknown catalogue id, a truncated archive) records a
:class:`Skipped` and goes on; ``furnish corpus stats`` counts them by reason.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

__all__ = ["Skipped", "ReaderResult"]


@dataclass(frozen=True)
class Skipped:
    """One item a reader could not use.

    Attributes
    ----------
    source : str
        The file (and member) it came from.
    item : str
        What was skipped (a piece's name and id, a room, a whole file).
    reason : str
        Short machine-countable reason (``"outside every room"``,
        ``"unknown catalogue id"``...).
    detail : str
        Free text for people.
    """

    source: str
    item: str
    reason: str
    detail: str = ""


@dataclass
class ReaderResult:
    """Rooms and skipped items of one reader run."""

    rooms: list = field(default_factory=list)
    skipped: list = field(default_factory=list)
    #: what the source files hold before any placement, e.g. ``{"furniture": 799}``
    source_counts: Counter = field(default_factory=Counter)

    def extend(self, other: "ReaderResult") -> "ReaderResult":
        self.rooms.extend(other.rooms)
        self.skipped.extend(other.skipped)
        self.source_counts.update(other.source_counts)
        return self

    def skip(self, source: str, item: str, reason: str, detail: str = "") -> None:
        self.skipped.append(Skipped(source, item, reason, detail))

    def skipped_by_reason(self) -> dict:
        """``{reason: count}``, most common first."""
        return dict(Counter(s.reason for s in self.skipped).most_common())
