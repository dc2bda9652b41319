"""Writers: a Motion out to a file format (BVH)."""

from buyofu.writers.bvh import bvh_refusal, bvh_text, write_bvh

__all__ = ["bvh_refusal", "bvh_text", "write_bvh"]
