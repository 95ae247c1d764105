"""``hwire``: the command group, and the one place user errors are reported.

Commands live by area (:mod:`hwire.data`, :mod:`hwire.bench`,
:mod:`hwire.model`, :mod:`hwire.study`); each parses its options and makes one library call.
Every :class:`housewire_data.HousewireError` becomes a one-line message on
stderr and exit status 1, never a traceback. (The folder ``cli/`` installs as
the package ``hwire``.)
"""

from __future__ import annotations

import sys

import click

from housewire_data.format.errors import HousewireError
from housewire_data.format.version import __version__

__all__ = ["main", "HwireGroup"]


class HwireGroup(click.Group):
    """A click group that reports housewire errors as one line."""

    def invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except HousewireError as e:
            click.echo(f"hwire: error: {e}", err=True)
            sys.exit(1)


@click.group(cls=HwireGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="hwire")
def main() -> None:
    """housewire: 3D house wireframes with semantics, from RPLAN plans to benchmarks."""


from .bench import bench_cmd, table_cmd  # noqa: E402  (the commands register on main once it exists)
from .data import DATA_COMMANDS  # noqa: E402
from .model import pack_cmd, train_group  # noqa: E402
from .sample import sample_cmd  # noqa: E402
from .study import study_group  # noqa: E402

for _cmd in (*DATA_COMMANDS, bench_cmd, table_cmd, train_group, sample_cmd, pack_cmd, study_group):
    main.add_command(_cmd)

if __name__ == "__main__":  # pragma: no cover
    main()
