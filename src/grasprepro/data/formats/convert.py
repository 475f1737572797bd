"""Convert every Cornell PCD of a dataset folder into its depth TIFF, in parallel."""

from __future__ import annotations

import hashlib
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pandas as pd

from grasprepro.atomic import atomic_path
from grasprepro.data.formats import cornell


def _convert_one(job: tuple[str, str, str]) -> tuple[str, str]:
    image_id, pcd, tiff = job
    cornell.convert_pcd_file(pcd, tiff)
    return image_id, hashlib.md5(Path(tiff).read_bytes()).hexdigest()


def convert_all(root: str | Path, manifest: str | Path, workers: int = 1) -> pd.DataFrame:
    """Convert each ``pcdXXXX.txt`` to ``pcdXXXXd.tiff``; write a manifest (image_id, tiff, md5)."""
    jobs = [(i, str(cornell.path_of(root, i, ".txt")), str(cornell.path_of(root, i, "d.tiff"))) for i in cornell.image_ids(root)]
    if workers > 1:
        with ProcessPoolExecutor(workers) as pool:
            results = list(pool.map(_convert_one, jobs, chunksize=4))
    else:
        results = [_convert_one(job) for job in jobs]
    frame = pd.DataFrame([(i, str(Path(t).relative_to(root)), md5) for (i, _, t), (_, md5) in zip(jobs, results)],
                         columns=["image_id", "tiff", "md5"])
    with atomic_path(manifest) as tmp:
        frame.to_csv(tmp, index=False)
    return frame
