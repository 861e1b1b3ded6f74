"""Tools for watching the pipeline work: the history of a pixel (which clears and
fragments reached it, what each test did), step-through recordings of a sequence of
calls with the buffers after each, and pictures of those buffers. See docs/teaching.md."""

from ..pipeline.trace import Call, ClearEvent, FragmentEvent, PixelHistory
from .buffer_images import depth_image, save_strip, snapshot_strip, stencil_image
from .step_through import Recorder, Step

__all__ = ["Call", "ClearEvent", "FragmentEvent", "PixelHistory", "Recorder", "Step",
           "depth_image", "save_strip", "snapshot_strip", "stencil_image"]
