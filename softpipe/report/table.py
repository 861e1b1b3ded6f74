"""What a notebook gets back from :func:`softpipe.report.notebook.show_report`: one
technique's result, a plain dict (``rows`` and the rest, as the report's JSON has them)
that prints as its Markdown section and shows as an HTML table in a notebook."""

from __future__ import annotations

from html import escape

from .output import markdown_table, table_cells, table_notes


class TechniqueTable(dict):
    """One technique's result (the keys of :func:`~softpipe.report.runner.run_technique`'s
    dict); ``str()`` is its Markdown section (:func:`~softpipe.report.output.markdown_table`),
    and a notebook shows it as HTML: the title, the notes and the table."""

    def __str__(self) -> str:
        return markdown_table(self)

    def _repr_html_(self) -> str:
        header, rows = table_cells(self)
        head = "".join(f"<th>{escape(name)}</th>" for name in header)
        body = "".join("<tr>" + "".join(f"<td>{escape(cell)}</td>" for cell in cells) + "</tr>"
                       for cells in rows)
        notes = "".join(f"<p>{escape(note)}</p>" for note in table_notes(self))
        return (f"<h4>{escape(self['title'])} (<code>{escape(self['name'])}</code>, lecture "
                f"{escape(str(self['lecture']))})</h4>{notes}"
                f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")
