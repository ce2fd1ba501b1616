"""The study's pages as plain blocks (headings, paragraphs, bullets, tables, images, links).

Each block is rendered to markdown here and to HTML by :mod:`horizon_plugin.report.html` from the
same objects.

The text of a block is plain: no markup but a bullet's bold ``lead``. Much of it comes from files
(a scenario's name and description, a failure's message, an aircraft's name), so the markdown
escapes it (:func:`md_text`): what would make a tag, a link, an emphasis, a code span or a new
block is written as the character itself; plain prose is left as it is. Paths (an image's ``src``,
a link's ``page``) are relative to the study folder; a page in a subfolder (``scenarios/x.md``)
gets them relative to itself in its markdown, percent-encoded where not a plain file name.
"""

from __future__ import annotations

import posixpath
import re
from dataclasses import dataclass, field
from urllib.parse import quote

__all__ = [
    "Block",
    "Bullet",
    "Bullets",
    "Heading",
    "Image",
    "Link",
    "Links",
    "Page",
    "Paragraph",
    "Quote",
    "Table",
    "blocks_markdown",
    "md_text",
]

#: What markdown would read as markup in running text: a backslash, a code span, an emphasis (an
#: underscore only at a word's edge), a link's brackets, a strikethrough, the start of a tag or of
#: a character reference.
_MARKUP = re.compile(r"[\\`*\[\]~]|(?<![^\W_])_|_(?![^\W_])|<(?=[A-Za-z/!?])|&(?=[A-Za-z#])")
_ESCAPED = {"<": "&lt;", "&": "&amp;"}
#: What starts a block at the start of a line: a heading, a quote, a list item, a table row, a rule.
_BLOCK_START = re.compile(r"^(\s*)([#>+=|-]|\d+(?=[.)]))")
_NEWLINES = re.compile(r"[\r\n\x0b\x0c\x1c-\x1e\x85\u2028\u2029]+")


def md_text(text: str, line_start: bool = False) -> str:
    """Plain text as markdown that shows it as it is (one line: newlines become spaces).

    Parameters
    ----------
    text
        The text, perhaps from a file.
    line_start
        The text begins a line (a paragraph's, a bullet's): a heading's ``#``, a quote's ``>`` or a
        list's marker there is escaped too.

    Returns
    -------
    str
        The markdown (the same characters for plain prose).
    """
    s = _MARKUP.sub(lambda m: _ESCAPED.get(m[0], "\\" + m[0]), _NEWLINES.sub(" ", text))
    if line_start:
        s = _BLOCK_START.sub(lambda m: m[1] + (m[2] + "\\" if m[2][0].isdigit() else "\\" + m[2]), s)
    return s


def _rel(target: str, page: str) -> str:
    """``target`` (relative to the study folder) as seen from ``page``'s folder, as a link's target."""
    return quote(posixpath.relpath(target, posixpath.dirname(page) or "."), safe="/~+")


@dataclass(frozen=True)
class Heading:
    """A heading: ``level`` 2 is a page's section (the page's own title is level 1)."""

    text: str
    level: int = 2
    anchor: str = ""

    def markdown(self, page: str = "") -> str:
        """The heading as markdown (``page`` is unused: a heading has no path)."""
        return "#" * self.level + " " + md_text(self.text)


@dataclass(frozen=True)
class Paragraph:
    """One paragraph of plain text."""

    text: str

    def markdown(self, page: str = "") -> str:
        """The paragraph, escaped (:func:`md_text`)."""
        return md_text(self.text, line_start=True)


@dataclass(frozen=True)
class Quote:
    """A quoted paragraph (a scenario's own description)."""

    text: str

    def markdown(self, page: str = "") -> str:
        """The paragraph behind ``>``."""
        return "> " + md_text(self.text)


@dataclass(frozen=True)
class Bullet:
    """One bullet: a bold ``lead`` (may be empty) and the text that follows it."""

    text: str
    lead: str = ""

    def markdown(self) -> str:
        """``- **lead**text``."""
        if self.lead:
            return f"- **{md_text(self.lead)}**{md_text(self.text)}"
        return f"- {md_text(self.text, line_start=True)}"


@dataclass(frozen=True)
class Bullets:
    """A bulleted list."""

    items: tuple[Bullet, ...]

    def markdown(self, page: str = "") -> str:
        """One line per bullet."""
        return "\n".join(b.markdown() for b in self.items)


@dataclass(frozen=True)
class Table:
    """A table of text cells: its header and its rows (each as long as the header)."""

    head: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]

    def __post_init__(self) -> None:
        bad = [r for r in self.rows if len(r) != len(self.head)]
        if bad:
            raise ValueError(f"a row of {len(bad[0])} cells under a header of {len(self.head)}: {bad[0]}")

    def markdown(self, page: str = "") -> str:
        """The table as a GitHub markdown table (``|`` in a cell escaped)."""

        def line(cells: tuple[str, ...]) -> str:
            return "| " + " | ".join(md_text(c).replace("|", "\\|") for c in cells) + " |"

        return "\n".join([line(self.head), "|" + "---|" * len(self.head), *(line(r) for r in self.rows)])


@dataclass(frozen=True)
class Image:
    """A figure: ``src`` is its file, relative to the study folder; ``caption`` a line under it."""

    src: str
    alt: str
    caption: str = ""

    def markdown(self, page: str = "") -> str:
        """``![alt](src)`` relative to ``page``, the caption on the next line."""
        md = f"![{md_text(self.alt)}]({_rel(self.src, page)})"
        return md + ("\n\n" + md_text(self.caption, line_start=True) if self.caption else "")


@dataclass(frozen=True)
class Link:
    """A link to another page of the study (``page``: its markdown file), with a note after it."""

    text: str
    page: str
    note: str = ""


@dataclass(frozen=True)
class Links:
    """A list of links to the other pages."""

    items: tuple[Link, ...]

    def markdown(self, page: str = "") -> str:
        """One bullet per link."""
        return "\n".join(
            f"- [{md_text(k.text)}]({_rel(k.page, page)})" + (f": {md_text(k.note)}" if k.note else "")
            for k in self.items
        )


Block = Heading | Paragraph | Quote | Bullets | Table | Image | Links


def blocks_markdown(blocks: list[Block], page: str = "") -> str:
    """Blocks as markdown, a blank line between two.

    Parameters
    ----------
    blocks
        The blocks.
    page
        The page's path in the study folder (for the relative paths of images and links).

    Returns
    -------
    str
        The markdown, without a final newline.
    """
    return "\n\n".join(b.markdown(page) for b in blocks)


@dataclass(frozen=True)
class Page:
    """One page of the study: its file (``path``, relative to the study folder), title and blocks."""

    path: str
    title: str
    blocks: list[Block] = field(default_factory=list)

    @property
    def anchor(self) -> str:
        """The page's id in the one-page HTML (its path without ``.md``, ``/`` as ``-``)."""
        return self.path.removesuffix(".md").replace("/", "-")

    def markdown(self) -> str:
        """The page as a markdown document (its title a level-1 heading), ending in a newline."""
        return f"# {md_text(self.title)}\n\n" + blocks_markdown(self.blocks, self.path) + "\n"
