"""Procedural part-based meshes for the object catalogue.

Every builder takes a dictionary of sampled shape parameters (lengths in metres) and returns
an ordered mapping ``part name -> trimesh.Trimesh`` in the *object frame*: z up, the object
resting on the plane z = 0 in its canonical pose, centred on the z axis. The order of the
parts is the order of the part ids in the rendered part-id image (part id = index + 1).

Builders are composed of three primitives that cover everyday objects:

* surfaces of revolution of a 2-D (radius, height) profile (cups, bowls, bottles, pans),
* tubes swept along a 3-D polyline (handles, hooks, wire hangers, spouts),
* convex hulls of point sets (boxes, blades, tubes of toothpaste, cartons with gable tops).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np
import trimesh

SECTIONS = 40  # angular resolution of revolved and swept surfaces

Parts = dict[str, trimesh.Trimesh]
ShapeParams = Mapping[str, float | str | bool]


def revolve(profile: list[tuple[float, float]]) -> trimesh.Trimesh:
    """Revolve a closed (radius, z) profile about the z axis.

    The profile must start and end on the axis (radius 0) and run counter-clockwise in the
    (r, z) half-plane, which gives a watertight solid with outward normals.
    """
    return trimesh.creation.revolve(np.asarray(profile, dtype=float), sections=SECTIONS)


def hollow_vessel(r_bottom: float, r_top: float, height: float, wall: float) -> trimesh.Trimesh:
    """An open-topped container: a frustum with walls and floor of thickness ``wall``."""
    inner_bottom = max(r_bottom - wall, wall)
    inner_top = max(r_top - wall, wall)
    return revolve(
        [
            (0.0, 0.0),
            (r_bottom, 0.0),
            (r_top, height),
            (inner_top, height),
            (inner_bottom, wall),
            (0.0, wall),
        ]
    )


def swept_tube(path: np.ndarray, radius: float | np.ndarray, closed: bool = False) -> trimesh.Trimesh:
    """A tube of circular cross-section swept along a polyline.

    Parameters
    ----------
    path : (n, 3) array
        Points of the centre line, metres.
    radius : float or (n,) array
        Tube radius at each point (a tapered spout passes an array).
    closed : bool
        Join the last point to the first (a ring); otherwise both ends are capped.
    """
    path = np.asarray(path, dtype=float)
    n = len(path)
    radii = np.broadcast_to(np.asarray(radius, dtype=float), (n,))
    tangents = np.gradient(path, axis=0) if not closed else np.roll(path, -1, 0) - np.roll(path, 1, 0)
    tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    # Parallel-transport a normal along the path (no twist, no flips at inflections).
    ref = np.array([0.0, 0.0, 1.0]) if abs(tangents[0, 2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    normal = np.cross(tangents[0], ref)
    normal /= np.linalg.norm(normal)
    normals = np.empty_like(path)
    for i, t in enumerate(tangents):
        normal = normal - np.dot(normal, t) * t
        normal /= np.linalg.norm(normal)
        normals[i] = normal
    binormals = np.cross(tangents, normals)
    phi = np.linspace(0.0, 2.0 * np.pi, SECTIONS, endpoint=False)
    ring = np.cos(phi)[None, :, None] * normals[:, None, :] + np.sin(phi)[None, :, None] * binormals[:, None, :]
    vertices = (path[:, None, :] + radii[:, None, None] * ring).reshape(-1, 3)
    faces = []
    rows = n if closed else n - 1
    for i in range(rows):
        a, b = i * SECTIONS, ((i + 1) % n) * SECTIONS
        for j in range(SECTIONS):
            k = (j + 1) % SECTIONS
            faces.append([a + j, b + j, b + k])
            faces.append([a + j, b + k, a + k])
    if not closed:
        start, end = len(vertices), len(vertices) + 1
        vertices = np.vstack([vertices, path[0], path[-1]])
        last = (n - 1) * SECTIONS
        for j in range(SECTIONS):
            k = (j + 1) % SECTIONS
            faces.append([start, k, j])
            faces.append([end, last + j, last + k])
    mesh = trimesh.Trimesh(vertices=vertices, faces=np.asarray(faces), process=True)
    mesh.fix_normals()
    return mesh


def hull(points: np.ndarray) -> trimesh.Trimesh:
    """Convex hull of a point set (boxes, blades, gable tops, flattened tubes)."""
    return trimesh.Trimesh(vertices=np.asarray(points, dtype=float)).convex_hull


def box(extents: tuple[float, float, float], centre: tuple[float, float, float]) -> trimesh.Trimesh:
    """Axis-aligned box of the given (x, y, z) extents centred at ``centre``."""
    mesh = trimesh.creation.box(extents=extents)
    mesh.apply_translation(centre)
    return mesh


def cylinder(radius: float, length: float, start: tuple[float, float, float], axis: str = "z") -> trimesh.Trimesh:
    """Solid cylinder along a coordinate axis, starting at ``start``."""
    mesh = trimesh.creation.cylinder(radius=radius, height=length, sections=SECTIONS)
    mesh.apply_translation([0.0, 0.0, length / 2.0])
    if axis == "x":
        mesh.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    elif axis == "y":
        mesh.apply_transform(trimesh.transformations.rotation_matrix(-np.pi / 2, [1, 0, 0]))
    mesh.apply_translation(start)
    return mesh


def ellipsoid(radii: tuple[float, float, float], centre: tuple[float, float, float]) -> trimesh.Trimesh:
    """Ellipsoid with semi-axes ``radii``."""
    mesh = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
    mesh.apply_scale(radii)
    mesh.apply_translation(centre)
    return mesh


def arc(centre: np.ndarray, radius: float, start: float, stop: float, plane: str = "xz", n: int = 24) -> np.ndarray:
    """Points on a circular arc in a coordinate plane, angles in radians."""
    t = np.linspace(start, stop, n)
    c, s = radius * np.cos(t), radius * np.sin(t)
    zero = np.zeros_like(t)
    offsets = {"xz": (c, zero, s), "xy": (c, s, zero), "yz": (zero, c, s)}[plane]
    return np.asarray(centre, dtype=float) + np.stack(offsets, axis=1)


# --------------------------------------------------------------------------- templates


def vessel(p: ShapeParams) -> Parts:
    """Cups, mugs, glasses, bowls, plates, pans, pots, teapots, pitchers, jars, buckets.

    Parameters: radius_bottom, radius_top, height, wall; handle in {none, loop, stick, pair,
    bail} with handle_radius (tube radius) and handle_size (loop radius or stick length);
    lid (bool, lid_height); spout (bool, spout_length).
    """
    rb, rt, h, wall = (float(p[k]) for k in ("radius_bottom", "radius_top", "height", "wall"))
    parts: Parts = {"body": hollow_vessel(rb, rt, h, wall)}
    kind = str(p.get("handle", "none"))
    tube_r = float(p.get("handle_radius", 0.006))
    size = float(p.get("handle_size", 0.03))
    if kind == "loop":
        r_mid = 0.5 * (rb + rt)
        centre = np.array([r_mid + 0.3 * size, 0.0, 0.55 * h])
        parts["handle"] = swept_tube(arc(centre, 0.5 * size * 1.4, -np.pi / 2, np.pi / 2), tube_r)
        parts["handle"].apply_translation([-0.3 * size - 0.5 * tube_r, 0, 0])
    elif kind == "stick":
        z = 0.8 * h
        parts["handle"] = cylinder(tube_r, size, (rt - wall, 0.0, z), axis="x")
    elif kind == "pair":
        z = 0.8 * h
        rings = [
            swept_tube(arc([sign * (rt + 0.6 * size), 0, z], 0.6 * size, 0, 2 * np.pi)[:-1], tube_r, closed=True)
            for sign in (1.0, -1.0)
        ]
        parts["handle"] = trimesh.util.concatenate(rings)
    elif kind == "bail":
        parts["handle"] = swept_tube(arc([0, 0, h], rt, 0.0, np.pi, plane="yz"), tube_r)
    if p.get("spout", False):
        length = float(p.get("spout_length", 0.06))
        base = np.array([-(rb + rt) / 2 + wall, 0.0, 0.35 * h])
        tip = base + np.array([-0.8 * length, 0.0, 0.6 * length])
        path = base + np.linspace(0, 1, 8)[:, None] * (tip - base)
        parts["spout"] = swept_tube(path, np.linspace(0.012, 0.006, 8))
    if p.get("lid", False):
        lid_h = float(p.get("lid_height", 0.012))
        knob = min(0.3 * rt, 0.015)
        parts["lid"] = revolve(
            [
                (0.0, h),
                (rt + 0.002, h),
                (rt + 0.002, h + lid_h),
                (knob, h + lid_h),
                (knob, h + lid_h + 0.012),
                (0.0, h + lid_h + 0.012),
            ]
        )
    return parts


def bottle(p: ShapeParams) -> Parts:
    """Screw-top and glass bottles, spray bottles, flasks, squeeze bottles, shakers.

    Parameters: radius, body_height, shoulder_height, neck_radius, neck_height, cap_height,
    taper (fractional radius change from bottom to shoulder); head in {cap, trigger, flip,
    cup, dome} decides the part on top.
    """
    r, hb, hs = float(p["radius"]), float(p["body_height"]), float(p["shoulder_height"])
    rn, hn, hc = float(p["neck_radius"]), float(p["neck_height"]), float(p["cap_height"])
    r_low = r * (1.0 - float(p.get("taper", 0.0)))
    top = hb + hs + hn
    parts: Parts = {"body": revolve([(0.0, 0.0), (r_low, 0.0), (r, hb), (rn, hb + hs), (rn, top), (0.0, top)])}
    head = str(p.get("head", "cap"))
    if head == "trigger":
        w = 2.2 * rn
        parts["head"] = trimesh.util.concatenate(
            [
                box((w, w, hc), (0.0, 0.0, top + hc / 2)),
                box((1.6 * w, 0.8 * w, 0.35 * hc), (-0.7 * w, 0.0, top + 0.8 * hc)),
                box((0.35 * w, 0.5 * w, 0.8 * hc), (-0.9 * w, 0.0, top + 0.1 * hc)),
            ]
        )
    elif head == "dome":
        parts["cap"] = revolve([(0.0, top), (rn * 1.05, top), (rn * 1.05, top + 0.4 * hc), (0.0, top + hc)])
    elif head == "cup":
        parts["cap"] = revolve(
            [(0.0, top - 0.4 * hn), (r * 1.02, top - 0.4 * hn), (r * 1.02, top + hc), (0.0, top + hc)]
        )
    else:  # cap or flip: a cylinder, the flip top slightly conical
        shrink = 0.7 if head == "flip" else 1.0
        parts["cap"] = revolve([(0.0, top), (rn * 1.15, top), (rn * 1.15 * shrink, top + hc), (0.0, top + hc)])
    return parts


def cuboid(p: ShapeParams) -> Parts:
    """Cereal and potato boxes, cartons, blocks, sponges, cuboid shakers, tins.

    Parameters: width (x), depth (y), height (z); top in {none, gable, cap, lid} with
    top_height (gable rise or lid thickness) and cap_radius / cap_height.
    """
    w, d, h = float(p["width"]), float(p["depth"]), float(p["height"])
    top = str(p.get("top", "none"))
    parts: Parts = {"body": box((w, d, h), (0.0, 0.0, h / 2))}
    if top == "gable":
        rise = float(p["top_height"])
        pts = [(x, y, h) for x in (-w / 2, w / 2) for y in (-d / 2, d / 2)]
        pts += [(x, 0.0, h + rise) for x in (-w / 2, w / 2)]
        pts += [(x, y, h + rise + 0.01) for x in (-w / 2, w / 2) for y in (-0.003, 0.003)]
        parts["top"] = hull(np.array(pts))
    elif top == "lid":
        t = float(p["top_height"])
        parts["lid"] = box((w * 1.01, d * 1.01, t), (0.0, 0.0, h + t / 2))
    if top in ("cap", "gable") and "cap_radius" in p:
        z = h + (float(p["top_height"]) * 0.5 if top == "gable" else 0.0)
        x = 0.0 if top == "cap" else w / 4
        y = d / 4 if top == "gable" else 0.0
        parts["cap"] = cylinder(float(p["cap_radius"]), float(p["cap_height"]), (x, y, z))
    return parts


def tube(p: ShapeParams) -> Parts:
    """Squeeze tubes lying on the table: round at the cap, flat at the crimped end."""
    length, r, flat = float(p["length"]), float(p["radius"]), float(p["flat_width"])
    rings = []
    phi = np.linspace(0, 2 * np.pi, SECTIONS, endpoint=False)
    for t in np.linspace(0.0, 1.0, 12):
        a = r + t * (flat / 2 - r)  # half-width across the tube
        b = r * (1.0 - 0.85 * t)  # half-height, flattening towards the end
        rings.append(np.stack([np.full_like(phi, t * length), a * np.cos(phi), r + b * np.sin(phi)], 1))
    parts: Parts = {"body": hull(np.vstack(rings))}
    cap_len = float(p["cap_length"])
    parts["cap"] = cylinder(float(p["cap_radius"]), cap_len, (-cap_len, 0.0, r), axis="x")
    return parts


def utensil(p: ShapeParams) -> Parts:
    """Knives, spoons, forks, spatulas and ladles lying flat, handle along +x.

    Parameters: kind, handle_length, handle_width, handle_thickness, head_length,
    head_width, head_depth.
    """
    hl, hw, ht = float(p["handle_length"]), float(p["handle_width"]), float(p["handle_thickness"])
    ll, lw, ld = float(p["head_length"]), float(p["head_width"]), float(p["head_depth"])
    kind = str(p["kind"])
    parts: Parts = {"handle": box((hl, hw, ht), (hl / 2, 0.0, ht / 2))}
    if kind == "knife":
        pts = [(0, -lw / 2, 0), (0, lw / 2, 0), (0, -lw / 2, ld), (0, lw / 2, ld)]
        pts += [(-ll, lw / 2 - 0.002, 0), (-ll, lw / 2 - 0.002, ld), (-0.7 * ll, -lw / 2, 0), (-0.7 * ll, -lw / 2, ld)]
        parts["blade"] = hull(np.array(pts))
    elif kind in ("spoon", "ladle"):
        bowl = revolve([(0.0, 0.0), (lw / 2, ld), (lw / 2 - 0.002, ld), (0.0, 0.002)])
        bowl.apply_scale([ll / lw, 1.0, 1.0])
        bowl.apply_translation([-ll / 2, 0.0, 0.0])
        neck = box((0.25 * ll, 0.3 * hw, ht), (0.0, 0.0, ld - ht / 2)) if kind == "spoon" else None
        parts["head"] = trimesh.util.concatenate([bowl, neck]) if neck is not None else bowl
        parts["handle"].apply_translation([0.0, 0.0, ld - ht])
    elif kind == "fork":
        n_tines, tine_w = 4, lw / 9
        tines = [
            box((0.6 * ll, tine_w, ld), (-0.7 * ll, y, ld / 2))
            for y in np.linspace(-lw / 2 + tine_w / 2, lw / 2 - tine_w / 2, n_tines)
        ]
        parts["head"] = trimesh.util.concatenate([box((0.4 * ll, lw, ld), (-0.2 * ll, 0.0, ld / 2)), *tines])
    elif kind == "spatula":
        parts["head"] = box((ll, lw, ld), (-ll / 2, 0.0, ld / 2))
    else:
        raise ValueError(f"utensil kind {kind!r} is not one of knife, spoon, ladle, fork, spatula")
    return parts


def tool(p: ShapeParams) -> Parts:
    """Hammers, mallets, screwdrivers, wrenches and brushes lying flat, handle along +x.

    Parameters: kind, handle_length, handle_radius, head_length, head_width, head_height.
    """
    hl, hr = float(p["handle_length"]), float(p["handle_radius"])
    ll, lw, lh = float(p["head_length"]), float(p["head_width"]), float(p["head_height"])
    kind = str(p["kind"])
    if kind in ("hammer", "mallet"):
        z = lh / 2
        parts: Parts = {"handle": cylinder(hr, hl, (0.0, 0.0, z), axis="x")}
        if kind == "hammer":
            parts["head"] = box((lw, ll, lh), (-lw / 2 + hr, 0.0, z))
        else:
            parts["head"] = cylinder(lh / 2, ll, (0.0, -ll / 2, z), axis="y")
            parts["head"].apply_translation([-lh / 2 + hr, 0.0, 0.0])
    elif kind == "screwdriver":
        parts = {"handle": cylinder(hr, hl, (0.0, 0.0, hr), axis="x")}
        parts["shaft"] = cylinder(lw / 2, ll, (-ll, 0.0, hr), axis="x")
    elif kind == "wrench":
        t = lh
        parts = {"handle": box((hl, 2 * hr, t), (hl / 2, 0.0, t / 2))}
        ring_r = lw / 2
        ring = arc([-ring_r, 0.0, t / 2], ring_r, 0.0, 2 * np.pi, plane="xy", n=33)[:-1]
        parts["head"] = swept_tube(ring, t / 2, closed=True)
    elif kind == "brush":
        parts = {"handle": box((hl, 2 * hr, hr), (hl / 2, 0.0, lh + hr / 2))}
        parts["bristles"] = box((ll, lw, lh), (-ll / 2 + 0.01, 0.0, lh / 2))
    else:
        raise ValueError(f"tool kind {kind!r} is not one of hammer, mallet, screwdriver, wrench, brush")
    return parts


def ball(p: ShapeParams) -> Parts:
    """Balls of radius ``radius``."""
    r = float(p["radius"])
    return {"body": ellipsoid((r, r, r), (0.0, 0.0, r))}


def toy(p: ShapeParams) -> Parts:
    """Rubber ducks and toy cars; parameter ``size`` is the overall length."""
    s = float(p["size"])
    if p["kind"] == "duck":
        return {
            "body": ellipsoid((0.5 * s, 0.35 * s, 0.28 * s), (0.0, 0.0, 0.28 * s)),
            "head": ellipsoid((0.2 * s, 0.2 * s, 0.2 * s), (0.25 * s, 0.0, 0.6 * s)),
            "beak": ellipsoid((0.12 * s, 0.08 * s, 0.04 * s), (0.47 * s, 0.0, 0.58 * s)),
        }
    if p["kind"] == "car":
        wheel_r = 0.12 * s
        wheels = [
            cylinder(wheel_r, 0.08 * s, (x, y, wheel_r), axis="y")
            for x in (-0.3 * s, 0.3 * s)
            for y in (-0.27 * s, 0.19 * s)
        ]
        return {
            "body": box((s, 0.45 * s, 0.18 * s), (0.0, 0.0, wheel_r + 0.09 * s)),
            "cabin": box((0.5 * s, 0.4 * s, 0.16 * s), (-0.05 * s, 0.0, wheel_r + 0.26 * s)),
            "wheels": trimesh.util.concatenate(wheels),
        }
    raise ValueError(f"toy kind {p['kind']!r} is not one of duck, car")


def hook(p: ShapeParams) -> Parts:
    """Coat hangers and S-hooks made of wire (or a wooden bar), lying flat.

    Parameters: kind, width, height, wire_radius.
    """
    w, h, r = float(p["width"]), float(p["height"]), float(p["wire_radius"])
    z = r
    if p["kind"] == "s_hook":
        upper = arc([0.0, h / 4, z], h / 4, -np.pi / 2, np.pi, plane="xy")
        lower = arc([0.0, -h / 4, z], h / 4, np.pi / 2, 2 * np.pi - 0.0, plane="xy")[::-1]
        return {"hook": swept_tube(np.vstack([lower[::-1], upper[1:]]), r)}
    hook_pts = arc([0.0, h + 0.03, z], 0.025, -np.pi / 2, np.pi, plane="xy")
    neck = np.array([[0.0, h, z], [0.0, h + 0.005, z]])
    triangle = np.array([[-w / 2, 0.0, z], [0.0, h, z], [w / 2, 0.0, z], [-w / 2, 0.0, z]])
    dense = np.vstack(
        [triangle[i] + np.linspace(0, 1, 10)[:-1, None] * (triangle[i + 1] - triangle[i]) for i in range(3)]
    )
    return {
        "hook": swept_tube(np.vstack([neck, hook_pts[1:]]), 0.8 * r),
        "bar": swept_tube(dense, r, closed=True),
    }


TEMPLATES: dict[str, Callable[[ShapeParams], Parts]] = {
    "vessel": vessel,
    "bottle": bottle,
    "cuboid": cuboid,
    "tube": tube,
    "utensil": utensil,
    "tool": tool,
    "ball": ball,
    "toy": toy,
    "hook": hook,
}


def build_parts(template: str, params: ShapeParams) -> Parts:
    """Build the parts of one instance and move it so it rests on z = 0, centred in x, y.

    Raises
    ------
    KeyError
        If ``template`` is not a known template.
    """
    if template not in TEMPLATES:
        raise KeyError(f"unknown shape template {template!r}; known: {sorted(TEMPLATES)}")
    parts = TEMPLATES[template](params)
    lo = np.min([m.bounds[0] for m in parts.values()], axis=0)
    hi = np.max([m.bounds[1] for m in parts.values()], axis=0)
    shift = np.array([-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2]])
    for mesh in parts.values():
        mesh.apply_translation(shift)
    return parts
