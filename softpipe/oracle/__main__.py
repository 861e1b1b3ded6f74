"""softpipe as the oracle for GPU variants (docs/oracle.md): the golden-scene suite,
its export as portable bundles, and the check of a variant against softpipe's references.

  list                       the scenes: name, size, what they probe, their programs
  export DIR                 every scene's bundle and manifest.json into DIR
  check (--twins | --glsl PROGRAM VERTEX FRAGMENT ... | --images DIR)
                             classify each differing pixel of the variant's images;
                             exit 0 when every scene passes, 1 when one fails or has no
                             image, 2 for bad input (one line, before any work)
  bugs                       the seeded-bug catalogue: every bug on every scene it
                             applies to; exit 0 when every bug is caught
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from softpipe.cli import check_folder, parser_for
from softpipe.parallel import WorkerError, add_executor_arguments, executor_from_args
from softpipe.programs.glsl import GLSLProgram

from .bugs import add_bugs_command, run_bugs_command
from .bundle import BundleError, export_scene, load_scene, read_variant_image, write_manifest
from .check import CheckTask, run_check
from .report import check_summary, scene_line, write_report
from .scene import Scene
from .scenes import SCENES


def build_parser() -> argparse.ArgumentParser:
    parser = parser_for("python -m softpipe.oracle", __doc__)
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    commands.add_parser("list", help="the scenes: name, size, probes")
    export = commands.add_parser("export", help="write the scenes' bundles and a manifest")
    export.add_argument("folder", type=Path, metavar="DIR",
                        help="made (or a previous export, replaced) when the export is whole")
    export.add_argument("--scenes", nargs="+", metavar="NAME", help="only these scenes")
    check = commands.add_parser("check", help="check a variant against the references")
    variant = check.add_mutually_exclusive_group(required=True)
    variant.add_argument("--images", type=Path, metavar="DIR",
                         help="the variant's renders of an export, DIR/<scene>.png")
    variant.add_argument("--glsl", nargs=3, action="append",
                         metavar=("PROGRAM", "VERTEX_FILE", "FRAGMENT_FILE"),
                         help="draw the scenes using program PROGRAM (e.g. reflect) on the "
                              "GL device with these shaders (repeatable)")
    variant.add_argument("--twins", action="store_true",
                         help="draw every scene on the GL device with softpipe's GLSL twins")
    check.add_argument("--bundle", type=Path, metavar="EXPORT_DIR",
                       help="the scenes and references of an export, not the suite's")
    check.add_argument("--scenes", nargs="+", metavar="NAME", help="only these scenes")
    check.add_argument("--out", type=Path, metavar="REPORT_DIR",
                       help="write report.md, report.html and the pictures there")
    check.add_argument("--json", action="store_true", help="the verdicts as JSON on stdout")
    add_executor_arguments(check)
    add_bugs_command(commands)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command == "list":
        for scene in (make() for make in SCENES.values()):
            programs = ", ".join(f"{name}={scene.programs[name].factory}"
                                 for name in scene.program_names()) or "fixed function"
            print(f"{scene.name}  {scene.width}x{scene.height}  {', '.join(scene.probes)}  "
                  f"[{programs}]")
        return 0
    if args.command == "export":
        return run_export(parser, args)
    if args.command == "bugs":
        return run_bugs_command(parser, args)
    return run_check_command(parser, args)


def chosen_names(parser: argparse.ArgumentParser, names: list[str] | None,
                 known: list[str]) -> list[str]:
    """``--scenes``' names (each must be known), in the suite's order; all by default."""
    if not names:
        return known
    unknown = [name for name in names if name not in known]
    if unknown:
        parser.error(f"--scenes: no scene {', '.join(unknown)} (python -m softpipe.oracle "
                     f"list names them)")
    return [name for name in known if name in names]


def check_new_folder(parser: argparse.ArgumentParser, option: str, folder: Path,
                     marker: str) -> None:
    """Exit 2 unless ``folder`` can be made whole at the end: not a file, and either new,
    empty, or an earlier output (it holds ``marker``), in a folder that takes files."""
    if folder.exists() and not folder.is_dir():
        parser.error(f"{option} {folder}: is a file; give a folder")
    if folder.is_dir() and any(folder.iterdir()) and not (folder / marker).is_file():
        parser.error(f"{option} {folder}: holds other files (no {marker}); give a new or "
                     f"empty folder")
    check_folder(parser, option, folder.absolute().parent)


@contextmanager
def folder_replaced_at_end(folder: Path) -> Iterator[Path]:
    """A temporary folder beside ``folder`` to fill, put in ``folder``'s place when the
    block ends (an older one removed) and removed if the block fails: no partial output."""
    folder = folder.absolute()
    temporary = folder.with_name(f".{folder.name}.{os.getpid()}.partial")
    temporary.mkdir()
    try:
        yield temporary
    except BaseException:
        shutil.rmtree(temporary, ignore_errors=True)
        raise
    if folder.exists():
        old = folder.with_name(f".{folder.name}.{os.getpid()}.old")
        os.replace(folder, old)
        os.replace(temporary, folder)
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.replace(temporary, folder)


def run_export(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    names = chosen_names(parser, args.scenes, list(SCENES))
    check_new_folder(parser, "export", args.folder, "manifest.json")
    with folder_replaced_at_end(args.folder) as folder:
        entries = [export_scene(SCENES[name](), folder / name) for name in names]
        write_manifest(folder, entries)
    print(f"exported {len(entries)} scenes to {args.folder}")
    return 0


def run_check_command(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    """Validate everything (scenes, bundle files, images, shaders, options), then check
    each scene on the executor, print the verdicts and write the report."""
    executor = executor_from_args(parser, args)
    if args.out is not None:
        check_new_folder(parser, "--out", args.out, "report.md")
    scenes, bundles = suite_or_bundle(parser, args)
    tasks, source = variant_tasks(parser, args, scenes, bundles)
    try:
        results = executor.map(run_check, tasks)
    except WorkerError as error:
        print(f"softpipe.oracle check: {error}", file=sys.stderr)
        return 2
    verdicts = [result.verdict for result in results]
    if args.json:
        print(json.dumps({"summary": check_summary(verdicts), "variant": source,
                          "passed": all(v.passed for v in verdicts),
                          "scenes": [v.as_dict() for v in verdicts]}, indent=1))
    else:
        for verdict in verdicts:
            print(scene_line(verdict))
        print(check_summary(verdicts))
    if args.out is not None:
        with folder_replaced_at_end(args.out) as folder:
            write_report(folder, results, source)
    return 0 if all(v.passed for v in verdicts) else 1


def suite_or_bundle(parser: argparse.ArgumentParser,
                    args: argparse.Namespace) -> tuple[list[Scene], dict[str, Path]]:
    """The scenes to check (the suite's, or an export's, every file of each bundle read
    now) and, for an export, each scene's bundle folder."""
    if args.bundle is None:
        names = chosen_names(parser, args.scenes, list(SCENES))
        return [SCENES[name]() for name in names], {}
    manifest = args.bundle / "manifest.json"
    try:
        entries = json.loads(manifest.read_text())["scenes"]
        folders = {entry["name"]: args.bundle / entry["folder"] for entry in entries}
    except (OSError, ValueError, KeyError, TypeError) as error:
        parser.error(f"--bundle {args.bundle}: manifest.json: cannot read "
                     f"({getattr(error, 'strerror', None) or error})")
    names = chosen_names(parser, args.scenes, list(folders))
    scenes = []
    for name in names:
        try:
            scenes.append(load_scene(folders[name])[0])
        except BundleError as error:
            parser.error(f"--bundle: {error}")
    return scenes, {name: folders[name] for name in names}


def variant_tasks(parser: argparse.ArgumentParser, args: argparse.Namespace,
                  scenes: list[Scene], bundles: dict[str, Path]) -> tuple[list[CheckTask], str]:
    """One :class:`CheckTask` per scene, with its variant image read or its shaders
    compiled now; and what the variant is, in words."""
    if args.images is not None:
        if not args.images.is_dir():
            parser.error(f"--images: there is no folder {args.images}")
        tasks = []
        for scene in scenes:
            path = args.images / f"{scene.name}.png"
            if not path.is_file():
                tasks.append(CheckTask(scene.name, bundles.get(scene.name),
                                       missing=f"no image {path}"))
                continue
            try:
                image = read_variant_image(path, scene.name, scene.width, scene.height)
            except BundleError as error:
                parser.error(f"--images: {error}")
            tasks.append(CheckTask(scene.name, bundles.get(scene.name), image=image))
        return tasks, f"images in {args.images}"
    require_gl(parser, "--glsl" if args.glsl else "--twins")
    programs: dict[str, GLSLProgram] = {}
    if args.glsl:
        programs = variant_programs(parser, args.glsl, scenes)
        if not args.scenes:
            scenes = [scene for scene in scenes
                      if set(programs) & set(scene.program_names())]
    tasks = [CheckTask(scene.name, bundles.get(scene.name), gl=True,
                       programs={name: program for name, program in programs.items()
                                 if name in scene.program_names()})
             for scene in scenes]
    if not args.glsl:
        return tasks, "softpipe's GLSL twins on the GL device"
    return tasks, ("GLSL on the GL device: " + ", ".join(
        f"{name} ({vertex}, {fragment})" for name, vertex, fragment in args.glsl))


def require_gl(parser: argparse.ArgumentParser, option: str) -> None:
    """Exit 2 unless an OpenGL context can be made here."""
    try:
        from softpipe.gl.shared import shared_context
        shared_context()
    except (ImportError, RuntimeError) as error:
        parser.error(f"{option}: needs the GL device: {error}")


def variant_programs(parser: argparse.ArgumentParser, triples: list[list[str]],
                     scenes: list[Scene]) -> dict[str, GLSLProgram]:
    """``--glsl``'s programs, each read and compiled on the GL device now; exit 2 naming
    the first scene that uses it, the file and the compiler's first error line."""
    from softpipe.gl.shared import shared_context
    programs: dict[str, GLSLProgram] = {}
    for name, vertex, fragment in triples:
        users = [scene.name for scene in scenes if name in scene.program_names()]
        if name in programs:
            parser.error(f"--glsl {name}: given twice")
        if not users:
            known = sorted({p for scene in scenes for p in scene.program_names()})
            parser.error(f"--glsl {name}: no scene uses a program {name!r} (they use "
                         f"{', '.join(known) or 'none'})")
        sources = []
        for path in (vertex, fragment):
            try:
                sources.append(Path(path).read_text())
            except (OSError, UnicodeDecodeError) as error:
                parser.error(f"{users[0]}: --glsl {name} {path}: cannot read "
                             f"({getattr(error, 'strerror', None) or error})")
        try:
            program = GLSLProgram(*sources)
        except TypeError:
            parser.error(f"{users[0]}: --glsl {name}: {vertex} or {fragment} is empty")
        shared = shared_context()
        try:
            with shared.current():
                shared.compiled(program)
        except Exception as error:      # moderngl.Error: the compiler's or linker's log
            parser.error(f"{users[0]}: --glsl {name}: "
                         f"{compiler_error(str(error), vertex, fragment)}")
        programs[name] = program
    return programs


def compiler_error(log: str, vertex: str, fragment: str) -> str:
    """``FILE: first error line`` of moderngl's compile log (``vertex_shader`` or
    ``fragment_shader`` heads the failing stage's part); both files for a link error."""
    lines = [line.strip() for line in log.splitlines() if line.strip()]
    stage = next((line for line in lines if line.endswith("_shader")), None)
    where = {"vertex_shader": vertex, "fragment_shader": fragment}.get(
        stage or "", f"{vertex} + {fragment} (linking)")
    first = next((line for line in lines if "error" in line.lower()
                  and "failed" not in line.lower()), lines[-1] if lines else log)
    return f"{where}: {first}"


if __name__ == "__main__":
    sys.exit(main())
