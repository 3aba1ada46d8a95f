"""``eltlvis_web.markup``: any text is shown as itself, never as markup (docs/security.md).

The oracle is an independent CommonMark implementation (markdown-it-py, raw HTML enabled as in
viser's client): the escaped text renders as one paragraph of text whose characters are the
text's, whatever it holds (tags, images, links, emphasis, headings, lists, NUL).
"""

from __future__ import annotations

import html

from hypothesis import given, settings
from hypothesis import strategies as st
from markdown_it import MarkdownIt

from conftest import examples
from eltlvis_web.markup import as_text, code

MARKDOWN = MarkdownIt("commonmark", {"html": True})
TEXT = st.text(st.one_of(st.sampled_from("<>&\"'`*_[]()!#|~\\/:.@-+=\n\r\t \x00"), st.characters()), max_size=40)
"""Texts heavy in the characters markup is made of, and any other character (lone surrogates too)."""


def shown(text: str) -> str:
    """What a reader sees of ``text``: a lone surrogate and an ASCII control character but tab,
    line and page breaks cannot be shown (U+FFFD, as HTML and CommonMark show a NUL)."""
    return "".join("\ufffd" if "\ud800" <= c <= "\udfff" or (c < " " and c not in "\t\n\f\r") or c == "\x7f"
                   else c for c in text)


@settings(max_examples=examples(500))
@given(TEXT)
def test_escaped_text_renders_in_markdown_as_one_paragraph_of_exactly_that_text(text: str) -> None:
    rendered = MARKDOWN.render(f"x{as_text(text)}x")
    assert rendered.startswith("<p>") and rendered.endswith("</p>\n")
    inner = rendered[len("<p>"):-len("</p>\n")]
    assert "<" not in inner  # no tag, link or image: markdown-it writes a text's "<" as &lt;
    assert html.unescape(inner) == shown(f"x{text}x")


@settings(max_examples=examples(500))
@given(TEXT)
def test_escaped_text_is_that_text_in_html_and_encodes_as_utf_8(text: str) -> None:
    escaped = as_text(text)
    assert "<" not in escaped and ">" not in escaped and "\"" not in escaped
    assert html.unescape(escaped) == shown(text)
    escaped.encode("utf-8")  # what viser's messages carry: no lone surrogate is left
    assert html.unescape(code(text)) == f"<code>{shown(text)}</code>"
