"""One scene's check as a task an executor runs (:func:`softpipe.parallel.run_all`): the
scene (from the suite or an export's bundle), softpipe's envelopes, the variant's image
(given, or drawn on the GL device with the variant's shaders or softpipe's GLSL twins)
and the :class:`~.classify.Verdict`. Tasks and results are plain data, so they travel to
worker processes and Dask workers."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from softpipe.programs.glsl import GLSLProgram

from .bundle import load_scene
from .classify import Verdict, classify, envelopes, missing
from .replay import render
from .scene import Scene
from .scenes import SCENES


@dataclass(frozen=True)
class CheckTask:
    """Check scene ``name``: from the suite, or from the bundle in ``bundle`` (a folder)
    with its reference. The variant is ``image`` (H, W, 3) uint8, or drawn on the GL
    device (``gl``) with ``programs`` (program name -> GLSL) replacing the twins;
    ``missing`` (why) when there is no image."""

    name: str
    bundle: Path | None = None
    image: np.ndarray | None = None
    gl: bool = False
    programs: Mapping[str, GLSLProgram] = field(default_factory=dict)
    missing: str | None = None


@dataclass(frozen=True)
class CheckResult:
    """A task's verdict, with the reference and variant images it compared (None for a
    missing variant)."""

    verdict: Verdict
    reference: np.ndarray | None = None
    variant: np.ndarray | None = None


def task_scene(task: CheckTask) -> tuple[Scene, np.ndarray]:
    """The task's scene and its reference RGB8 (the bundle's, or softpipe's render)."""
    if task.bundle is not None:
        scene, reference = load_scene(task.bundle)
        return scene, reference.rgb8
    scene = SCENES[task.name]()
    return scene, render(scene).rgb8


def run_check(task: CheckTask) -> CheckResult:
    """Check one scene (:class:`CheckTask`)."""
    scene, reference = task_scene(task)
    if task.missing is not None:
        return CheckResult(missing(scene, task.missing))
    bounds = envelopes(scene)
    if task.gl:
        from softpipe.gl import GLDevice
        variant = render(scene, device=GLDevice, programs=dict(task.programs)).rgb8
    else:
        assert task.image is not None
        variant = task.image
    return CheckResult(classify(reference, variant, bounds), reference, variant)
