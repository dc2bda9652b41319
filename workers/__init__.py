"""The Celery app and thin tasks: ids in, services do the work."""

from workers.app import app

__all__ = ["app"]
