"""The one-writer lock of an output folder, as the commands that write one use it."""

from __future__ import annotations

import contextlib
import shlex
import sys
from collections.abc import Iterator
from pathlib import Path

import click

__all__ = ["locked_output"]


@contextlib.contextmanager
def locked_output(out: Path) -> Iterator[None]:
    """Hold ``out``'s lock (:func:`housewire_data.format.lock.output_lock`) for the block; say on
    stderr when it took over the stale lock of a run that is gone. A live lock raises
    :class:`~housewire_data.format.errors.LockError`, which ``hwire`` prints as one line."""
    from housewire_data.format.lock import output_lock

    with output_lock(out, command="hwire " + shlex.join(sys.argv[1:])) as stale:
        if stale is not None:
            click.echo(f"hwire: note: {out}: took over the lock of a run that is gone ({stale.describe()})", err=True)
        yield
