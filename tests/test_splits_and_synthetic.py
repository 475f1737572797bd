"""The synthetic generator's labels (split tests: tests/test_splits.py)."""

import hashlib

import numpy as np
import pytest

from grasprepro import GraspReproError
from grasprepro.data.formats import jacquard, open_dataset
from grasprepro.data.formats.images import read_gray
from grasprepro.data.synthetic import SynthSettings, generate


def test_synthetic_labels_lie_on_their_object(jacquard_dir):
    index = open_dataset("jacquard", jacquard_dir)
    checked = 0
    for image_id in index.ids[:12]:
        mask = read_gray(jacquard.path_of(jacquard_dir, image_id, "mask.png")) > 0
        for g in index.load(image_id).grasps:
            assert mask[int(round(g.y)), int(round(g.x))], "grasp centre off the object"
            u = np.array([np.cos(g.angle), -np.sin(g.angle)])
            for end in (np.array([g.x, g.y]) + s * u * g.length / 2 for s in (-1, 1)):
                assert not mask[int(round(end[1])), int(round(end[0]))], "jaw end on the object"
            checked += 1
    assert checked > 30


def _tree_digest(root):
    h = hashlib.md5()
    for p in sorted(root.rglob("*")):
        if p.is_file():
            h.update(p.relative_to(root).as_posix().encode())
            h.update(p.read_bytes())
    return h.hexdigest()


def test_same_seed_same_files(tmp_path):
    a, b, c = tmp_path / "a", tmp_path / "b", tmp_path / "c"
    for root, seed in ((a, 1), (b, 1), (c, 2)):
        generate(SynthSettings("multi", 2, seed=seed), root)
    assert _tree_digest(a) == _tree_digest(b)
    assert _tree_digest(a) != _tree_digest(c)


def test_bad_settings():
    with pytest.raises(GraspReproError, match="unknown synthetic format"):
        generate(SynthSettings("coco", 1), "/tmp/never")
