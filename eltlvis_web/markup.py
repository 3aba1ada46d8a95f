"""Text that came from a file or a user, shown in the panel as text and never as markup.

viser renders a markdown widget as GitHub markdown with raw HTML left unsanitised (its client
says so: "content must come from a trusted server"), and an HTML widget as HTML. So a map
YAML's ``image: <img src=…>`` made the page fetch a URL, and a markdown ``![](x)``, a link or a
``<script>`` would have done as much. Every value the panel shows that a file or a user gave (a
file name, a node id, a label, a formula, an error that quotes them) passes through
:func:`as_text` on its way into markdown or HTML (docs/security.md).

:func:`as_text` writes every ASCII character but letters, digits and the space (all the
characters markup is made of) as a numeric character reference (``&#60;`` for ``<``), and a
character that cannot be shown (a lone surrogate, an ASCII control but tab, line and page
breaks) as the replacement character's, ``&#65533;``, as HTML and CommonMark show a NUL. HTML reads such a reference as the character; markdown
too, and never as markup ("entity and numeric character references are treated as literal
text", CommonMark 0.31, section 2.5): no tag, link, image, emphasis, list or autolink
(``www&#46;x`` is no link) can be made of it, in either kind of widget. Other characters
(``→``, ``é``) are never markup and stay as they are.

>>> as_text("<img src=x>")
'&#60;img src&#61;x&#62;'
>>> as_text("lab 2")
'lab 2'
>>> code("a & b")
'<code>a &#38; b</code>'
"""

from __future__ import annotations


def as_text(value: object) -> str:
    """``str(value)`` shown as itself in a markdown or an HTML widget: every ASCII character but
    letters, digits and the space as a numeric character reference, one that cannot be shown
    as ``&#65533;``."""
    return "".join(_CHARACTERS.get(c, c) if c < "\x80" else UNSHOWN if "\ud800" <= c <= "\udfff" else c
                   for c in str(value))


UNSHOWN = "&#65533;"
"""The replacement character, for what cannot be shown."""
_CHARACTERS = {chr(n): UNSHOWN if chr(n) < " " and chr(n) not in "\t\n\f\r" or n == 127 else f"&#{n};"
               for n in range(128) if not (chr(n).isalnum() or chr(n) == " ")}


def code(value: object) -> str:
    """``value`` as text in code type (a formula, a location): ``<code>`` with :func:`as_text`
    inside. (A markdown code span would show the references as they are written.)"""
    return f"<code>{as_text(value)}</code>"
