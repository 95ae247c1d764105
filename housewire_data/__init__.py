"""housewire_data: RPLAN plans to 3D house wireframes, and the dataset format."""

__version__ = "0.1.0"

from .errors import FormatError, GeometryError, HousewireError, PlanError, ReadError, VersionError  # noqa: E402
from .format import FORMAT_VERSION, House, HouseSet, Manifest, read_dataset, read_shard, write_dataset, write_shard  # noqa: E402

__all__ = [
    "__version__",
    "FORMAT_VERSION",
    "House",
    "HouseSet",
    "Manifest",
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
]
