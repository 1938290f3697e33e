"""The gripper and the lift test in pybullet, against hand-worked cases and Coulomb's law of friction."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import trimesh

from holigrasp.grasping.execution import lift_settings
from holigrasp.grasping.feasibility import hand_poses
from holigrasp.grasping.grasps import Grasps
from holigrasp.sim.lift import execute

pytestmark = [pytest.mark.integration, pytest.mark.slow]
UPRIGHT = np.array([0.0, 0.0, 0.0, 1.0])


@pytest.fixture(scope="module")
def settings(params):
    return lift_settings(params.grasp_planning.sim)


def block(width, depth, height):
    """A box standing on z = 0, centred on the z axis (the catalogue's object frame)."""
    mesh = trimesh.creation.box(extents=(width, depth, height))
    mesh.apply_translation([0.0, 0.0, height / 2])
    return mesh


def hand(centre, approach, closing, box=(0.06, 0.04, 0.02)):
    grasp = Grasps(np.array([centre], float), np.array([approach], float), np.array([closing], float),
                   np.array([box], float))  # fmt: skip
    return hand_poses(grasp)[0]


def lift(mesh, pose, settings, test="lift"):
    height = mesh.bounds[1, 2]
    return execute([mesh], np.array([0.0, 0.0, height / 2 + 5e-4]), UPRIGHT, pose, settings, test)


def test_a_centred_grasp_on_a_box_narrower_than_the_opening_lifts_it(settings):
    for pose in (hand([0, 0, 0.08], [0, 0, -1], [0, 1, 0]), hand([0, 0, 0.05], [-1, 0, 0], [0, 1, 0])):
        outcome = lift(block(0.05, 0.05, 0.10), pose, settings)
        assert outcome.reason == "held" and outcome.rise_m > 0.095
        assert outcome.width_m == pytest.approx(0.05, abs=0.004)  # the fingers rest on the faces


def test_a_box_wider_than_the_opening_or_a_grasp_beside_it_fails(settings):
    wide = lift(block(0.05, 0.10, 0.10), hand([0, 0, 0.08], [0, 0, -1], [0, 1, 0]), settings)
    assert wide.reason == "collided on approach" and not wide.success
    beside = lift(block(0.05, 0.05, 0.10), hand([0.1, 0, 0.08], [0, 0, -1], [0, 1, 0]), settings)
    assert beside.reason == "no contact"
    low_side = lift(block(0.05, 0.05, 0.10), hand([0, 0, 0.01], [-1, 0, 0], [0, 1, 0]), settings)
    assert low_side.reason in ("collided at the pregrasp", "collided on approach")  # the palm meets the table


def test_the_heaviest_box_held_is_near_the_coulomb_limit(settings):
    """Two pads pressing with F each hold m g ≤ 2 μ F: with F = 20 N and μ = 1.0 × 0.8, about 3.3 kg.

    pybullet's friction creeps near the limit, so "held" here is the box still off the table and
    between both fingers after the lift and the hold; DESIGN.md asks for the limit within 10 %
    (substeps at 60 Hz were seen to hold 2.5 times too much).
    """
    mu = settings.gripper.finger_friction * 0.8  # pybullet multiplies the two bodies' frictions
    limit_kg = 2 * mu * settings.gripper.grip_force_n / 9.81
    pose = hand([0, 0, 0.05], [-1, 0, 0], [0, 1, 0])
    loose = dataclasses.replace(settings, success_rise_m=0.01)  # count a creeping box as held
    masses = limit_kg * np.array([0.7, 0.8, 0.9, 1.0, 1.1, 1.3])
    held = [lift(block(0.05, 0.05, 0.10), pose, dataclasses.replace(loose, object_mass_kg=float(m))).success
            for m in masses]  # fmt: skip
    heaviest = max((m for m, ok in zip(masses, held, strict=True) if ok), default=0.0)
    assert 0.8 * limit_kg <= heaviest <= 1.1 * limit_kg, dict(zip(masses.round(2).tolist(), held, strict=True))
    assert not held[-1]


def test_pouring_keeps_a_well_held_box_and_runs_are_repeatable(settings):
    pose = hand([0, 0, 0.05], [-1, 0, 0], [0, 1, 0])
    first = lift(block(0.05, 0.05, 0.10), pose, settings, "pour")
    second = lift(block(0.05, 0.05, 0.10), pose, settings, "pour")
    assert first.reason == "held" and first == second


def test_an_unknown_test_is_a_clear_error(settings):
    with pytest.raises(ValueError, match="grasp test 'shake it' is not one of lift, pour"):
        lift(block(0.05, 0.05, 0.1), hand([0, 0, 0.08], [0, 0, -1], [0, 1, 0]), settings, "shake it")


def test_shaking_and_storing_a_well_held_box(settings):
    """A 200 g box held across its middle survives ±3 cm at 3 Hz, and set down again it stands upright."""
    pose = hand([0, 0, 0.05], [-1, 0, 0], [0, 1, 0])
    assert lift(block(0.05, 0.05, 0.10), pose, settings, "shake").reason == "held"
    assert lift(block(0.05, 0.05, 0.10), pose, settings, "store").reason == "held"
    thin_pin = dataclasses.replace(settings, gripper=dataclasses.replace(settings.gripper, grip_force_n=0.3))
    assert lift(block(0.05, 0.05, 0.10), pose, thin_pin, "lift").reason == "slipped"  # 0.3 N cannot hold 200 g
