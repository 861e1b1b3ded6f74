"""The seeded-bug catalogue: mistakes a GLSL/GPU developer really makes when porting the
lecture's techniques, each a mutation of softpipe's GLSL twins or of a scene's GL calls,
to prove that the check catches real bugs (issue 15, docs/oracle.md).

A :class:`SeededBug` mutates either the twins' source text (:class:`Edit`: a string
replacement in the vertex or fragment shader, which must change the source) or the
scene's calls and textures (a ``Scene -> Scene | None`` transform). A bug *applies* to a
scene when it changes one of the programs its draws use (an edit of Cg's library counts
only where the shader's own code calls the edited function) or, for a transform, the
scene. The bug's variant is drawn on the GL device with the mutated shaders (the other
programs with their twins) and compared with softpipe's reference of the unmutated
scene; the bug is **caught** when at least one scene it applies to fails the check.

``python -m softpipe.oracle bugs`` runs every bug on every scene it applies to.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from softpipe.programs.glsl import CG_LIBRARY, GLSLProgram
from softpipe.textures import CubeMap

from .classify import Envelopes, Verdict, classify, envelopes
from .replay import render
from .scene import Scene
from .scenes import all_scenes

STAGES = ("vertex", "fragment")


@dataclass(frozen=True)
class Edit:
    """Replace ``old`` with ``new`` in the ``stages`` of a twin. With ``calls``, only in a
    shader whose own code (outside Cg's pasted library) contains that text: an edit of a
    library function applies where the shader calls it."""

    old: str
    new: str
    stages: tuple[str, ...] = STAGES
    calls: str = ""

    def apply(self, stage: str, source: str) -> str:
        if stage not in self.stages or self.old not in source:
            return source
        if self.calls and self.calls not in source.replace(CG_LIBRARY.strip("\n"), ""):
            return source
        edited = source.replace(self.old, self.new)
        assert edited != source, f"edit {self.old!r} -> {self.new!r} changed nothing"
        return edited


@dataclass(frozen=True)
class SeededBug:
    """One seeded bug: a ``name`` (a CLI word), a ``description`` of the mistake, and its
    mutation: ``edits`` of the GLSL twins or a ``transform`` of the scene (None where it
    does not apply)."""

    name: str
    description: str
    edits: tuple[Edit, ...] = ()
    transform: Callable[[Scene], Scene | None] | None = None

    def __post_init__(self):
        if bool(self.edits) == (self.transform is not None):
            raise ValueError(f"{self.name}: give either edits or a transform")

    def mutated_shaders(self, shaders: GLSLProgram) -> GLSLProgram | None:
        """``shaders`` with the edits made, or None where none applies."""
        sources = {}
        for stage in STAGES:
            source = getattr(shaders, f"{stage}_source")
            for edit in self.edits:
                source = edit.apply(stage, source)
            sources[f"{stage}_source"] = source
        mutated = GLSLProgram(**sources)
        return None if mutated == shaders else mutated

    def variant(self, scene: Scene) -> tuple[Scene, dict[str, GLSLProgram]] | None:
        """The scene and the programs (by name) the GL device draws for this bug, or None
        where the bug does not apply to ``scene``."""
        twins = glsl_twins(scene)
        if self.transform is not None:
            mutated = self.transform(scene)
            return None if mutated is None else (mutated, twins)
        changed = {}
        for name in scene.program_names():
            shaders = self.mutated_shaders(twins[name])
            if shaders is not None:
                changed[name] = shaders
        return (scene, {**twins, **changed}) if changed else None


def glsl_twins(scene: Scene) -> dict[str, GLSLProgram]:
    """Every program of ``scene`` as its GLSL twin (each lecture program has one)."""
    twins = {}
    for name, spec in scene.programs.items():
        shaders = spec.build().glsl
        if shaders is None:
            raise ValueError(f"{scene.name}: program {name!r} has no GLSL twin")
        twins[name] = shaders
    return twins


# -- the scene transforms --------------------------------------------------------------

_Z_SWAPPED = [0, 1, 2, 3, 5, 4]          # +X, -X, +Y, -Y, then -Z where +Z goes


def _cube_faces_swapped(scene: Scene) -> Scene | None:
    textures = {name: CubeMap(texture.faces[_Z_SWAPPED], min_filter=texture.min_filter,
                              mag_filter=texture.mag_filter, seamless=texture.seamless)
                if isinstance(texture, CubeMap) else texture
                for name, texture in scene.textures.items()}
    used = {name for draw in scene.draws for name in draw.get("textures", {}).values()}
    if not any(isinstance(scene.textures[name], CubeMap) for name in used):
        return None
    return dataclasses.replace(scene, textures=textures)


def _projective(matrix) -> np.ndarray | None:
    """The math matrix of a load/mult_matrix argument (4x4 rows, or 16 floats column by
    column) when its bottom row is not (0, 0, 0, 1): a projection, as the shadow matrix."""
    array = np.asarray(matrix, dtype=float)
    math = array.reshape(4, 4).T if array.shape == (16,) else array
    return None if np.array_equal(math[3], [0.0, 0.0, 0.0, 1.0]) else math


def _shadow_matrix_transposed(scene: Scene) -> Scene | None:
    calls, mode, changed = [], "MODELVIEW", False
    for call in scene.calls:
        if call[0] == "matrix_mode":
            mode = call[1]
        elif call[0] in ("mult_matrix", "load_matrix") and mode == "MODELVIEW":
            math = _projective(call[1])
            if math is not None:
                call, changed = (call[0], math.T.tolist()), True
        calls.append(call)
    return dataclasses.replace(scene, calls=tuple(calls)) if changed else None


def _stencil_op_wrong(scene: Scene) -> Scene | None:
    calls, changed = [], False
    for call in scene.calls:
        if call[0] == "stencil_op" and call[3] != "KEEP":
            call, changed = ("stencil_op", call[3], "KEEP", "KEEP"), True
        calls.append(call)
    return dataclasses.replace(scene, calls=tuple(calls)) if changed else None


# -- the catalogue ----------------------------------------------------------------------

_HALF_TEXEL = "texture({0}, {1} + 0.5 / vec2(textureSize({0}, 0)))"
_ENCODE = ("out vec4 fragColor;\nvoid linearMain();\nvoid main() {\n    linearMain();\n"
           "    fragColor.rgb = pow(max(fragColor.rgb, 0.0), vec3(1.0 / 2.2));\n}")

BUGS: tuple[SeededBug, ...] = (
    SeededBug(
        "reflect-sign",
        "R = 2 (N.I) N - I, the Phong lighting formula (whose L points to the light) used "
        "with Cg's I, which points from the eye: R points the wrong way (Cg: I - 2 (N.I) N).",
        edits=(Edit("return I - 2.0 * dot(N, I) * N;", "return 2.0 * dot(N, I) * N - I;",
                    calls="cgReflect("),)),
    SeededBug(
        "missing-normalize",
        "An interpolated (or transformed) vector used as a unit vector: the normal N, the "
        "bump's light vector and the world normal are not normalized.",
        edits=(Edit("cgReflect(I, normalize(N))", "cgReflect(I, N)"),
               Edit("vec3 n = normalize(N);", "vec3 n = N;"),
               Edit("vec3 unitVector(vec3 v) { return normalize(v); }",
                    "vec3 unitVector(vec3 v) { return v; }"),
               Edit("n = normalize(mat3(modelToWorld) * normal);",
                    "n = mat3(modelToWorld) * normal;"))),
    SeededBug(
        "normalized-incident",
        "I = normalize(positionW - eyePositionW) per vertex where C7E1v leaves I unnormalized: "
        "the interpolated I (or R) is no longer affine in the position, wrong inside "
        "large triangles.",
        edits=(Edit("incident = positionW - eyePositionW;",
                    "incident = normalize(positionW - eyePositionW);", ("vertex",)),)),
    SeededBug(
        "cube-faces-swapped",
        "The +Z and -Z faces of a cube map uploaded in each other's place (a right-handed "
        "convention carried into GL's left-handed cube-map space).",
        transform=_cube_faces_swapped),
    SeededBug(
        "half-texel-offset",
        "Half a texel added to the 2D texture coordinates (Direct3D 9's pixel-centre fix "
        "carried into GL, where texel centres already lie at (i + 0.5) / N).",
        edits=(Edit("texture(decalMap, texCoord)",
                    _HALF_TEXEL.format("decalMap", "texCoord"), ("fragment",)),
               Edit("texture(normalMap, normalMapTexCoord)",
                    _HALF_TEXEL.format("normalMap", "normalMapTexCoord"), ("fragment",)))),
    SeededBug(
        "srgb-linear",
        "The output gamma-encoded (pow 1/2.2) for a framebuffer GL writes linearly: the "
        "sRGB/linear mix-up that brightens every mid-tone.",
        edits=(Edit("void main()", "void linearMain()", ("fragment",)),
               Edit("out vec4 fragColor;", _ENCODE, ("fragment",)))),
    SeededBug(
        "fresnel-power",
        "pow's arguments swapped in the empirical Fresnel factor: pow(power, 1 + I.N) for "
        "pow(1 + I.N, power), the exponent wrong.",
        edits=(Edit("pow(max(1.0 + dot(I, N), 0.0), power)",
                    "pow(power, max(1.0 + dot(I, N), 0.0))", calls="fresnelEmpirical("),)),
    SeededBug(
        "eta-inverted",
        "etaRatio taken as n2/n1 (glass over air, 1.5) where Cg's refract wants n1/n2: "
        "the ray bends the wrong way, TIR where there is none.",
        edits=(Edit("vec3 cgRefract(vec3 I, vec3 N, float etaRatio) {",
                    "vec3 cgRefract(vec3 I, vec3 N, float etaRatio) {\n"
                    "    etaRatio = 1.0 / etaRatio;", calls="cgRefract("),
               Edit("vec3 slideRefract(vec3 i, vec3 n, float r) {",
                    "vec3 slideRefract(vec3 i, vec3 n, float r) {\n    r = 1.0 / r;",
                    calls="slideRefract("),
               Edit("float fresnelExact(vec3 I, vec3 N, float eta) {",
                    "float fresnelExact(vec3 I, vec3 N, float eta) {\n    eta = 1.0 / eta;",
                    calls="fresnelExact("))),
    SeededBug(
        "shadow-matrix-transposed",
        "The planar shadow matrix handed to glMultMatrixf row by row (C's row-major "
        "GLfloat[4][4]) where GL reads it column by column.",
        transform=_shadow_matrix_transposed),
    SeededBug(
        "stencil-op-wrong",
        "glStencilOp(op, KEEP, KEEP) for glStencilOp(KEEP, KEEP, op): the first argument is "
        "sfail, not the op when the test passes, so the stencil is written on the wrong event.",
        transform=_stencil_op_wrong),
)
"""Every seeded bug, in the order the report lists them."""


# -- running the catalogue --------------------------------------------------------------

@dataclass(frozen=True)
class BugResult:
    """One bug over the suite: the check's verdict on each scene it applies to."""

    bug: str
    scenes: tuple[Verdict, ...] = field(default_factory=tuple)

    @property
    def caught(self) -> bool:
        return any(not verdict.passed for verdict in self.scenes)

    @property
    def worst(self) -> Verdict | None:
        """The scene with the most unexplained pixels (the first of ties)."""
        return max(self.scenes, key=lambda result: result.unexplained, default=None)


def run_bugs(bugs: Sequence[SeededBug] = BUGS, scenes: Sequence[Scene] | None = None,
             on_variant: Callable[[SeededBug, Scene, np.ndarray, np.ndarray], None]
             | None = None) -> list[BugResult]:
    """Every bug on every scene it applies to (default: the whole suite), each variant
    drawn on the GL device; ``on_variant(bug, scene, reference, variant)`` sees each
    pair of RGB8 images. Each scene's reference and envelopes are rendered once, on
    softpipe, and shared by the bugs."""
    from softpipe.gl import GLDevice

    scenes = all_scenes() if scenes is None else list(scenes)
    references: dict[str, tuple[np.ndarray, Envelopes]] = {}
    results = []
    for bug in bugs:
        per_scene = []
        for scene in scenes:
            variant = bug.variant(scene)
            if variant is None:
                continue
            if scene.name not in references:
                references[scene.name] = render(scene).rgb8, envelopes(scene)
            reference, envelope = references[scene.name]
            mutated, programs = variant
            image = render(mutated, device=GLDevice, programs=programs).rgb8
            per_scene.append(classify(reference, image, envelope))
            if on_variant is not None:
                on_variant(bug, scene, reference, image)
        results.append(BugResult(bug.name, tuple(per_scene)))
    return results


def summary_line(results: Sequence[BugResult]) -> str:
    """"caught 9 of 10 seeded bugs (90%): a, b, ...; missed: c" (each bug named)."""
    caught = [result.bug for result in results if result.caught]
    missed = [result.bug for result in results if not result.caught]
    rate = 100.0 * len(caught) / len(results) if results else 0.0
    line = (f"caught {len(caught)} of {len(results)} seeded bugs ({rate:.0f}%): "
            f"{', '.join(caught) or 'none'}")
    return line + (f"; missed: {', '.join(missed)}" if missed else "")


def table(results: Sequence[BugResult]) -> str:
    """The Markdown table: bug, scenes applied, scenes failed, its worst scene and that
    scene's unexplained pixels (of its budget)."""
    rows = ["| bug | scenes applied | scenes failed | worst scene | unexplained |",
            "|---|---:|---:|---|---:|"]
    for result in results:
        worst = result.worst
        failed = sum(not verdict.passed for verdict in result.scenes)
        where, count = ("-", "-") if worst is None else (
            worst.scene, f"{worst.unexplained} (budget {worst.budget})")
        rows.append(f"| {result.bug} | {len(result.scenes)} | {failed} | {where} | {count} |")
    return "\n".join(rows)


def as_json(results: Sequence[BugResult]) -> dict:
    return {"summary": summary_line(results),
            "bugs": [{"bug": result.bug, "caught": result.caught,
                      "scenes": [verdict.as_dict() for verdict in result.scenes]}
                     for result in results]}


# -- the subcommand ---------------------------------------------------------------------

def add_bugs_command(commands) -> None:
    """Add ``bugs`` to the oracle's subcommands (``commands`` from add_subparsers)."""
    parser = commands.add_parser(
        "bugs", help="run the seeded-bug catalogue: every bug on every scene it applies to",
        description="Draw each seeded bug's variant on the GL device and check it against "
                    "softpipe's reference; exit 0 when every bug is caught.")
    parser.add_argument("--out", type=Path, metavar="DIR",
                        help="write bugs.md, bugs.json and each bug's worst-scene variant "
                             "and reference PNGs into DIR (made if missing)")
    parser.add_argument("--json", action="store_true",
                        help="print the results as JSON on stdout instead of the table")
    parser.add_argument("--bugs", nargs="+", metavar="NAME", choices=[b.name for b in BUGS],
                        help="only these bugs")


def run_bugs_command(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    """``bugs``: the table and summary line (or ``--json``); exit 0 when every bug is
    caught, 1 when one is missed, 2 (before any work) for an ``--out`` that cannot be
    written."""
    from softpipe.cli import check_folder, replaced_at_end
    from softpipe.textures.preview import png_bytes

    if args.out is not None:
        if args.out.exists() and not args.out.is_dir():
            parser.error(f"--out {args.out}: is a file; give a folder")
        check_folder(parser, "--out", args.out if args.out.exists() else args.out.absolute().parent)
    bugs = [bug for bug in BUGS if args.bugs is None or bug.name in args.bugs]
    images: dict[tuple[str, str], tuple[np.ndarray, np.ndarray]] = {}
    results = run_bugs(bugs, on_variant=lambda bug, scene, reference, variant:
                       images.__setitem__((bug.name, scene.name), (reference, variant)))
    if args.json:
        print(json.dumps(as_json(results), indent=2))
    else:
        print(table(results))
        print(summary_line(results))
    if args.out is not None:
        args.out.mkdir(exist_ok=True)
        for name, text in (("bugs.md", f"{summary_line(results)}\n\n{table(results)}\n"),
                           ("bugs.json", json.dumps(as_json(results), indent=2) + "\n")):
            with replaced_at_end(args.out / name) as temporary:
                temporary.write_text(text)
        for result in results:
            if result.worst is not None:
                reference, variant = images[result.bug, result.worst.scene]
                for kind, image in (("reference", reference), ("variant", variant)):
                    path = args.out / f"{result.bug}.{result.worst.scene}.{kind}.png"
                    with replaced_at_end(path) as temporary:
                        temporary.write_bytes(png_bytes(image))
    return 0 if all(result.caught for result in results) else 1
