"""``hwire bench --conditions``: how often houses satisfy the conditions they
were asked for (docs/conditions.md).

For a samples folder the conditions are the ones its manifest records (one
per house, ``hwire sample --condition``); for a dataset or a shard they are
each house's own stored conditions (room counts, built roof style, footprint),
a check of the roof classifier and the counting that must give 100 % on
built houses. Each house is measured on its geometry: room counts from
``room_type``, the roof style classified from the roof segments, the
footprint bucket from the exterior walls.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from housewire_data.condition import Condition, ConditionError, check_condition, condition_accuracy, house_condition
from housewire_data.condition.check import measure_house
from housewire_data.format.errors import UsageError
from housewire_data.format.open import input_kind, open_houses
from housewire_data.format.samples import SAMPLES_SPLIT, read_samples_manifest

__all__ = ["ConditionReport", "condition_report"]


@dataclass
class ConditionReport:
    """The accuracy of a set of houses on their conditions.

    Attributes
    ----------
    accuracy : dict
        ``{"rooms": %, "roof": %, "footprint": %, "all": %}`` (the JSON
        ``conditions``): per attribute, the percent of the houses whose
        condition constrains it that satisfy it (None where none does);
        ``all``, the percent satisfying their whole condition.
    checks : list of dict
        Per house: its name, its condition, the check (:func:`check_condition`)
        and, for a house that misses, what was ``measured``.
    source : str
        ``"manifest"`` (a samples folder's recorded conditions) or ``"stored"``
        (each house's own).
    """

    path: str
    source: str
    accuracy: dict
    checks: list[dict] = field(default_factory=list)

    def lines(self) -> list[str]:
        def pct(k: str) -> str:
            v = self.accuracy[k]
            return "–" if v is None else f"{v:.2f} %"

        where = "the conditions its manifest records" if self.source == "manifest" else "their own stored conditions"
        failed = [c for c in self.checks if not c["all"]]
        head = (f"conditions of {len(self.checks)} houses ({self.path}; {where}): rooms {pct('rooms')}, "
                f"roof {pct('roof')}, footprint {pct('footprint')}, all {pct('all')}")
        out = [head]
        if failed:
            f = failed[0]
            out.append(f"{len(failed)} houses miss their condition; first: {f['name']}: asked {f['condition']}, "
                       f"measured roof {f['measured']['roof']}, footprint {f['measured']['footprint']}, "
                       f"rooms {f['measured']['rooms']}")
        return out

    def to_json(self) -> dict:
        """The keys a bench report's JSON gains: ``conditions`` and ``condition_checks``."""
        return {"conditions": self.accuracy, "condition_checks": {"source": self.source, "houses": self.checks}}


def condition_report(path: str | Path, split: str | None = None) -> ConditionReport:
    """Check every house at ``path`` against its condition.

    Parameters
    ----------
    path : path
        A samples folder whose manifest records ``conditions``, a dataset, or
        a shard.
    split : str, optional
        For a dataset: one split (default: every split).

    Raises
    ------
    UsageError
        Samples without recorded conditions (unconditional), or published-layout
        files (they store no labels).
    FormatError
        A recorded condition that is not a valid condition.
    """
    path = Path(path)
    kind = input_kind(path)
    if kind == "samples":
        manifest = read_samples_manifest(path)
        if manifest.conditions is None:
            raise UsageError(f"{path}: the manifest records no conditions (unconditional samples); "
                             "sample with hwire sample --condition or --condition-file")
        houses = open_houses(path, SAMPLES_SPLIT)
        try:
            conditions = [Condition.from_dict(c or {}) for c in manifest.conditions]  # None: drawn free
        except ConditionError as e:
            raise ConditionError(f"{path / 'manifest.json'}: {e}") from None
        names = [str(path / f) for f in manifest.files]
        source = "manifest"
    elif kind in ("dataset", "shard"):
        houses = open_houses(path, split)
        conditions = [house_condition(h) for h in houses]
        names = [f"{path}#{i}" for i in range(len(houses))]
        source = "stored"
    else:
        raise UsageError(f"{path}: published-layout files store no conditions; give a samples folder, a dataset "
                         "or a shard")
    checks = []
    for name, house, cond in zip(names, houses, conditions):
        measured: dict = {}
        check = {"name": name, "condition": cond.to_dict(), **check_condition(house, cond, measured)}
        if not check["all"]:  # what was measured, for the houses that miss (each attribute measured once)
            measure_house(house, into=measured)
            check["measured"] = {"rooms": {k: measured["rooms"][k] for k in cond.rooms}, "roof": measured["roof"],
                                 "footprint": measured["footprint"]}
        checks.append(check)
    return ConditionReport(str(path), source, condition_accuracy(checks), checks)
