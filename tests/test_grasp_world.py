"""What the grasp world loads for an object: trimesh's own OBJ export of the convex pieces, computed once per content."""

from __future__ import annotations

import numpy as np
import trimesh

from holigrasp.sim.collision import convex_pieces
from holigrasp.sim.grasp_world import rigid_model
from holigrasp.sim.scene import collision_hull


def parts():
    """A ring (far from convex: split into pieces) beside a box (its own hull)."""
    ring = trimesh.creation.torus(major_radius=0.04, minor_radius=0.008)
    box = trimesh.creation.box(extents=(0.05, 0.03, 0.08))
    box.apply_translation([0.1, 0.0, 0.04])
    return [ring, box]


def test_the_model_is_the_bytes_trimesh_writes_for_each_piece_and_part(tmp_path):
    meshes = parts()
    model = rigid_model(meshes, 6)
    hulls = [trimesh.Trimesh(vertices=piece).convex_hull for mesh in meshes for piece in convex_pieces(mesh, 6)]
    assert len(model.pieces) == len(hulls) > 2  # the ring is several pieces, the box one
    for name, texts, reference in (("piece", model.pieces, hulls), ("part", model.parts, meshes)):
        for i, (text, mesh) in enumerate(zip(texts, reference, strict=True)):
            path = tmp_path / f"{name}{i}.obj"
            mesh.export(path)
            assert text.encode("utf-8") == path.read_bytes()
    np.testing.assert_array_equal(model.centre_of_mass, collision_hull(meshes).center_mass)


def test_equal_content_shares_one_model_and_other_content_or_pieces_do_not():
    first = rigid_model(parts(), 6)
    assert rigid_model(parts(), 6) is first  # new mesh objects, the same vertices and faces
    assert rigid_model(parts(), 4) is not first
    moved = parts()
    moved[1].apply_translation([0.0, 1e-6, 0.0])
    other = rigid_model(moved, 6)
    assert other is not first and other.parts[1] != first.parts[1]
