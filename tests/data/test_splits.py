"""Named splits: folds, the public code's order, the summary of objects per part, and no object leaks."""

import pytest

from grasprepro import GraspReproError
from grasprepro.data.splits import SplitSettings, fold_summary, make_folds, read_manifest, split_summary, write_manifest

IDS = [f"img{i:02d}" for i in range(20)]
OBJECTS = {i: f"obj{int(i[3:]) // 4}" for i in IDS}


def settings(mode: str, k: int = 4, seed: int = 3, test_fraction: float = 0.0, **extra) -> SplitSettings:
    return SplitSettings("s", mode, k, seed, test_fraction, **extra)


@pytest.mark.parametrize("mode", ["image", "object", "sequential"])
def test_folds_are_disjoint_and_cover(mode):
    folds = make_folds(IDS, OBJECTS, settings(mode, test_fraction=0.2))
    tests = {tuple(sorted(f.loc[f.split == "test", "image_id"])) for f in folds}
    assert len(tests) == 1  # the same held-out test set in every fold
    vals = [set(f.loc[f.split == "val", "image_id"]) for f in folds]
    test = set(next(iter(tests)))
    assert set().union(*vals) | test == set(IDS)
    assert sum(len(v) for v in vals) + len(test) == len(IDS)
    for f in folds:
        assert set(f.image_id) == set(IDS)
        assert not set(f.loc[f.split == "train", "image_id"]) & set(f.loc[f.split == "val", "image_id"])


def test_object_wise_folds_never_share_an_object_and_the_summary_says_so():
    split = settings("object", k=4, seed=1, test_fraction=0.2)
    folds = make_folds(IDS, OBJECTS, split)
    summary = split_summary(folds, split, "d", "z.txt")
    for f, s in zip(folds, summary["folds"]):
        assert not set(f.loc[f.split == "train", "object_id"]) & set(f.loc[f.split == "val", "object_id"])
        assert s["shared_objects"] == {"train-val": 0, "train-test": 0, "val-test": 0}
        assert sum(s["objects"].values()) == 5  # 20 images of 5 objects (4 views each)
        assert s["objects"]["test"] == 1 and s["images"]["test"] == 4


def test_image_wise_folds_share_objects_and_the_summary_counts_them():
    split = settings("image", k=2, seed=0)
    summary = split_summary(make_folds(IDS, OBJECTS, split), split, "d", "z.txt")
    assert summary["folds"][0]["shared_objects"]["train-val"] > 0  # allowed (and visible) in image mode


def test_a_leaking_object_split_is_an_error():
    split = settings("object", k=2, seed=0)
    folds = make_folds(IDS, OBJECTS, split)
    folds[0].loc[0, "object_id"] = folds[0].loc[folds[0].split == "val", "object_id"].iloc[0]  # corrupt one row
    folds[0].loc[0, "split"] = "train"
    with pytest.raises(GraspReproError, match="objects shared between parts"):
        split_summary(folds, split, "d", "z.txt")


def test_object_mode_without_object_ids_is_an_error():
    with pytest.raises(GraspReproError, match="without object ids"):
        make_folds(IDS, None, settings("object"))
    with pytest.raises(GraspReproError, match="img19 has no object id"):
        make_folds(IDS, {i: OBJECTS[i] for i in IDS[:-1]}, settings("object"))


def test_ordered_split_is_the_public_codes_first_90_percent():
    ids = [f"obj/{i}_obj" for i in range(31)]
    (fold,) = make_folds(list(reversed(ids)), None, SplitSettings("public", "ordered", train_fraction=0.9))
    ordered = sorted(ids)
    assert fold.loc[fold.split == "train", "image_id"].tolist() == ordered[:27]  # floor(0.9 * 31) = 27
    assert fold.loc[fold.split == "val", "image_id"].tolist() == ordered[27:]
    assert fold_summary(fold)["objects"] is None  # no object ids: none counted


@pytest.mark.parametrize(("block", "fragment"), [
    ({"mode": "ordered", "train_fraction": 0.9, "k": 5}, "one fold"),
    ({"mode": "ordered"}, "train_fraction"),
    ({"mode": "ordered", "train_fraction": 0.9, "seed": 3}, "does not shuffle"),
    ({"mode": "image", "k": 1, "seed": 0, "test_fraction": 0.0}, "k >= 2"),
    ({"mode": "image", "k": 5, "seed": 0, "test_fraction": 0.0, "train_fraction": 0.9}, "only for mode 'ordered'"),
    ({"mode": "random", "k": 5}, "mode"),
    ({"mode": "image", "k": 5, "folds": 5}, "unknown key"),
    ({"mode": "object", "k": 5}, r"needs \['seed', 'test_fraction'\] \(no defaults\)"),
    ({"mode": "image", "seed": 0, "test_fraction": 0.2}, r"needs \['k'\]"),
])
def test_split_settings_errors_name_the_key(block, fragment):
    with pytest.raises(GraspReproError, match=fragment):
        SplitSettings.from_config("s", block)


def test_folds_are_deterministic_and_seed_dependent():
    a = make_folds(IDS, OBJECTS, settings("image", seed=3))
    b = make_folds(IDS, OBJECTS, settings("image", seed=3))
    c = make_folds(IDS, OBJECTS, settings("image", seed=4))
    assert all(x.equals(y) for x, y in zip(a, b))
    assert not all(x.equals(y) for x, y in zip(a, c))


def test_manifest_round_trip_and_errors(tmp_path):
    fold = make_folds(IDS, OBJECTS, settings("image", k=2, seed=0))[0]
    write_manifest(fold, tmp_path / "fold0.csv")
    assert read_manifest(tmp_path / "fold0.csv").equals(fold)
    (tmp_path / "bad.csv").write_text("image_id,object_id,split\na,b,train\nc,d,holdout\n")
    with pytest.raises(GraspReproError, match="bad.csv:3: unknown part 'holdout'"):
        read_manifest(tmp_path / "bad.csv")
    with pytest.raises(GraspReproError, match="cannot make 5 folds"):
        make_folds(IDS[:4], OBJECTS, settings("image", k=5))


def test_train_share_is_the_nominal_share_of_the_labelled_images_a_run_trains_on():
    assert settings("image", k=5).train_share == 0.8  # 4 of 5 folds
    assert settings("object", k=5, test_fraction=0.2).train_share == pytest.approx(0.64)  # 4/5 of the 80% left
    assert SplitSettings("public-order", "ordered", train_fraction=0.9).train_share == 0.9
    assert (settings("image", k=5).folds, SplitSettings("o", "ordered", train_fraction=0.9).folds) == (5, 1)


def test_split_settings_from_a_summary_need_every_key():
    block = settings("image", k=5).as_dict()
    assert SplitSettings.from_dict(block) == settings("image", k=5)
    with pytest.raises(GraspReproError, match=r"splits/s: expected the keys .*'test_fraction'"):
        SplitSettings.from_dict({k: v for k, v in block.items() if k != "test_fraction"}, "splits/s")


def test_a_run_identity_records_its_split_and_an_older_one_is_an_error():
    from grasprepro.provenance import RunIdentity

    run = RunIdentity.of_split("cornell", settings("object", k=5, test_fraction=0.2), 3, 1, "grcnn")
    assert (run.split, run.split_mode, run.split_folds, run.split_train_share) == ("s", "object", 5, pytest.approx(0.64))
    assert RunIdentity.from_dict(run.as_dict()) == run
    older = {k: v for k, v in run.as_dict().items() if not k.startswith("split_") or k == "split_mode"}
    with pytest.raises(GraspReproError, match=r"best.pt: run: malformed run identity \(missing \['split_folds', "
                                              r"'split_train_share'\]"):
        RunIdentity.from_dict(older, "best.pt: run")
