"""The Kinect-like sensor model against its analytic description."""

from __future__ import annotations

import numpy as np
import pytest

from holigrasp.params import load_params
from holigrasp.sim.sensor import (
    apply_colour_noise,
    apply_depth_model,
    axial_sigma,
    correlated_uniform,
    depth_edges,
    quantise_depth,
)

from conftest import TEST_PARAMS

pytestmark = pytest.mark.unit
F = 525.0


def sensor(**changes):
    base = load_params(TEST_PARAMS).render.sensor
    return base.model_copy(update=changes)


def no_effects(**changes):
    dropout = sensor().material_dropout.model_copy(
        update=dict.fromkeys(("glass", "carton", "porcelain", "metal", "plastic", "wood"), 0.0)
    )
    return sensor(
        **{"disparity_step_px": 0.0, "edge_dropout": 0.0, "flying_pixel": 0.0, "material_dropout": dropout, **changes}
    )


@pytest.mark.parametrize("z", [0.6, 1.0, 2.0, 3.0])
def test_axial_noise_std_follows_the_quadratic_model(z):
    params = no_effects()
    depth = np.full((300, 300), z, dtype=np.float32)
    noisy = apply_depth_model(depth, np.zeros(depth.shape), params, F, np.random.default_rng(0))
    expected = params.axial_noise_a + params.axial_noise_b * (z - params.axial_noise_z0) ** 2
    assert axial_sigma(np.array(z), params) == pytest.approx(expected)
    assert np.std(noisy - z) == pytest.approx(expected, rel=0.03)
    assert abs(np.mean(noisy - z)) < 4 * expected / 300


@pytest.mark.parametrize("z", [0.8, 1.5, 3.0])
def test_quantisation_step_grows_with_depth_squared(z):
    b, step = 0.075, 0.125
    ramp = np.linspace(z - 0.05, z + 0.05, 20001)
    levels = np.unique(quantise_depth(ramp, F, b, step))
    spacing = np.median(np.diff(levels))
    assert spacing == pytest.approx(z**2 * step / (F * b), rel=0.05)
    largest_step = ramp.max() ** 2 * step / (F * b)
    assert np.abs(quantise_depth(ramp, F, b, step) - ramp).max() <= 0.51 * largest_step


def test_quantisation_keeps_missing_pixels_missing():
    assert quantise_depth(np.array([0.0, 1.0]), F, 0.075, 0.125)[0] == 0.0


@pytest.mark.parametrize("p", [0.02, 0.35, 0.75])
def test_material_dropout_share_matches_its_probability(p):
    params = no_effects(axial_noise_a=0.0, axial_noise_b=0.0)
    depth = np.full((400, 400), 1.0, dtype=np.float32)
    out = apply_depth_model(depth, np.full(depth.shape, p), params, F, np.random.default_rng(1))
    assert (out == 0).mean() == pytest.approx(p, abs=0.04)


def test_dropout_holes_are_spatially_correlated():
    rng = np.random.default_rng(2)
    white = correlated_uniform((200, 200), 0.0, rng) < 0.5
    blobs = correlated_uniform((200, 200), 3.0, rng) < 0.5

    def neighbour_agreement(mask):
        return (mask[:, 1:] == mask[:, :-1]).mean()

    assert neighbour_agreement(white) == pytest.approx(0.5, abs=0.02)
    assert neighbour_agreement(blobs) > 0.85


def test_depth_edges_and_flying_pixels():
    depth = np.full((60, 80), 0.8, dtype=np.float32)
    depth[:, 40:] = 1.6  # a 0.8 m jump between columns 39 and 40
    edges = depth_edges(depth, 0.02)
    assert edges.sum() == 2 * 60 and edges[:, 39].all() and edges[:, 40].all()
    params = no_effects(axial_noise_a=0.0, axial_noise_b=0.0, edge_dropout=0.5, flying_pixel=1.0)
    out = apply_depth_model(depth, np.zeros(depth.shape), params, F, np.random.default_rng(3))
    edge_out = out[edges]
    assert (edge_out == 0).mean() == pytest.approx(0.5, abs=0.15)
    flying = edge_out[edge_out > 0]
    assert ((flying > 0.8) & (flying < 1.6)).all()  # between the two surfaces
    np.testing.assert_array_equal(out[~edges], depth[~edges])  # away from edges nothing changes


def test_out_of_range_depth_is_missing():
    params = no_effects(axial_noise_a=0.0, axial_noise_b=0.0)
    depth = np.array([[0.3, 1.0, 5.0]], dtype=np.float32)
    out = apply_depth_model(depth, np.zeros(depth.shape), params, F, np.random.default_rng(0))
    np.testing.assert_array_equal(out, [[0.0, 1.0, 0.0]])


def test_colour_noise_has_the_configured_sigma():
    rgb = np.full((200, 200, 3), 128, dtype=np.uint8)
    noisy = apply_colour_noise(rgb, 4.0, np.random.default_rng(0))
    assert noisy.dtype == np.uint8
    assert np.std(noisy.astype(float) - 128) == pytest.approx(4.0, rel=0.05)
