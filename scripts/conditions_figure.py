"""Houses sampled for two (or more) conditions, one row each: the README's picture.

    python scripts/conditions_figure.py SAMPLES_A SAMPLES_B ... [-n 4] [-o docs/img/conditions.png]

Each SAMPLES folder is one ``hwire sample --condition TEXT`` run; a row shows
its first ``-n`` houses, each captioned with its condition and whether it
holds (rooms counted from the decoded room types, the roof classified from
its geometry: ``housewire_data.condition.check_condition``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from housewire_data.condition import Condition, check_condition
from housewire_data.format.open import open_houses
from housewire_data.format.samples import read_samples_manifest
from housewire_data.views.render import render_houses

__all__ = ["main"]


def _caption(c: Condition) -> str:
    rooms = ", ".join(f"{n} {name}" for name, n in c.rooms.items())
    return "; ".join(p for p in (rooms, c.roof and f"{c.roof} roof", c.footprint) if p)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("samples", nargs="+", type=Path)
    ap.add_argument("-n", type=int, default=4, help="houses per row")
    ap.add_argument("-o", "--out", type=Path, default=Path("docs/img/conditions.png"))
    a = ap.parse_args(argv)
    houses, titles = [], []
    for folder in a.samples:
        m = read_samples_manifest(folder)
        hs = open_houses(folder)
        for i in range(min(a.n, len(hs))):
            c = Condition.from_dict(m.conditions[i])
            ok = check_condition(hs[i], c)
            marks = ", ".join(f"{k} {'yes' if v else 'no'}" for k, v in ok.items() if v is not None and k != "all")
            titles.append(f"asked: {_caption(c)}\nholds: {marks}")
            houses.append(hs[i])
    render_houses(houses, a.out, size=(400 * a.n, 480 * len(a.samples)), titles=titles, columns=a.n)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
