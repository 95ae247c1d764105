"""Validation of any path a user gives: any housewire input, or a folder of RPLAN plans.

Plan folders are checked by the RPLAN reader (:mod:`housewire_data.plans.check`);
everything else by the format's rules (:mod:`housewire_data.format.validate`),
and a samples manifest's ``conditions`` by :class:`housewire_data.condition.Condition`
(the format package may not import it).
"""

from __future__ import annotations

from pathlib import Path

from housewire_data.condition import Condition, ConditionError
from housewire_data.format.errors import HousewireError
from housewire_data.format.samples import is_samples_folder, read_samples_manifest
from housewire_data.format.validate import Problem, validate_houses_path
from housewire_data.plans.check import is_plan_folder, validate_plan_folder

__all__ = ["condition_problems", "validate_path"]


def condition_problems(folder: str | Path) -> list[Problem]:
    """One problem per recorded condition of a samples folder that is not a
    valid condition (docs/conditions.md); none for a manifest without them."""
    path = Path(folder) / "manifest.json"
    try:
        conditions = read_samples_manifest(folder).conditions or []
    except HousewireError:
        return []  # the format's own checks report an unreadable manifest
    out = []
    for i, c in enumerate(conditions):
        try:
            Condition.from_dict(c or {})  # None: a house drawn without a condition
        except ConditionError as e:
            out.append(Problem(str(path), f"conditions[{i}]: {e}"))
    return out


def validate_path(path: str | Path) -> list[Problem]:
    """Every problem of ``path``: a dataset directory, a samples folder, a
    shard, a house file, a folder of published-layout files, or a folder of
    RPLAN PNGs. Never raises on bad content; an empty list means valid."""
    path = Path(path)
    if path.is_dir() and not (path / "manifest.json").exists() and is_plan_folder(path):
        return validate_plan_folder(path)
    problems = validate_houses_path(path)
    if is_samples_folder(path):
        problems += condition_problems(path)
    return problems
