"""The HTML page is self-contained: every src and href is a data: URI or an in-page anchor."""

from html.parser import HTMLParser

from gaitkit.render import html


class References(HTMLParser):
    def __init__(self):
        super().__init__()
        self.references, self.tags = [], []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        self.references += [value for name, value in attrs if name in ("src", "href", "srcset", "data", "action")]


def external_references(text):
    parser = References()
    parser.feed(text)
    external = [r for r in parser.references if not (r.startswith("data:") or r.startswith("#"))]
    if "link" in parser.tags or "script" in parser.tags or "iframe" in parser.tags:
        external.append("<link>/<script>/<iframe>")
    if "url(" in text:
        external.append("url(")
    return external


def test_page_escapes_and_embeds():
    text = html.page("a <b> & c", [html.paragraph("<script>"), html.image(b"\x89PNG fake", "alt \"x\""),
                                   html.table(["h"], [["<td>", 1]]), html.preformatted(["# & ."])])
    assert "<script>" not in text and "&lt;script&gt;" in text
    assert external_references(text) == []
    assert text.count("data:image/png;base64,") == 1


def test_the_checker_catches_external_references():
    assert external_references('<img src="figure.png">') == ["figure.png"]
    assert external_references('<link rel="stylesheet" href="https://x/y.css">')
