"""The object catalogue: coverage of the thesis dataset, valid geometry, seeded sampling."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from holigrasp.affordances import AFFORDANCES, THESIS_COUNTS
from holigrasp.catalogue.catalogue import (
    DEFAULT_CATALOGUE,
    MATERIALS,
    CatalogueError,
    load_catalogue,
    sample_instance,
    sample_instances,
)

pytestmark = pytest.mark.unit

THESIS_LIKE = [
    "cup", "mug", "bowl", "plate", "frying_pan", "pot", "teapot", "drinking_glass", "water_bottle",
    "spray_bottle", "flask", "soda_can", "cereal_box", "milk_carton", "juice_carton", "toothpaste_tube",
    "squeeze_bottle", "jar", "knife", "spoon", "fork", "spatula", "ladle", "hammer", "screwdriver", "wrench",
    "brush", "ball", "tennis_ball", "rubber_duck", "toy_car", "building_block", "salt_shaker", "cuboid_shaker",
    "potato_box", "cleaning_spray", "sponge", "coat_hanger", "s_hook",
]  # fmt: skip


def test_catalogue_covers_the_thesis_objects(catalogue):
    assert len(catalogue.categories) >= 40
    assert set(THESIS_LIKE) <= set(catalogue.categories)
    labelled = {a for c in catalogue.categories.values() for a in c.affordances}
    assert labelled == set(AFFORDANCES)
    assert set(catalogue.materials) == set(MATERIALS)


def test_every_category_builds_closed_part_meshes(catalogue):
    for name in catalogue.categories:
        instance = sample_instance(catalogue, name, 0, seed=3)
        meshes = instance.meshes()
        assert list(meshes) == [p.name for p in instance.parts]
        lowest = min(m.bounds[0, 2] for m in meshes.values())
        assert lowest == pytest.approx(0.0, abs=1e-9), name  # rests on the table plane
        for part, mesh in meshes.items():
            assert mesh.is_watertight, f"{name}.{part}"
            assert mesh.volume > 0, f"{name}.{part}"


def test_sampled_sizes_stay_in_their_ranges(catalogue):
    spec = catalogue.categories["ball"].shape["radius"]
    for i in range(10):
        ball = sample_instance(catalogue, "ball", i, seed=i)
        r = ball.shape["radius"]
        assert spec[0] <= r <= spec[1]
        extents = ball.meshes()["body"].extents
        np.testing.assert_allclose(extents, 2 * r, rtol=0.02)  # icosphere vertices lie on the sphere


def test_sampling_is_seeded_and_independent_of_other_categories(catalogue):
    alone = sample_instances(catalogue, seed=5, categories=["mug"])
    within = [i for i in sample_instances(catalogue, seed=5) if i.category == "mug"]
    assert alone == within
    other_seed = sample_instances(catalogue, seed=6, categories=["mug"])
    assert alone != other_seed


def test_default_dataset_resembles_table_0_9(catalogue):
    instances = sample_instances(catalogue, seed=0)
    views = 4  # params.yaml render.views_per_instance
    n = len(instances) * views
    assert len(instances) >= 60 and 250 <= n <= 280
    ours = np.array([sum(a in i.affordances for i in instances) * views / n for a in AFFORDANCES])
    thesis = np.array([THESIS_COUNTS[a][0] / sum(THESIS_COUNTS[a]) for a in AFFORDANCES])
    assert np.corrcoef(ours, thesis)[0, 1] > 0.85
    order = [AFFORDANCES[i] for i in np.argsort(ours)]
    assert {"Spraying", "Cutting"} <= set(order[:5])
    assert "Pouring" in order[-3:]


def _write_catalogue(tmp_path, edit):
    raw = yaml.safe_load(DEFAULT_CATALOGUE.read_text())
    edit(raw)
    path = tmp_path / "objects.yaml"
    path.write_text(yaml.safe_dump(raw))
    return path


@pytest.mark.parametrize(
    "edit, expected",
    [
        (lambda r: r["categories"]["mug"]["parts"]["body"].update(material="granite"),
         "categories.mug.parts.body.material: unknown material 'granite'"),
        (lambda r: r["categories"]["mug"].update(affordances=["Flying"]), "unknown affordance 'Flying'"),
        (lambda r: r["categories"]["mug"].update(template="blob"), "categories.mug.template: unknown template"),
        (lambda r: r["categories"]["mug"]["parts"]["handle"].update(colour="lid"), "no part named 'lid'"),
        (lambda r: r["categories"]["mug"].update(poses={"flying": 1.0}), "poses must map"),
    ],
)  # fmt: skip
def test_bad_catalogue_entries_are_named(tmp_path, edit, expected):
    with pytest.raises(CatalogueError, match=expected.replace("(", r"\(").replace(".", r"\.")):
        load_catalogue(_write_catalogue(tmp_path, edit))


def test_parts_must_match_the_template(tmp_path):
    path = _write_catalogue(tmp_path, lambda r: r["categories"]["mug"]["parts"].pop("handle"))
    with pytest.raises(CatalogueError, match="builds parts"):
        sample_instance(load_catalogue(path), "mug", 0, seed=0)


def test_unknown_category_is_rejected(catalogue):
    with pytest.raises(CatalogueError, match="unknown categories"):
        sample_instances(catalogue, seed=0, categories=["unicorn"])
