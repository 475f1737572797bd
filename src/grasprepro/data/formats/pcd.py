"""Cornell's point clouds: the ASCII PCD files (``pcdXXXX.txt``) read and written strictly, and their depth.

A point's ``index`` addresses a pixel of Cornell's 640x480 image (row = index // 640, col = index % 640); its depth
is sqrt(x² + y² + z²) / 1000 metres (:func:`pcd_depth`, the missing pixels left at 0: the readers inpaint them,
:func:`grasprepro.data.formats.cornell.pcd_to_depth` and :func:`grasprepro.data.formats.images.read_depth`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from grasprepro import GraspReproError
from grasprepro.atomic import atomic_path

#: The image a Cornell point cloud's indices address.
WIDTH, HEIGHT = 640, 480


def write_pcd(path: str | Path, points: np.ndarray) -> None:
    """Write an ASCII PCD with fields ``x y z rgb index`` (points as an (N, 5) array)."""
    points = np.asarray(points)
    header = (
        "# .PCD v.7 - Point Cloud Data file format\n"
        "FIELDS x y z rgb index\nSIZE 4 4 4 4 4\nTYPE F F F F U\nCOUNT 1 1 1 1 1\n"
        f"WIDTH {len(points)}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {len(points)}\nDATA ascii\n"
    )
    frame = pd.DataFrame({
        "x": points[:, 0], "y": points[:, 1], "z": points[:, 2], "rgb": points[:, 3], "index": points[:, 4].astype(np.int64),
    })
    with atomic_path(path) as tmp:
        with open(tmp, "w") as handle:
            handle.write(header)
            frame.to_csv(handle, sep=" ", header=False, index=False, float_format="%.6g", lineterminator="\n")


def read_pcd(path: str | Path) -> pd.DataFrame:
    """Read an ASCII PCD into a frame with columns ``x y z rgb index``; errors name the file and line."""
    path = Path(path)
    if not path.exists():
        raise GraspReproError(f"{path}: point cloud file missing")
    header: dict[str, list[str]] = {}
    with open(path, "r", errors="strict") as handle:
        lineno = 0
        for raw in handle:
            lineno += 1
            line = raw.strip()
            if not line or line.startswith("#"):
                continue
            key, *values = line.split()
            header[key.upper()] = values
            if key.upper() == "DATA":
                break
        else:
            raise GraspReproError(f"{path}: PCD header has no DATA line")
    if header["DATA"] != ["ascii"]:
        raise GraspReproError(f"{path}:{lineno}: only ASCII PCD is supported, got DATA {' '.join(header['DATA'])}")
    fields = [f.lower() for f in header.get("FIELDS", [])]
    if fields[:3] != ["x", "y", "z"] or "index" not in fields:
        raise GraspReproError(f"{path}: PCD FIELDS must start with x y z and include index, got {fields}")
    try:
        frame = pd.read_csv(path, sep=r"\s+", skiprows=lineno, header=None, names=fields, dtype=np.float64, engine="c")
    except (ValueError, pd.errors.ParserError) as error:
        raise GraspReproError(f"{path}: malformed PCD point data ({error})") from None
    if len(header.get("POINTS", [])) != 1 or not header["POINTS"][0].isdigit():
        raise GraspReproError(f"{path}: PCD header needs one POINTS count (to tell a whole file from a truncated one), "
                              f"got {header.get('POINTS')}")
    expected = int(header["POINTS"][0])
    if len(frame) != expected:
        raise GraspReproError(f"{path}: header says POINTS {expected} but {len(frame)} points follow (truncated?)")
    if frame[["x", "y", "z", "index"]].isna().any().any():
        bad = int(frame[["x", "y", "z", "index"]].isna().any(axis=1).to_numpy().argmax())
        raise GraspReproError(f"{path}:{lineno + 1 + bad}: missing value in point row")
    return frame


def pcd_depth(frame: pd.DataFrame, shape: tuple[int, int] = (HEIGHT, WIDTH), source: str = "<pcd>") -> np.ndarray:
    """Depth in metres from PCD points: row = index // width, col = index % width; pixels without a point are 0."""
    height, width = shape
    index = frame["index"].to_numpy().astype(np.int64)
    if (index < 0).any() or (index >= height * width).any():
        raise GraspReproError(f"{source}: point index outside a {width}x{height} image")
    depth = np.zeros(height * width, dtype=np.float32)
    depth[index] = np.sqrt(frame["x"] ** 2 + frame["y"] ** 2 + frame["z"] ** 2).to_numpy() / 1000.0
    return depth.reshape(height, width)
