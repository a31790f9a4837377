"""A self-contained HTML page: inline style, images as ``data:`` URIs, no external reference of any kind."""

import base64
import html

__all__ = ["heading", "image", "page", "paragraph", "preformatted", "table"]

_STYLE = """
body { font-family: sans-serif; max-width: 70em; margin: 2em auto; color: #1a202c; }
table { border-collapse: collapse; font-size: 0.9em; }
th, td { border: 1px solid #cbd5e0; padding: 0.2em 0.5em; text-align: right; }
th { background: #edf2f7; }
td.text { text-align: left; }
img { max-width: 100%; }
pre { background: #f7fafc; padding: 0.5em; overflow-x: auto; }
.warning { color: #c53030; }
"""


def page(title, blocks):
    """The whole document: ``title`` and the given HTML ``blocks`` in order."""
    body = "\n".join(blocks)
    return (f"<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            f"<title>{html.escape(title)}</title>\n<style>{_STYLE}</style>\n</head>\n<body>\n"
            f"<h1>{html.escape(title)}</h1>\n{body}\n</body>\n</html>\n")


def heading(text, level=2):
    """A section heading."""
    return f"<h{level}>{html.escape(text)}</h{level}>"


def paragraph(text, css_class=None):
    """A paragraph of plain text."""
    attribute = f' class="{css_class}"' if css_class else ""
    return f"<p{attribute}>{html.escape(text)}</p>"


def link(href, text, before=""):
    """A paragraph: ``before`` and a link to ``href`` (a relative path or URL) reading ``text``."""
    return f'<p>{html.escape(before)}<a href="{html.escape(href, quote=True)}">{html.escape(text)}</a></p>'


def preformatted(lines):
    """Lines of monospaced text (a terminal gait diagram)."""
    return "<pre>" + html.escape("\n".join(lines)) + "</pre>"


def image(png, alt):
    """A PNG embedded as a ``data:`` URI."""
    encoded = base64.b64encode(png).decode("ascii")
    return f'<p><img src="data:image/png;base64,{encoded}" alt="{html.escape(alt)}"></p>'


def table(headers, rows):
    """A table; cells that are strings align left, numbers right."""
    head = "".join(f"<th>{html.escape(str(h))}</th>" for h in headers)
    body = []
    for row in rows:
        cells = []
        for cell in row:
            css = ' class="text"' if isinstance(cell, str) else ""
            cells.append(f"<td{css}>{html.escape(str(cell))}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return f"<table>\n<tr>{head}</tr>\n" + "\n".join(body) + "\n</table>"
