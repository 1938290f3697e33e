"""The grasp feature vector of thesis §5.g.1 (about 384 dimensions; 407 with the default params).

Three parts, in column order:

1. **Global object features**, copied from the capture's row of ``objects.parquet``: volume,
   shape, dimensions, elongation, material, brightness (the intensity histogram), the FPFH bags
   of words at every radius and the HoG bag of words (the thesis's list in §5.g.1).
2. **Local ("O-") features**: the same families computed only over the points in the grasp box
   by :func:`holigrasp.features.stack.point_set_groups` (one code path for the object and for
   a box): O-volume, O-shape, O-dimensions, O-elongation, O-brightness, O-colour quantisation
   histogram and statistics, O-FPFH at every radius, O-HoG over the box's image region.
   Group and column names carry the prefix ``o_``.
3. **Grasp measures** (§4.b.1):

   ================  ====  ==========================================================
   axis_position        3  the box centre's relative position on the object's three
                           principal axes (0 = one end of the cloud, 1 = the other;
                           axes and signs as :func:`holigrasp.grasping.objects.principal_axes`)
   grasped_volume       2  volume of the hull of the box's points (m³) and its share of
                           the object's hull volume
   free_volume          1  the object's volume left outside the grasp, relative: 1 − share
   surface_angle       21  normalised histogram of the angle between the palm normal
                           (−approach) and the surface normals of the box's points, 0–180°
                           in 21 bins: 0° = the palm faces the surface
   angle_with_up        1  angle (deg) between −approach and the support's up: 0° = a grasp
                           from above, 90° = from the side
   axis_offset          3  |2 · axis_position − 1|: how far from the object's middle the
                           centre lies on each axis (0 = the middle, 1 = an end)
   centroid_arm         2  gravity's torque about the closing axis per unit weight (m):
                           |(centroid − centre) · (closing × up)|, the horizontal distance
                           of the cloud's centroid from a horizontal closing axis; and the
                           same over the object's largest dimension
   ================  ====  ==========================================================

The last two are ours, not the thesis's. ``axis_offset`` says "at an end" or "in the middle"
whichever way an axis points (a non-vertical axis's sign comes from the cloud's skew, which can
flip between views of a near-symmetric object). ``centroid_arm`` is gravity's lever about the
axis the object turns around in a parallel grip (the grasp-to-centre-of-mass distance of the
grasp-quality literature), with the visible cloud's centroid standing in for the centre of mass.
A linear map can weigh neither from ``axis_position`` and the box alone; ``tasks`` in the report
shows what they change.
"""

from __future__ import annotations

from collections.abc import Collection
from dataclasses import dataclass

import numpy as np

from holigrasp.features.image_region import normalised_histogram
from holigrasp.features.shape import convex_hull_volume
from holigrasp.features.stack import Cloud, point_set_group_names, point_set_groups
from holigrasp.grasping.grasps import Grasps
from holigrasp.grasping.objects import principal_axes
from holigrasp.schema.features import FeatureParams

GLOBAL_GROUPS = ("volume", "shape", "dimensions", "elongation", "material", "intensity")  # + fpfh_*, hog
ANGLE_BINS = 21
LOCAL_PREFIX = "o_"
MEASURE_GROUPS: dict[str, list[str]] = {
    "axis_position": ["axis_position_1", "axis_position_2", "axis_position_3"],
    "grasped_volume": ["grasped_volume_m3", "grasped_volume_share"],
    "free_volume": ["free_volume_share"],
    "surface_angle": [f"surface_angle_{i:02d}" for i in range(ANGLE_BINS)],
    "angle_with_up": ["angle_with_up_deg"],
    "axis_offset": ["axis_offset_1", "axis_offset_2", "axis_offset_3"],
    "centroid_arm": ["centroid_arm_m", "centroid_arm_share"],
}
SUPPORT_UP = np.array([0.0, 0.0, 1.0])


def grasp_feature_groups(object_groups: dict[str, list[str]], params: FeatureParams) -> dict[str, list[str]]:
    """Ordered group → columns of the grasp vector, given the object vector's group map."""
    global_names = [*GLOBAL_GROUPS, *(g for g in object_groups if g.startswith("fpfh_")), "hog"]
    groups = {g: list(object_groups[g]) for g in global_names}
    for name in point_set_group_names(params):
        groups[LOCAL_PREFIX + name] = [LOCAL_PREFIX + c for c in object_groups[name]]
    groups.update(MEASURE_GROUPS)
    return groups


@dataclass(frozen=True)
class ObjectFrame:
    """What the measures of every grasp on one cloud share: the principal axes (3, 3) (rows), the
    cloud's extent along them ``low``, ``high`` (3,) m, its centroid (3,) m and hull volume (m³)."""

    axes: np.ndarray
    low: np.ndarray
    high: np.ndarray
    centroid: np.ndarray
    volume: float

    @classmethod
    def of(cls, points: np.ndarray, volume: float) -> ObjectFrame:
        axes = principal_axes(points)
        projected = points @ axes.T
        return cls(axes, projected.min(0), projected.max(0), points.mean(0), float(volume))


def grasp_measures(cloud: Cloud, inside: np.ndarray, grasp: Grasps, frame: ObjectFrame,
                   grasped: float | None = None) -> dict[str, np.ndarray]:  # fmt: skip
    """The §4.b.1 measures of one grasp (``grasp`` holds one row) on a cloud; ``inside`` (N,) its box mask.

    ``frame`` is :meth:`ObjectFrame.of` the cloud; ``grasped``, the hull volume of the box's
    points, if already known (it is the O-volume).
    """
    approach = grasp.approach[0]
    extent = frame.high - frame.low
    position = ((grasp.centre @ frame.axes.T - frame.low) / np.where(extent > 1e-9, extent, 1.0))[0]
    # gravity's torque about the closing axis per unit weight: |(centroid − centre) · (closing × up)|
    arm = abs(float((frame.centroid - grasp.centre[0]) @ np.cross(grasp.closing[0], SUPPORT_UP)))
    size = float(extent.max())
    grasped = convex_hull_volume(cloud.points[inside]) if grasped is None else grasped
    share = grasped / frame.volume if frame.volume > 0 else 0.0
    cosines = np.clip(-(cloud.normals[inside] @ approach), -1.0, 1.0)
    angles = np.degrees(np.arccos(cosines))
    bins = np.minimum((angles / 180.0 * ANGLE_BINS).astype(np.int64), ANGLE_BINS - 1)
    return {
        "axis_position": position,
        "grasped_volume": np.array([grasped, share]),
        "free_volume": np.array([1.0 - share]),
        "surface_angle": normalised_histogram(bins, ANGLE_BINS),
        "angle_with_up": np.array([np.degrees(np.arccos(np.clip(-approach[2], -1.0, 1.0)))]),
        "axis_offset": np.abs(2.0 * position - 1.0),
        "centroid_arm": np.array([arm, arm / size if size > 0 else 0.0]),
    }


def grasp_vectors(
    cloud: Cloud,
    words: dict[str, np.ndarray],
    rgb: np.ndarray,
    object_features: dict[str, np.ndarray],
    grasps: Grasps,
    masks: list[np.ndarray],
    params: FeatureParams,
    hog_codebook: np.ndarray,
    rngs: list[np.random.Generator],
    needed: Collection[str] | None = None,
) -> list[dict[str, np.ndarray]]:
    """The grasp vector (group → values) of each grasp on one capture.

    ``object_features`` maps the object vector's groups to the capture's values; ``masks`` are
    the grasps' box masks over the cloud; ``rngs`` one generator per grasp (RANSAC on the box);
    ``needed`` (grasp-vector group names) skips the local groups outside it.
    """
    local_needed = (
        None if needed is None else {g.removeprefix(LOCAL_PREFIX) for g in needed if g.startswith(LOCAL_PREFIX)}
    )
    frame = ObjectFrame.of(cloud.points, float(object_features["volume"][0]))
    global_part = {
        g: v for g, v in object_features.items() if g in GLOBAL_GROUPS or g.startswith("fpfh_") or g == "hog"
    }
    out = []
    for g, (inside, rng) in enumerate(zip(masks, rngs, strict=True)):
        box_cloud = Cloud(cloud.points[inside], cloud.normals[inside], cloud.pixels[inside])
        local = point_set_groups(box_cloud, {k: w[inside] for k, w in words.items()}, rgb, params, hog_codebook, rng,
                                 local_needed)  # fmt: skip
        vector = dict(global_part)
        vector.update({LOCAL_PREFIX + k: v for k, v in local.items()})
        grasped = float(local["volume"][0]) if "volume" in local else None
        vector.update(grasp_measures(cloud, inside, grasps.take(slice(g, g + 1)), frame, grasped))
        out.append(vector)
    return out
