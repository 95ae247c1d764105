"""The housewire format: houses in memory and on disk (docs/format.md).

The contract between the packages: the builder writes it, the model reads
and writes it, the bench reads it. It imports nothing else of housewire_data.

=================  =========================================================
module             what it holds
=================  =========================================================
``house``          :class:`House`, :class:`HouseSet`, the semantic codes
``shard``          many houses in one ``.npz`` (a house file is one house)
``dataset``        a directory of shards and its manifest
``published``      the authors' ``NNNNN.npz`` layout, file names to plan ids
``samples``        samples folders and their :class:`SamplesManifest`
``open``           any path a user gives to houses (:func:`open_houses`)
``validate``       every rule of docs/format.md, as problems
``components``     connected components, semantics implied by their order
``order``          the semantic and z-y-x segment orders
``files``          atomic writes, checksums, reproducible archives
``lock``           one writer per output folder (:func:`output_lock`)
``errors``         the error tree
``version``        the package and format versions
=================  =========================================================
"""

from .dataset import DroppedInput, Manifest, read_dataset, write_dataset
from .errors import FormatError, GeometryError, HousewireError, LockError, PlanError, ReadError, UsageError, VersionError
from .house import SEMANTIC_EXTERIOR, SEMANTIC_NAMES, SEMANTIC_ROOF, SEMANTIC_ROOM, House, HouseSet
from .lock import output_lock
from .open import input_kind, open_houses, scan_wireframes
from .samples import SamplesManifest, read_samples_manifest, write_samples_manifest
from .shard import read_shard, write_shard
from .version import FORMAT_VERSION, __version__

__all__ = [
    "__version__",
    "FORMAT_VERSION",
    "SEMANTIC_EXTERIOR",
    "SEMANTIC_ROOM",
    "SEMANTIC_ROOF",
    "SEMANTIC_NAMES",
    "House",
    "HouseSet",
    "Manifest",
    "DroppedInput",
    "SamplesManifest",
    "read_dataset",
    "write_dataset",
    "read_shard",
    "write_shard",
    "read_samples_manifest",
    "write_samples_manifest",
    "input_kind",
    "open_houses",
    "scan_wireframes",
    "HousewireError",
    "FormatError",
    "VersionError",
    "PlanError",
    "GeometryError",
    "ReadError",
    "UsageError",
    "LockError",
    "output_lock",
]
