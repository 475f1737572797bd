"""Readers and writers for the native dataset formats, behind one index type.

:func:`open_dataset` indexes a dataset folder; the :class:`DatasetIndex` it returns
lists the images, says where their object ids come from (or why there are none), and
loads one image at a time. Nothing falls back silently: an object-wise split calls
:meth:`DatasetIndex.require_objects`, which either covers every image or raises.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from grasprepro import GraspReproError
from grasprepro.data.formats import cornell, jacquard, multi, rectfiles
from grasprepro.data.formats.sample import GraspSample

FORMATS = ("cornell", "jacquard", "multi")
JACQUARD_OBJECT_SOURCE = "folder name (Jacquard: <obj>/<i>_<obj>_RGB.png)"


@dataclass
class DatasetIndex:
    """The images of one dataset folder: ids in sorted order, their objects, and a loader.

    ``objects`` maps image id → object id, or is None when the dataset has no object ids
    (Cornell without ``z.txt``; the multi-object set). ``object_source`` says where the
    ids come from, or why there are none and how to get them. A loaded sample's
    ``object_id`` is its object id; it is the image id itself only when ``objects`` is None.
    """

    format: str
    root: Path
    ids: list[str]
    objects: dict[str, str] | None
    object_source: str
    jacquard_depth: str = "perfect"
    files: dict[str, multi.MultiFiles] | None = field(default=None, repr=False)  # multi: discovered paths
    _known: frozenset[str] = field(default=frozenset(), init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        self._known = frozenset(self.ids)

    def require_objects(self) -> dict[str, str]:
        """The image → object mapping for exactly the images of ``ids``, or a GraspReproError saying what is missing."""
        if self.objects is None:
            raise GraspReproError(f"{self.format} dataset {self.root} has no object ids: {self.object_source}")
        missing = [i for i in self.ids if i not in self.objects]
        if missing:
            more = f" (and {len(missing) - 1} more images)" if len(missing) > 1 else ""
            raise GraspReproError(f"{self.object_source}: no object id for image {missing[0]}{more}")
        return {i: self.objects[i] for i in self.ids}

    def image_files(self, image_id: str) -> tuple[Path, Path]:
        """The RGB and depth files of one image, as its format lays them out (Jacquard: the index's depth kind)."""
        if image_id not in self._known:
            raise GraspReproError(f"{self.root}: no image {image_id!r} in this {self.format} dataset")
        if self.format == "cornell":
            return cornell.image_files(self.root, image_id)
        if self.format == "jacquard":
            return jacquard.image_files(self.root, image_id, self.jacquard_depth)
        files = (self.files or {}).get(image_id) or multi.paths_of(self.root, image_id)
        return files.rgb, files.depth

    def load(self, image_id: str) -> GraspSample:
        """One image of the index."""
        if image_id not in self._known:
            raise GraspReproError(f"{self.root}: no image {image_id!r} in this {self.format} dataset")
        if self.format == "cornell":
            return cornell.load_sample(self.root, image_id, self.objects)
        if self.format == "jacquard":
            return jacquard.load_sample(self.root, image_id, self.jacquard_depth)
        return multi.load_sample(self.root, image_id, (self.files or {}).get(image_id))


def _cornell_objects(root: Path) -> tuple[dict[str, str] | None, str]:
    objects = cornell.read_object_ids(root)
    if objects is not None:
        path = cornell.object_ids_path(root)
        reading = f" ({cornell.INDEX_READING})" if path.name == cornell.OBJECT_LIST_FILE else ""
        return objects, f"{path}{reading}"
    path = cornell.z_path(root)
    return None, (
        f"{path} is missing; get z.txt from the Cornell dataset's processed-data files "
        f"(described in the second part of its README) and place it at resources/datasets/<name>/z.txt "
        f"(here: {path}), or the object list {cornell.OBJECT_LIST_FILE} (config/datasets.yaml) at "
        f"{cornell.object_list_path(root)}"
    )


def open_dataset(fmt: str, root: str | Path, jacquard_depth: str = "perfect") -> DatasetIndex:
    """Index a dataset folder in one of the native formats (``cornell``, ``jacquard``, ``multi``)."""
    root = Path(root)
    if fmt not in FORMATS:
        raise GraspReproError(f"unknown dataset format {fmt!r}; expected one of {', '.join(FORMATS)}")
    if not root.is_dir():
        raise GraspReproError(f"{root}: dataset folder missing")
    if fmt == "cornell":
        objects, source = _cornell_objects(root)
        return DatasetIndex(fmt, root, cornell.image_ids(root), objects, source)
    if fmt == "jacquard":
        jacquard.check_depth_kind(jacquard_depth)
        ids = jacquard.image_ids(root)
        return DatasetIndex(fmt, root, ids, {i: jacquard.object_of(i) for i in ids}, JACQUARD_OBJECT_SOURCE, jacquard_depth)
    files = multi.discover(root)
    source = "none: the multi-object Cornell set has no object ids (several objects per image)"
    return DatasetIndex(fmt, root, sorted(files), None, source, files=files)


def _positive_file(index: DatasetIndex, image_id: str, files: dict[str, multi.MultiFiles]) -> Path:
    """The file holding the positive rectangles of one image."""
    if index.format == "cornell":
        return cornell.path_of(index.root, image_id, "cpos.txt")
    if index.format == "jacquard":
        return jacquard.path_of(index.root, image_id, "grasps.txt")
    return files[image_id].annotation


def count_rectangles(index: DatasetIndex) -> int:
    """Valid positive rectangles over all images of the index (NaN rectangles not counted); images are not decoded."""
    files = index.files if index.files is not None or index.format != "multi" else multi.discover(index.root)
    read = jacquard.read_grasp_file if index.format == "jacquard" else rectfiles.read_rectangle_file
    return sum(len(read(_positive_file(index, image_id, files or {}))[0]) for image_id in index.ids)
