"""One registry per concept a preset table selects: object motions, sensors, …

A ``Registry`` is a preset table with a selector key (``[object] motion = "path"``,
``[sensor] model = "vision"``) and the classes it can select. Each class is a
frozen keyword-only dataclass whose fields declare their keys (``keys.key``: type,
range, default, GUI control) and which builds what a run needs (``build``).
Adding one is one class plus one ``register`` line; preset validation, ``--set``,
the GUI's controls and the session all read the registry.

A ``Section`` is a table without a selector, one class (``[nullspace]``, ``[contact]``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from . import keys
from .schema import REQUIRED, Table


@dataclass
class Registry:
    """The classes table ``[table]`` selects by its key ``selector``.

    absent:  the entry a preset without the table gets (None: the table is required)
    default: the entry a table without the selector key gets (None: the key is required)
    examples: entry name → a shipped preset whose table shows that entry (the GUI's starting values)
    """

    table: str
    selector: str
    absent: str | None = None
    default: str | None = None
    entries: dict[str, type] = field(default_factory=dict)
    examples: dict[str, str] = field(default_factory=dict)
    placed: dict[str, str] = field(default_factory=dict)  # entry name → its key placing it (``register``)

    def register(self, name: str, cls: type, example: str | None = None, placed_by: str | None = None) -> type:
        """Add ``cls`` under ``name``; its instances answer ``getattr(obj, selector) == name``.

        The GUI starts the entry from ``example`` (a shipped preset using it) or, without one,
        from the class's defaults: then every key needs a default. ``placed_by``: the key (points,
        m from X(0)) whose shift moves the entry, so that the GUI starts it where the object is (an
        oscillation chosen on Fig. 9 starts at the LED, not 0.75 m right of X(0) as in Fig. 4).
        """
        if example is None and any(k.default is REQUIRED for k in keys.keys(cls).values()):
            raise ValueError(f"{self.table} entry '{name}': give every key a default, or an example preset")
        setattr(cls, self.selector, name)
        self.entries[name] = cls
        if example is not None:
            self.examples[name] = example
        if placed_by is not None:
            self.placed[name] = placed_by
        return cls

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.entries)

    def read(self, parent: Table) -> Any:
        """The instance ``parent``'s table describes, every key checked (PresetError naming it)."""
        table = parent.take_table(self.table, required=self.absent is None)
        if table is None:
            return self.entries[self.absent]()
        return self.read_table(table)

    def read_table(self, table: Table) -> Any:
        """The instance one table describes (``read``'s work, for a table found elsewhere: ``[[objects]]``)."""
        name = table.take_str(self.selector, self.default or REQUIRED, choices=self.names)
        instance = keys.read(self.entries[name], table, finish=False)
        known = {k for cls in self.entries.values() for k in keys.keys(cls)}
        for k in table.data:
            if k not in table.used:
                table.fail(k, f"not used by {self.selector} '{name}'" if k in known else "unknown key")
        return instance


@dataclass(frozen=True)
class Section:
    """A table read into one class; absent, the class's defaults."""

    table: str
    cls: type

    def read(self, parent: Table) -> Any:
        table = parent.take_table(self.table) or Table({}, parent.source, parent.key(self.table), parent.dim)
        return keys.read(self.cls, table)
