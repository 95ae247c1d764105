"""housewire_data: RPLAN plans to 3D house wireframes, and the dataset format.

Sub-packages, one concept each (docs/architecture.md):

* :mod:`housewire_data.format`: houses in memory and on disk, the contract
  between the packages (it imports nothing else of housewire_data);
* :mod:`housewire_data.plans`: RPLAN plan files, the synthetic generator;
* :mod:`housewire_data.build`: plans to houses, a folder of plans to a dataset;
* :mod:`housewire_data.condition`: conditions on houses (room program, roof,
  footprint), their language and their checks (imports only the format);
* :mod:`housewire_data.views`: pictures, the viewer page, meshes, exports, summaries.
"""

from .format import (
    FORMAT_VERSION,
    FormatError,
    GeometryError,
    House,
    HouseSet,
    HousewireError,
    Manifest,
    PlanError,
    ReadError,
    UsageError,
    VersionError,
    __version__,
    open_houses,
    read_dataset,
    read_shard,
    write_dataset,
    write_shard,
)

__all__ = [
    "__version__",
    "FORMAT_VERSION",
    "House",
    "HouseSet",
    "Manifest",
    "open_houses",
    "read_dataset",
    "read_shard",
    "write_dataset",
    "write_shard",
    "HousewireError",
    "FormatError",
    "VersionError",
    "PlanError",
    "GeometryError",
    "ReadError",
    "UsageError",
]
