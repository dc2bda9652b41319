"""The five Buyo-fu body parts and how a capture's joints or markers feed them.

Parts (codes from the Buyo-fu editor): ``HD`` head, ``BD`` body/torso, ``RAM`` right
arm, ``LAM`` left arm, ``LG`` legs (which carry the root). Each part is segmented from
representative points ("roles"): ``head``; ``chest``; ``right_hand``; ``left_hand``;
``right_foot`` and ``left_foot``. Every part is taken relative to the waist (``root``).

A :class:`PartMap` says which of a motion's points plays each role and which points
belong to which part (for drawing and for symbols). It is data: it serializes to JSON,
travels with every result, and can be given explicitly to override the automatic
mapping from joint names (CMU/ASF, Biovision/Mixamo, H-Anim) done by
:func:`auto_part_map`.
"""

from __future__ import annotations

import re
from collections.abc import Collection
from dataclasses import dataclass, field
from typing import Any

from buyofu.errors import ParameterError
from buyofu.motion import Motion

PARTS: tuple[str, ...] = ("HD", "BD", "RAM", "LAM", "LG")
PART_NAMES = {
    "HD": ("head", "頭部"),
    "BD": ("torso", "胴部"),
    "RAM": ("right arm", "右腕"),
    "LAM": ("left arm", "左腕"),
    "LG": ("legs", "脚部"),
}
# Representative roles of each part, in order.
PART_ROLES: dict[str, tuple[str, ...]] = {
    "HD": ("head",),
    "BD": ("chest",),
    "RAM": ("right_hand",),
    "LAM": ("left_hand",),
    "LG": ("right_foot", "left_foot"),
}
WAIST_ROLE = "root"

# Candidate joint names per role, best first, compared after normalisation
# (lower case, namespace prefixes such as "mixamorig:" or "Subject:" removed, and
# separators "_", "-", " ", "." removed). CMU/ASF, Biovision/Mixamo/Unity, H-Anim.
ROLE_CANDIDATES: dict[str, tuple[str, ...]] = {
    "root": ("root", "hips", "hip", "pelvis", "humanoidroot", "sacroiliac", "waist", "lowerback"),
    "chest": (
        "thorax",
        "chest",
        "spine2",
        "upperchest",
        "spine1",
        "upperback",
        "vt1",
        "vt6",
        "vl1",
        "spine3",
        "spine",
    ),
    "head": ("head", "skullbase", "upperneck", "neck1", "neck"),
    "neck": ("lowerneck", "neck", "vc7", "neck1"),
    "right_hand": ("rhand", "righthand", "rhand", "rwrist", "rightwrist", "rightforearmend"),
    "left_hand": ("lhand", "lefthand", "lhand", "lwrist", "leftwrist", "leftforearmend"),
    "right_elbow": ("rradius", "rightforearm", "relbow", "rightelbow", "rforearm"),
    "left_elbow": ("lradius", "leftforearm", "lelbow", "leftelbow", "lforearm"),
    "right_shoulder": ("rhumerus", "rightarm", "rshoulder", "rightshoulder", "ruparm"),
    "left_shoulder": ("lhumerus", "leftarm", "lshoulder", "leftshoulder", "luparm"),
    "right_foot": ("rfoot", "rightfoot", "rankle", "rightankle", "rtoes", "righttoebase"),
    "left_foot": ("lfoot", "leftfoot", "lankle", "leftankle", "ltoes", "lefttoebase"),
    "right_knee": ("rtibia", "rightleg", "rknee", "rightknee", "rshin"),
    "left_knee": ("ltibia", "leftleg", "lknee", "leftknee", "lshin"),
    "right_hip": ("rfemur", "rightupleg", "rhip", "righthip", "rthigh"),
    "left_hip": ("lfemur", "leftupleg", "lhip", "lefthip", "lthigh"),
}
# The point that starts each part's chain, for assigning every point to a part.
PART_ANCHORS: dict[str, tuple[str, ...]] = {
    "RAM": ("right_shoulder", "right_elbow", "right_hand"),
    "LAM": ("left_shoulder", "left_elbow", "left_hand"),
    "HD": ("neck", "head"),
    "LG": ("right_hip", "left_hip", "right_knee", "left_knee", "right_foot", "left_foot"),
}


def normalise_name(name: str) -> str:
    """A joint or marker name as the role candidates are written: the namespace prefix
    (``"mixamorig:"``, ``"Subject:"``) and separators removed, lower case.

    Parameters
    ----------
    name : str
        A joint or marker name from a file.

    Returns
    -------
    str

    Examples
    --------
    >>> normalise_name("mixamorig:RightHand"), normalise_name("r_wrist")
    ('righthand', 'rwrist')
    """
    base = name.rsplit(":", 1)[-1]
    return re.sub(r"[\s_\-.]", "", base).lower()


@dataclass
class PartMap:
    """Roles → point names, and part membership of every point.

    Attributes
    ----------
    roles : dict of str to str
        Role (``root``, ``head``, ``chest``, ``right_hand``, ...) → the point playing it.
    membership : dict of str to str
        Every point → the part code it belongs to (for drawing and for symbols).
    source : {"auto", "explicit"}
        Made by :func:`auto_part_map`, or given (:meth:`from_dict`).
    """

    roles: dict[str, str] = field(default_factory=dict)
    membership: dict[str, str] = field(default_factory=dict)  # point name -> part code
    source: str = "auto"  # "auto" or "explicit"

    def to_dict(self) -> dict[str, Any]:
        """The map as JSON: ``roles``, ``membership``, ``source``, and per part its roles,
        its waist and its points (the ``part_map`` of every result).

        Returns
        -------
        dict
        """
        parts = {
            part: {
                "roles": {r: self.roles.get(r) for r in PART_ROLES[part]},
                "waist": self.roles.get(WAIST_ROLE),
                "points": sorted(n for n, p in self.membership.items() if p == part),
            }
            for part in PARTS
        }
        return {
            "roles": dict(self.roles),
            "membership": dict(self.membership),
            "parts": parts,
            "source": self.source,
        }

    @classmethod
    def from_dict(
        cls,
        data: dict[str, Any],
        motion: Motion | None = None,
        *,
        names: Collection[str] | None = None,
    ) -> PartMap:
        """Build an explicit map (``buyofu segment --part-map MAP.json``).

        The map replaces the automatic one whole: a role it leaves out is not mapped (its
        part is unavailable; without ``root`` there is no waist, and positions are taken
        in the world frame, which the result's notes say).

        Parameters
        ----------
        data : dict
            ``{"roles": {role: point}, "membership": {point: part}}``; ``roles`` is
            required (a map without it was taken as an empty map); ``parts`` and
            ``source``, which :meth:`to_dict` writes, are read past; any other key is
            refused.
        motion : Motion, optional
            When given, every point named must be one of its joints or markers.
        names : collection of str, optional
            The same check against these point names (a stored capture's skeleton),
            when no motion is given.

        Returns
        -------
        PartMap
            With ``source="explicit"``.

        Raises
        ------
        ParameterError
            For an unknown role or part, or a point the motion does not have.
        """
        if not isinstance(data, dict) or not isinstance(data.get("roles"), dict):
            raise ParameterError(
                "a part map is a JSON object with a 'roles' object (role → joint or marker),"
                ' e.g. {"roles": {"root": "hips", "right_hand": "rhand"}}'
            )
        unknown = sorted(set(data) - {"roles", "membership", "parts", "source"})
        if unknown:
            raise ParameterError(
                f"part map: unknown key {unknown[0]!r}; a part map has 'roles' (role → joint"
                " or marker) and optionally 'membership' (point → part)"
            )
        if not isinstance(data.get("membership", {}), dict):
            raise ParameterError("part map: 'membership' is an object (point → part)")
        bad = [k for k, v in data["roles"].items() if not isinstance(v, str) or not v]
        if bad:
            raise ParameterError(
                f"part map: role {str(bad[0])!r} names no joint or marker (expected a name)"
            )
        roles = {str(k): str(v) for k, v in data["roles"].items()}
        membership = {str(k): str(v) for k, v in data.get("membership", {}).items()}
        known = set(ROLE_CANDIDATES) | {WAIST_ROLE}
        for role in roles:
            if role not in known:
                raise ParameterError(
                    f"part map: unknown role {role!r}; expected one of {', '.join(sorted(known))}"
                )
        for point, part in membership.items():
            if part not in PARTS:
                raise ParameterError(f"part map: point {point!r} assigned to unknown part {part!r}")
        if motion is not None:
            names = motion.names
        if names is not None:
            names = set(names)
            for role, point in roles.items():
                if point not in names:
                    raise ParameterError(
                        f"part map: role {role!r} names {point!r}, which is not a joint or"
                        f" marker of this capture"
                    )
            for point in membership:
                if point not in names:
                    raise ParameterError(
                        f"part map: {point!r} is not a joint or marker of this capture"
                    )
        return cls(roles=roles, membership=membership, source="explicit")


def auto_part_map(motion: Motion) -> PartMap:
    """Map a motion's points to roles by name, then assign every point to a part.

    Names are compared after :func:`normalise_name` with each role's candidates, best
    first (CMU/ASF, Biovision/Mixamo/Unity, H-Anim); End Sites are never used. A point
    belongs to the part of the nearest anchor up its parent chain.

    Parameters
    ----------
    motion : Motion
        Any capture.

    Returns
    -------
    PartMap
        With ``source="auto"``; a role no point matches is left out.

    Examples
    --------
    >>> from buyofu.synthetic import demo_motion
    >>> pm = auto_part_map(demo_motion(seconds=2)[0])
    >>> pm.roles["root"], pm.roles["right_hand"], pm.membership["rhand"]
    ('root', 'rhand', 'RAM')
    """
    usable = [
        i
        for i, e in enumerate(motion.is_end_site if motion.is_end_site is not None else [])
        if not e
    ]
    norm = {normalise_name(motion.names[i]): motion.names[i] for i in usable}
    roles: dict[str, str] = {}
    for role, candidates in ROLE_CANDIDATES.items():
        for cand in candidates:
            if cand in norm and norm[cand] not in roles.values():
                roles[role] = norm[cand]
                break
        else:
            # Names equal to the role itself (marker maps and sensor CSVs use roles).
            key = normalise_name(role)
            if key in norm:
                roles[role] = norm[key]
    if "head" in roles and roles.get("neck") == roles["head"]:
        del roles["neck"]
    return PartMap(roles=roles, membership=_membership(motion, roles), source="auto")


def _membership(motion: Motion, roles: dict[str, str]) -> dict[str, str]:
    anchor_part: dict[int, str] = {}
    for code, anchor_roles in PART_ANCHORS.items():
        for role in anchor_roles:
            if role in roles:
                anchor_part.setdefault(motion.index(roles[role]), code)
    out: dict[str, str] = {}
    for i, name in enumerate(motion.names):
        j = i
        part: str | None = None
        seen = 0
        while j >= 0 and seen <= len(motion.names):
            if j in anchor_part:
                part = anchor_part[j]
                break
            j = motion.parents[j]
            seen += 1
        if part is None:
            part = "LG" if roles.get(WAIST_ROLE) == name else "BD"
        out[name] = part
    return out


def resolve_parts(parts: list[str] | tuple[str, ...] | None) -> tuple[str, ...]:
    """Validate a requested list of part codes.

    Parameters
    ----------
    parts : sequence of str, optional
        Part codes in any case; None or empty means all five.

    Returns
    -------
    tuple of str
        Upper-case codes, duplicates dropped, in the order given.

    Raises
    ------
    ParameterError
        For a code that is not ``HD``, ``BD``, ``RAM``, ``LAM`` or ``LG``.

    Examples
    --------
    >>> resolve_parts(["ram", "LG", "RAM"]), resolve_parts(None)
    (('RAM', 'LG'), ('HD', 'BD', 'RAM', 'LAM', 'LG'))
    """
    if not parts:
        return PARTS
    out = []
    for p in parts:
        code = p.strip().upper()
        if code not in PARTS:
            raise ParameterError(f"unknown body part {p!r}; expected one of {', '.join(PARTS)}")
        if code not in out:
            out.append(code)
    return tuple(out)
