"""docs/glossary.md, the Hungarian-English glossary of the lecture: its tables parse, no
Hungarian term appears twice, every softpipe name it cites exists and every page or
notebook it links to is there."""

from __future__ import annotations

import importlib
import re
from pathlib import Path

import pytest

DOCS = Path(__file__).parents[1] / "docs"
GLOSSARY = DOCS / "glossary.md"
HEADER = ["Magyar", "English", "In softpipe", "Definition"]


def rows(text: str) -> list[list[str]]:
    """The cells of every table row under a header row equal to HEADER."""
    found, in_table = [], False
    for line in text.splitlines():
        if not line.startswith("|"):
            in_table = False
            continue
        cells = [cell.strip() for cell in line.strip().strip("|").split(" | ")]
        if cells == HEADER:
            in_table = True
        elif in_table and not set(line) <= set("|- "):
            assert len(cells) == len(HEADER), f"a row with {len(cells)} cells: {line}"
            found.append(cells)
    return found


def terms(cell: str) -> list[str]:
    """The Hungarian spellings of one cell, without bold, casefolded (so "OpenGL példa"
    and the slides' "OpenGl példa" are one term)."""
    return [term.replace("**", "").strip().casefold() for term in cell.split(" / ")]


def resolves(name: str) -> bool:
    """True when ``name`` (a.b.c) is a module or an attribute chain below one."""
    parts = name.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            target = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        for attribute in parts[cut:]:
            if not hasattr(target, attribute):
                return False
            target = getattr(target, attribute)
        return True
    return False


ROWS = rows(GLOSSARY.read_text(encoding="utf-8"))
NAMES = sorted({name for row in ROWS for name in re.findall(r"`(softpipe(?:\.\w+)*)`", row[2])})
LINKS = sorted({link for row in ROWS for link in re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)",
                                                            " ".join(row))})


def test_the_glossary_has_its_tables():
    assert len(ROWS) >= 100
    assert all(all(cell for cell in row) for row in ROWS), "an empty cell"
    assert all(row[2] for row in ROWS)


def test_no_hungarian_term_appears_twice():
    seen: dict[str, int] = {}
    for row in ROWS:
        for term in set(terms(row[0])):   # one row may give two spellings of a term
            seen[term] = seen.get(term, 0) + 1
    assert [term for term, count in seen.items() if count > 1] == []


def test_rows_cite_softpipe_or_link_a_page():
    for row in ROWS:
        assert "`softpipe" in row[2] or "](" in row[2], row


def test_the_row_parser_can_fail():
    bad = "| Magyar | English | In softpipe | Definition |\n|---|---|---|---|\n| a | b | c |\n"
    with pytest.raises(AssertionError):
        rows(bad)
    assert terms("**Sík tükröződés** / sík") == ["sík tükröződés", "sík"]
    assert not resolves("softpipe.cg.no_such_function")
    assert not resolves("softpipe.no_such_module")


@pytest.mark.parametrize("name", NAMES)
def test_each_cited_softpipe_name_exists(name):
    assert resolves(name), name


@pytest.mark.parametrize("link", LINKS)
def test_each_linked_page_or_notebook_exists(link):
    assert not link.startswith(("/", "http")), link
    assert (DOCS / link).exists(), link
