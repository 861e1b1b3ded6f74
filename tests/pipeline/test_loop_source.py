"""The fragment-loop generator itself (softpipe.pipeline.raster.loop_source), without
Numba: for every combination of features, traced and untraced, the generated source
compiles, reads ``ops`` at the indices OPS_LAYOUT gives each GL name, names every trace field by its
TRACE_LAYOUT index, and uses no name it does not define."""

import ast
import builtins
import itertools
import re
from dataclasses import fields

import pytest

from softpipe.pipeline.raster import (
    OPS_LAYOUT,
    TRACE_LAYOUT,
    LoopFeatures,
    fill,
    loop_features,
    loop_source,
    pack_ops,
)
from softpipe.programs import DECAL, FIXED_FUNCTION, reflection_program
from softpipe.state import FragmentOps

PROGRAMS = {"vertex colour": FIXED_FUNCTION.fragment, "decal (derivatives, a texture)":
            DECAL.fragment, "reflection (uniforms, two textures)":
            reflection_program(per_fragment=True).fragment}
SWITCHES = [f.name for f in fields(LoopFeatures) if f.type in (bool, "bool")]
FEATURES = [LoopFeatures(**dict(zip(SWITCHES, values, strict=True)), samples=samples)
            for samples in (1, 4)
            for values in itertools.product((False, True), repeat=len(SWITCHES))]
"""Every combination of the switches, with one sample and with four (GL_MULTISAMPLE on
and off)."""


def undefined_names(source: str) -> set[str]:
    """Names the module reads but never binds (a typo in the template would show here)."""
    tree = ast.parse(source)
    bound = set(dir(builtins))
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            bound.add(node.id)
        elif isinstance(node, ast.arg):
            bound.add(node.arg)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            bound.update((alias.asname or alias.name).split(".")[0] for alias in node.names)
        elif isinstance(node, ast.FunctionDef):
            bound.add(node.name)
    read = {node.id for node in ast.walk(tree)
            if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Load)}
    return read - bound


def assert_reads_ops_by_layout(source: str) -> None:
    """Every ``ops[...]`` the loop reads is an OPS_LAYOUT index, no GL name is left
    unresolved, and the tests read the entries GL's rules name."""
    at = {name: f"ops[{i}]" for i, name in enumerate(OPS_LAYOUT)}
    for index in re.findall(r"\bops\[([^\]]+)\]", source):
        assert index == "COLOR_MASK + c" or 0 <= int(index) < len(OPS_LAYOUT), index
    assert f"COLOR_MASK = {OPS_LAYOUT.index('color_mask_r')}" in source
    body = source.split('"""', 2)[2]
    assert not [name for name in OPS_LAYOUT if re.search(rf"\b{name}\b", body)]
    assert (f"compare({at['stencil_func']}, {at['stencil_ref']} & "
            f"{at['stencil_value_mask']}," in source)
    assert (f"passed = compare({at['depth_func']}, zs, depth[y, x])" in source
            or f"passed = compare({at['depth_func']}, zs, depth[y, x, m])" in source)
    assert f"op = {at['stencil_depth_pass']} if passed else {at['stencil_depth_fail']}" in source
    assert (f"blend(src, dst, {at['blend_src_rgb']}, {at['blend_dst_rgb']}, "
            f"{at['blend_src_alpha']}," in source)


@pytest.mark.parametrize("trace", [False, True], ids=["untraced", "traced"])
@pytest.mark.parametrize("program", PROGRAMS.values(), ids=PROGRAMS.keys())
def test_every_feature_combination_compiles_and_follows_the_layouts(program, trace):
    for features in FEATURES:
        if trace and features.samples > 1:       # a pixel history is one sample per pixel
            continue
        # a program defined in a notebook differs only in how PROGRAM is bound
        for importable in (True, False) if features == FEATURES[-1] else (True,):
            source = loop_source(program, features, trace, importable)
            compile(source, "<loop>", "exec")
            missing = undefined_names(source) - ({"PROGRAM"} if not importable else set())
            assert not missing, (features, missing)
            assert_reads_ops_by_layout(source)
            for name, on in zip((f.name.upper() for f in fields(LoopFeatures)),
                                (getattr(features, f.name) for f in fields(LoopFeatures)),
                                strict=True):
                assert f"\n{name} = {on}\n" in source
            if trace:
                for field in ("triangle", "depth", "depth_before", "depth_after",
                              "stencil_before", "stencil_after", "stencil_passed",
                              "depth_passed"):
                    assert f"trace_log[slot, rec, {TRACE_LAYOUT.index(field)}] =" in source
                for block in ("color_before", "program_color", "color_after"):
                    start = TRACE_LAYOUT.index(f"{block}_r")
                    assert f"trace_log[slot, rec, {start} + c] =" in source
            else:
                assert "trace" not in source.split('"""', 2)[2]


def test_pack_ops_follows_the_layout():
    ops = FragmentOps(depth_func=0x0203, stencil_func=0x0205, stencil_ref=7,
                      stencil_value_mask=0x0F, stencil_fail=0x1E01, stencil_depth_fail=0x1E02,
                      stencil_depth_pass=0x1E03, stencil_write_mask=0xF0, blend_src_rgb=0x0302,
                      blend_dst_rgb=0x0303, blend_src_alpha=1, blend_dst_alpha=0,
                      color_mask=(True, False, True, False))
    packed = pack_ops(ops)
    for i, name in enumerate(OPS_LAYOUT):
        expected = (ops.color_mask["rgba".index(name[-1])] if name.startswith("color_mask_")
                    else getattr(ops, name))
        assert packed[i] == expected, name
    assert packed.dtype.name == "int64" and len(packed) == len(OPS_LAYOUT)


def test_loop_features_write_depth_only_under_the_test_and_blend_only_when_writing():
    assert not loop_features(FragmentOps(depth_test=False, depth_mask=True), False).depth_write
    masked = FragmentOps(blend=True, color_mask=(False,) * 4)
    assert not loop_features(masked, False).blend and not loop_features(masked, False).color_write


def test_fill_indents_each_piece_to_its_placeholder():
    template = "def f():\n    {body}\n    if x:\n        {inner}\n    {empty}\n    return 1\n"
    out = fill(template, body="a = 1\nb = 2", inner="c = 3\nif c:\n    d = 4", empty="")
    assert out == ("def f():\n    a = 1\n    b = 2\n    if x:\n        c = 3\n        if c:\n"
                   "            d = 4\n    return 1\n")
