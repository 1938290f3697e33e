"""params.yaml validation: every error names the key, the value and what is allowed."""

from __future__ import annotations

import copy

import pytest
import yaml

from holigrasp.params import load_params, parse_params
from holigrasp.schema.base import ParamsError

from conftest import ROOT

pytestmark = pytest.mark.unit


@pytest.fixture()
def raw():
    return yaml.safe_load((ROOT / "params.yaml").read_text())


def test_default_and_test_profiles_load():
    default = load_params(ROOT / "params.yaml")
    tiny = load_params(ROOT / "params.test.yaml")
    assert default.render.views_per_instance == 4
    assert tiny.render.camera.width < default.render.camera.width
    # the tiny profile has exactly the keys of the default one (no drift between the two)
    assert set(tiny.model_dump()) == set(default.model_dump())


def _error(raw) -> str:
    with pytest.raises(ParamsError) as info:
        parse_params(raw, "params.yaml")
    return str(info.value)


def test_unknown_key_is_named(raw):
    raw["render"]["sensor"]["noise_level"] = 3
    assert "render.sensor.noise_level: unknown key" in _error(raw)


def test_wrong_type_is_named(raw):
    raw["render"]["views_per_instance"] = "four"
    message = _error(raw)
    assert "render.views_per_instance = 'four'" in message and "integer" in message


def test_out_of_range_names_the_bound(raw):
    raw["render"]["sensor"]["axial_noise_a"] = -0.1
    raw["render"]["sensor"]["material_dropout"]["glass"] = 1.5
    message = _error(raw)
    assert "render.sensor.axial_noise_a = -0.1: must be >= 0" in message
    assert "render.sensor.material_dropout.glass = 1.5: must be <= 1" in message


def test_missing_key_is_named(raw):
    del raw["report"]["seed"]
    assert "report.seed: missing" in _error(raw)


@pytest.mark.parametrize(
    "edit, expected",
    [
        (lambda r: r["render"]["camera"].update(distance_m={"low": 0.9, "high": 0.5}), "must not exceed high"),
        (lambda r: r["render"]["camera"].update(near_m=7.0), "near_m (7.0) must be below far_m"),
        (lambda r: r["render"]["camera"].update(elevation_deg={"low": 10.0, "high": 95.0}), "between 0 and 90"),
        (lambda r: r["render"].update(source="kinect"), "render.source = 'kinect'"),
        (lambda r: r["uci"].update(dim_fractions=[0.5, 1.5]), "uci.dim_fractions.1 = 1.5: must be <= 1.0"),
        (lambda r: r["uci"].update(datasets=["iris", "glass"]), "uci.datasets.1 = 'glass'"),
        (
            lambda r: r["uci_clustering"].update(datasets=["iris"], dataset_splits={"vowel": 3}),
            "dataset_splits names vowel, which datasets does not list",
        ),
        (lambda r: r["uci_clustering"].update(dataset_splits={"vowel": 0}), "uci_clustering.dataset_splits.vowel = 0"),
        (
            lambda r: r["uci_clustering"].update(dataset_splits={"glass": 5}),
            "uci_clustering.dataset_splits: key 'glass': Input should be 'iris', 'wine', 'vowel' or 'balance'",
        ),
        (
            lambda r: r["uci_clustering"].update(prior="corelation"),
            "uci_clustering.prior = 'corelation': Input should be 'covariance' or 'correlation'",
        ),
    ],
)
def test_cross_field_checks(raw, edit, expected):
    broken = copy.deepcopy(raw)
    edit(broken)
    assert expected in _error(broken)


def test_unreadable_file_is_reported(tmp_path):
    bad = tmp_path / "params.yaml"
    bad.write_text("render: [unclosed\n")
    with pytest.raises(ParamsError, match="cannot read"):
        load_params(bad)


def test_yaml_tags_are_not_executed(tmp_path):
    evil = tmp_path / "params.yaml"
    evil.write_text("render: !!python/object/apply:os.system ['echo hi']\n")
    with pytest.raises(ParamsError, match="cannot read"):
        load_params(evil)
