"""The stacked object feature vector of thesis §4.e.1 and the per-point words for eq. 44.

Groups, in column order (sizes for the default ``params.yaml``; 234 columns in all):

==============  ====  =========================================================
volume             1  convex-hull volume, m³
shape              3  RANSAC similarity to cylinder, sphere, box (inlier share)
dimensions         3  side lengths of the best primitive, m, largest first
elongation         2  middle/major and minor/major
material           6  linear-SVM scores glass … wood (Fisher vectors of dense SIFT and local colour statistics)
intensity         11  histogram of intensity over the object's pixels
gradient1…3    3 × 11  histograms of 1st/2nd/3rd order gradient magnitude
colour            15  Alg. 4 colour-quantisation histogram
colour_stats       7  entropy, mean and variance of L*, a*, b* of the quantised colours
fpfh_<r>cm    3 × 40  FPFH bag of words per support radius (1, 3, 5 cm)
hog               33  HoG bag of words over the object's blocks
==============  ====  =========================================================

The group → columns map is stored in the Parquet metadata (``groups``, a list of
``[group, columns]`` pairs in column order; :func:`read_feature_groups`); later stages read it
from there and never assume column positions. Point-based groups (intensity, gradients,
colour, FPFH) also give every point its bin or codeword (``point_words``), which indexes the
group's columns, so feature weights can be painted back onto the points (eq. 44).
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass

import numpy as np

from holigrasp.catalogue.catalogue import MATERIALS
from holigrasp.features.codebook import assign_words
from holigrasp.features.colour import PALETTE, STATS, colour_histogram, quantise_colours
from holigrasp.features.gradients import NAMES as GRADIENT_GROUPS
from holigrasp.features.gradients import gradient_features
from holigrasp.features.hog import hog_blocks
from holigrasp.features.image_region import normalised_histogram, object_region
from holigrasp.features.material import MaterialClassifier
from holigrasp.features.shape import PRIMITIVES, convex_hull_volume, fit_primitives
from holigrasp.features.surface import fpfh
from holigrasp.io.tables import read_metadata
from holigrasp.schema.features import FeatureParams


def fpfh_group(radius: float) -> str:
    """Group name of the FPFH words at ``radius`` metres, e.g. ``fpfh_3cm``."""
    return f"fpfh_{radius * 100:g}cm"


def feature_groups(params: FeatureParams) -> dict[str, list[str]]:
    """Ordered group → column names of the stacked vector."""
    bins = params.histogram_bins
    groups = {
        "volume": ["volume_m3"],
        "shape": [f"shape_{p}" for p in PRIMITIVES],
        "dimensions": ["dim_major_m", "dim_middle_m", "dim_minor_m"],
        "elongation": ["elongation_middle", "elongation_minor"],
        "material": [f"material_{m}" for m in MATERIALS],
        **{g: [f"{g}_{i:02d}" for i in range(bins)] for g in GRADIENT_GROUPS},
        "colour": [f"colour_{c}" for c in PALETTE],
        "colour_stats": [f"colour_{s}" for s in STATS],
        **{fpfh_group(r): [f"{fpfh_group(r)}_{i:02d}" for i in range(params.fpfh_words)] for r in params.fpfh_radii_m},
        "hog": [f"hog_{i:02d}" for i in range(params.hog_words)],
    }
    return groups


def read_feature_groups(path) -> dict[str, list[str]]:
    """The ordered group → columns map stored in a features table's metadata."""
    return {name: columns for name, columns in read_metadata(path)["groups"]}


def point_word_groups(params: FeatureParams) -> list[str]:
    """The point-based groups, in ``point_words`` column order."""
    return [*GRADIENT_GROUPS, "colour", *(fpfh_group(r) for r in params.fpfh_radii_m)]


@dataclass(frozen=True)
class Cloud:
    """A segmented object: points, normals (N, 3) in the support frame, pixels (N, 2)."""

    points: np.ndarray
    normals: np.ndarray
    pixels: np.ndarray


def fpfh_descriptors(cloud: Cloud, params: FeatureParams) -> dict[str, np.ndarray]:
    """FPFH group → (N, 33) descriptors of every point at that group's radius."""
    return {
        fpfh_group(r): fpfh(cloud.points, cloud.normals, r, params.fpfh_max_nn, params.fpfh_voxel_fraction)
        for r in params.fpfh_radii_m
    }


def codebook_descriptors(cloud: Cloud, rgb: np.ndarray, params: FeatureParams) -> dict[str, np.ndarray]:
    """The descriptors that bags of words are built from: FPFH per radius and HoG blocks."""
    out = fpfh_descriptors(cloud, params)
    out["hog"] = hog_blocks(rgb, cloud.pixels, params.hog_cell_px)
    return out


def point_set_group_names(params: FeatureParams) -> list[str]:
    """The groups :func:`point_set_groups` computes, in :func:`feature_groups` order."""
    names = ["volume", "shape", "dimensions", "elongation", "intensity", "colour", "colour_stats"]
    return names + [fpfh_group(r) for r in params.fpfh_radii_m] + ["hog"]


def point_set_groups(
    cloud: Cloud,
    words: dict[str, np.ndarray],
    rgb: np.ndarray,
    params: FeatureParams,
    hog_codebook: np.ndarray,
    rng: np.random.Generator,
    needed: Collection[str] | None = None,
) -> dict[str, np.ndarray]:
    """The families that describe any set of an object's points: the whole object, or a grasp box (§5.g.1).

    Volume, RANSAC shape / dimensions / elongation, and the HoG bag of words over the set's
    image region are computed from the set itself; intensity, colour (histogram and
    statistics) and FPFH words come from ``words``, each point's bin or codeword computed
    once on the whole object (a point's FPFH describes its neighbourhood on the object,
    whichever box it falls in). So the set of all points gives the object's features.
    ``needed`` restricts the result to those groups (a planner skips what its transform ignores).
    """
    wanted = [g for g in point_set_group_names(params) if needed is None or g in needed]
    groups: dict[str, np.ndarray] = {}
    if {"shape", "dimensions", "elongation"} & set(wanted):
        fit = fit_primitives(cloud.points, cloud.normals, params.ransac_iterations, params.ransac_distance_m,
                             params.ransac_max_points, rng)  # fmt: skip
        groups.update(shape=np.array([fit.scores[p] for p in PRIMITIVES]), dimensions=np.array(fit.dimensions),
                      elongation=np.array(fit.elongation))  # fmt: skip
    if "volume" in wanted:
        groups["volume"] = np.array([convex_hull_volume(cloud.points)])
    if {"colour", "colour_stats"} & set(wanted):
        groups["colour"], groups["colour_stats"] = colour_histogram(words["colour"])
    if "intensity" in wanted:
        groups["intensity"] = normalised_histogram(words["intensity"], params.histogram_bins)
    for g in map(fpfh_group, params.fpfh_radii_m):
        if g in wanted:
            groups[g] = normalised_histogram(words[g], params.fpfh_words)
    if "hog" in wanted:
        blocks = hog_blocks(rgb, cloud.pixels, params.hog_cell_px)
        groups["hog"] = normalised_histogram(assign_words(blocks, hog_codebook), len(hog_codebook))
    return {g: np.asarray(groups[g], dtype=np.float64) for g in wanted}


def stack_features(
    cloud: Cloud,
    rgb: np.ndarray,
    params: FeatureParams,
    codebooks: dict[str, np.ndarray],
    material: MaterialClassifier,
    rng: np.random.Generator,
    descriptors: dict[str, np.ndarray] | None = None,
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """All groups of one capture and the per-point words.

    ``descriptors`` (FPFH group → (N, 33)), if given, are the cloud's FPFH descriptors as
    :func:`fpfh_descriptors` computed them: the ``features`` stage reuses its first pass's.

    Returns
    -------
    groups : {group: (n_columns,) float64} in :func:`feature_groups` order.
    words : {point group: (N,) int} bin or codeword of every point.
    """
    histograms, gradient_bins = gradient_features(rgb, cloud.pixels, params.histogram_bins, params.gradient_sigma_px,
                                                  params.gradient_max)  # fmt: skip
    words: dict[str, np.ndarray] = {g: gradient_bins[:, k] for k, g in enumerate(GRADIENT_GROUPS)}
    words["colour"] = quantise_colours(
        rgb, cloud.pixels, params.felzenszwalb_scale, params.felzenszwalb_sigma, params.felzenszwalb_min_size
    )[2]
    for name, group_descriptors in (fpfh_descriptors(cloud, params) if descriptors is None else descriptors).items():
        words[name] = assign_words(group_descriptors, codebooks[name])
    region = object_region(cloud.pixels, rgb.shape[:2], margin=int(params.material.sift_size_px))
    groups = {
        **point_set_groups(cloud, words, rgb, params, codebooks["hog"], rng),
        "material": material.scores(region.crop(rgb), region.mask),
        **{g: histograms[g] for g in GRADIENT_GROUPS[1:]},
    }
    order = feature_groups(params)
    return {g: np.asarray(groups[g], dtype=np.float64) for g in order}, words
