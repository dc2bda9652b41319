from __future__ import annotations

from typing import Any

from rest_framework import permissions


class OwnerOrStaffWrites(permissions.BasePermission):
    """Anyone who can see a capture may read it; only its owner (or staff) changes it."""

    def has_object_permission(self, request: Any, view: Any, obj: Any) -> bool:
        if request.method in permissions.SAFE_METHODS:
            return True
        owner_id = getattr(obj, "owner_id", None)
        if owner_id is None and hasattr(obj, "capture"):
            owner_id = obj.capture.owner_id
        return bool(request.user and (request.user.is_staff or owner_id == request.user.id))
