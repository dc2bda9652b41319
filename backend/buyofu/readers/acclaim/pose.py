"""The pose of an Acclaim skeleton in every frame of its motion.

Kinematics (the Acclaim / CMU convention):

- Every bone has a rest ``direction`` (a unit vector in world axes) and a ``length``.
  A bone starts where its parent ends; the root's children start at the root.
- ``axis A B C ORDER`` gives the bone's local axis frame ``C``: rotations about fixed
  (world) axes in the listed order, first listed applied first, so ``axis a b c XYZ``
  is ``C = Rz(c) Ry(b) Rx(a)`` (column vectors; :func:`buyofu.kinematics.axis_frame`).
- The bone's ``dof`` tokens give both the order of the values on its AMC line and the
  sequence of its rotations about fixed axes (first listed applied first): ``M``
  (:func:`buyofu.kinematics.fixed_axis_matrices`).
- The bone's global rotation is ``G = G_parent C M C^-1`` and its end is
  ``start + G (direction * length)``.
- Root: the ``order`` tokens give the order of its AMC values and the sequence of its
  rotations about fixed axes (as the VICON/CMU notes on the Acclaim format say; the
  root ``axis`` token orders only the pre-set ``orientation``). Root translation is
  ``position + (tx, ty, tz)``, root rotation ``R(orientation) M``. CMU files have
  zero pre-sets, where readers agree.

Points, in the order a BVH converted from the same take lists its joints (depth first,
children in ``:hierarchy`` order): the root; one point per bone, named after the bone,
at the bone's *start* (its parent's end); and one End Site ``<bone>_end`` at the end of
every leaf bone (``is_end_site``). A point's orientation is its bone's global rotation
``G`` (End Sites: their leaf bone's).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from buyofu.kinematics import (
    axis_frame,
    chunk_bounds,
    fixed_axis_matrices,
    forward_kinematics,
)
from buyofu.readers.acclaim.amc import AmcMotion
from buyofu.readers.acclaim.asf import ROTATION_DOFS, TRANSLATION_DOFS, AsfSkeleton

# Frames are converted in chunks so the (F, J, 3, 3) arrays stay small.
CHUNK_FRAMES = 16384


@dataclass
class PointTree:
    """The Motion's points: root, one per bone (at its start), End Sites at leaf ends."""

    names: list[str]
    parents: list[int]
    bones: list[str]  # the bone each point belongs to ("root" for the root)
    is_end_site: list[bool]


def build_points(skeleton: AsfSkeleton) -> PointTree:
    """The points of ``skeleton`` in BVH order (see the module docstring).

    Parameters
    ----------
    skeleton : AsfSkeleton
        Parsed ASF; its ``children`` (the ``:hierarchy``) give the tree.

    Returns
    -------
    PointTree
        Root first, then depth first with children in ``:hierarchy`` order, each leaf bone
        followed by its ``<bone>_end`` End Site; ``parents`` index into ``names`` (root -1).
    """
    tree = PointTree(names=[], parents=[], bones=[], is_end_site=[])
    stack: list[tuple[str, int]] = [("root", -1)]
    while stack:
        bone, parent = stack.pop()
        index = len(tree.names)
        tree.names.append(bone)
        tree.parents.append(parent)
        tree.bones.append(bone)
        tree.is_end_site.append(False)
        kids = skeleton.children.get(bone, [])
        if not kids and bone != "root":
            tree.names.append(f"{bone}_end")
            tree.parents.append(index)
            tree.bones.append(bone)
            tree.is_end_site.append(True)
        stack.extend((kid, index) for kid in reversed(kids))
    return tree


def compute_pose(
    skeleton: AsfSkeleton, motion: AmcMotion, tree: PointTree
) -> tuple[np.ndarray, np.ndarray]:
    """Positions ``(F, P, 3)`` in file units and rotations ``(F, P, 3, 3)``, float64.

    Parameters
    ----------
    skeleton : AsfSkeleton
        Parsed ASF: rest directions, lengths, axis frames and dof (angles in its unit).
    motion : AmcMotion
        Parsed AMC values for ``skeleton``, in the AMC's angle unit.
    tree : PointTree
        Points of ``skeleton`` from :func:`build_points`.

    Returns
    -------
    positions : np.ndarray
        ``(F, P, 3)`` float64 positions in file units, in the files' axes (no up-axis
        change); ``F`` is ``motion.n_frames`` (frames in the file, gaps not filled), ``P``
        is ``len(tree.names)``.
    rotations : np.ndarray
        ``(F, P, 3, 3)`` float64 global rotation matrices ``G`` (End Sites: their bone's).
    """
    to_degrees = 180.0 / np.pi
    asf_angle_scale = to_degrees if skeleton.angle_unit == "rad" else 1.0
    amc_angle_scale = to_degrees if motion.angle_unit == "rad" else 1.0
    n_points = len(tree.names)
    root = skeleton.root

    offsets = np.zeros((n_points, 3))
    axis_frames: dict[str, np.ndarray] = {}  # bone -> C
    for p, bone_name in enumerate(tree.bones):
        if bone_name == "root":
            continue
        bone = skeleton.bones[bone_name]
        if tree.is_end_site[p]:
            offsets[p] = bone.direction * bone.length
        else:
            parent_bone = tree.bones[tree.parents[p]]
            if parent_bone != "root":
                parent = skeleton.bones[parent_bone]
                offsets[p] = parent.direction * parent.length
            axis_frames[bone_name] = axis_frame(bone.axis_angles * asf_angle_scale, bone.axis_order)
    root_preset = axis_frame(root.orientation * asf_angle_scale, root.axis_order)

    translated = any(t in root.order for t in TRANSLATION_DOFS) or bool(root.position.any())
    translated = translated or any(
        d in TRANSLATION_DOFS or d == "l" for b in skeleton.bones.values() for d in b.dof
    )
    n_frames = motion.n_frames
    positions = np.empty((n_frames, n_points, 3))
    rotations = np.empty((n_frames, n_points, 3, 3))
    for start, stop in chunk_bounds(n_frames, CHUNK_FRAMES):
        f = stop - start
        local = np.empty((f, n_points, 3, 3))
        local[:] = np.eye(3)
        translations = np.zeros((f, n_points, 3)) if translated else None
        for p, bone_name in enumerate(tree.bones):
            if tree.is_end_site[p]:
                continue
            if bone_name == "root":
                dof = root.order
            else:
                dof = skeleton.bones[bone_name].dof
            vals = motion.values[bone_name][start:stop]
            rot_cols = [k for k, d in enumerate(dof) if d in ROTATION_DOFS]
            axes = "".join(dof[k][1].upper() for k in rot_cols)
            rotation = fixed_axis_matrices(vals[:, rot_cols] * amc_angle_scale, axes)
            shift = np.zeros((f, 3))
            for k, d in enumerate(dof):
                if d in TRANSLATION_DOFS:
                    shift[:, TRANSLATION_DOFS.index(d)] = vals[:, k]
            if bone_name == "root":
                local[:, p] = root_preset @ rotation
                if translations is not None:
                    translations[:, p] = root.position + shift
                continue
            frame_c = axis_frames[bone_name]
            local[:, p] = frame_c @ rotation @ frame_c.T
            if translations is not None:
                translations[:, p] += shift @ frame_c.T
                if "l" in dof:
                    stretch = vals[:, dof.index("l"), None] * skeleton.bones[bone_name].direction
                    for q in range(n_points):
                        if tree.parents[q] == p:
                            translations[:, q] += stretch
        pos, rot = forward_kinematics(tree.parents, offsets, local, translations)
        positions[start:stop] = pos
        rotations[start:stop] = rot
    return positions, rotations


__all__ = ["CHUNK_FRAMES", "PointTree", "build_points", "compute_pose"]
