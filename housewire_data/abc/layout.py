"""An ABC chunk as it is distributed: ``obj/`` and ``feat/``, one folder per model.

``ABC_DIR/obj/00000002/00000002_1ffb81a71e5b402e966b9341_trimesh_001.obj``
pairs with ``ABC_DIR/feat/00000002/00000002_1ffb81a71e5b402e966b9341_features_001.yml``
(``<8-digit id>_<hash>_<kind>_<variant>``): the archives
``abc_NNNN_obj_v00.7z`` and ``abc_NNNN_feat_v00.7z`` extracted into ``obj/`` and ``feat/``.
"""

from __future__ import annotations

import os
from pathlib import Path

from housewire_data.format.errors import FormatError

__all__ = ["features_path", "mesh_path", "model_id", "model_inputs"]


def _first(folder: Path, marker: str, ext: str) -> Path | None:
    names = sorted(n for n in os.listdir(folder) if marker in n and n.endswith(ext))
    return folder / names[0] if names else None


def model_inputs(root: str | Path) -> list[Path]:
    """One input per model folder, in id order: its mesh (``obj/<id>/*_trimesh_*.obj``),
    or where it has none its feature file (``feat/<id>/*_features_*.yml``), or the
    empty ``obj/<id>`` folder itself; the build records why those have no house.

    Raises
    ------
    FormatError
        ``root`` has no ``obj/`` or no ``feat/`` folder, or no model folders.
    """
    root = Path(root)
    if not (root / "obj").is_dir() or not (root / "feat").is_dir():
        raise FormatError(f"{root}: not an ABC chunk (expected the folders obj/ and feat/, one folder per model in each)")
    ids = sorted({d for sub in ("obj", "feat") for d in os.listdir(root / sub) if (root / sub / d).is_dir()})
    if not ids:
        raise FormatError(f"{root}: no model folders under obj/ or feat/")
    out = []
    for i in ids:
        obj_dir = root / "obj" / i
        found = _first(obj_dir, "_trimesh_", ".obj") if obj_dir.is_dir() else None
        if found is None and (root / "feat" / i).is_dir():
            found = _first(root / "feat" / i, "_features_", ".yml")
        out.append(found or obj_dir)
    return out


def features_path(mesh: Path) -> Path:
    """The feature file of a mesh: ``obj/<id>/<id>_<hash>_trimesh_<v>.obj`` to
    ``feat/<id>/<id>_<hash>_features_<v>.yml``."""
    name = mesh.name.replace("_trimesh_", "_features_").removesuffix(".obj") + ".yml"
    return mesh.parent.parent.parent / "feat" / mesh.parent.name / name


def mesh_path(features: Path) -> Path:
    """The mesh of a feature file (the inverse of :func:`features_path`)."""
    name = features.name.replace("_features_", "_trimesh_").removesuffix(".yml") + ".obj"
    return features.parent.parent.parent / "obj" / features.parent.name / name


def model_id(path: Path) -> int:
    """The model id: the name of the model's folder (8 digits in ABC).

    Raises
    ------
    FormatError
        The folder's name is not a number.
    """
    folder = path if path.suffix not in (".obj", ".yml") else path.parent
    if not folder.name.isdigit():
        raise FormatError(f"model folder {folder.name!r} is not a numeric ABC id")
    return int(folder.name)
