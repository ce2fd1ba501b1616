"""The study as one self-contained HTML page (``report.html``), rendered with Jinja2.

It renders the same :class:`~horizon_plugin.core.doc.Page` blocks as the markdown pages.

The page needs nothing but itself: every figure, face and the animation is embedded as a
``data:`` URI, its style and its one small inline script are in it, and its Content-Security-Policy
allows images from ``data:`` only, that style and that script (by their SHA-256) and nothing else,
so no browser fetches anything for it. The answer is on top, the summary table beside a face, the
detail pages and each scenario fold open (``<details>``); printing opens them all (print CSS and
``beforeprint``). The script records in ``#page-check`` how many images loaded (naturalWidth > 0),
any error the page met, and where the summary table and the first face are
(``getBoundingClientRect``), for :mod:`horizon_plugin.report.browser` to read.
"""

from __future__ import annotations

import base64
import functools
import hashlib
import struct
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from horizon_plugin.core.doc import Block, Heading, Image, Page, Table

__all__ = ["SCRIPT", "STYLE", "EmbeddedImage", "embedded_image", "render_html"]

#: The page's style (screen and print).
STYLE = """
:root { --ink: #1d2733; --rule: #c9d1db; --band: #eef2f6; }
body { font: 15px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif;
  color: var(--ink); margin: 0 auto; max-width: 1320px; padding: 12px 24px 40px; }
h1 { font-size: 1.45em; margin: 0.2em 0 0.3em; }
h2 { font-size: 1.2em; margin: 1.1em 0 0.4em; border-bottom: 1px solid var(--rule); }
h3 { font-size: 1.05em; margin: 0.9em 0 0.3em; }
h4 { font-size: 1em; margin: 0.8em 0 0.3em; }
header p { margin: 0.2em 0; color: #44505e; }
ul { padding-left: 1.3em; margin: 0.3em 0; }
li { margin: 0.15em 0; }
.table { overflow-x: auto; }
table { border-collapse: collapse; font-size: 0.86em; margin: 0.4em 0; }
th, td { border: 1px solid var(--rule); padding: 2px 6px; text-align: left; vertical-align: top; }
thead th { background: var(--band); }
tbody tr:nth-child(even) td { background: #f8fafc; }
figure { margin: 0.5em 0; display: inline-block; vertical-align: top; max-width: 100%; }
figure img { max-width: 100%; height: auto; display: block; }
figcaption { font-size: 0.85em; color: #44505e; max-width: 640px; }
.glance { display: flex; gap: 18px; align-items: flex-start; flex-wrap: wrap; }
.glance .table { flex: 1 1 600px; }
.glance table { font-size: 0.8em; }
.glance td { white-space: nowrap; }
.glance td:last-child { white-space: normal; min-width: 9em; }
.glance figure { flex: 0 0 auto; margin: 0.4em 0; }
.glance figure img { width: 360px; }
.faces figure { max-width: 49%; margin-right: 0.5%; }
details.page { border: 1px solid var(--rule); border-radius: 4px; margin: 0.5em 0; padding: 0 10px; }
details.page > summary { cursor: pointer; }
details.page > summary h2, details.page > summary h3 { display: inline; border: 0; }
blockquote { margin: 0.4em 0; padding-left: 10px; border-left: 3px solid var(--rule); color: #44505e; }
footer { margin-top: 2em; font-size: 0.8em; color: #6a7685; }
@media print {
  body { max-width: none; padding: 0; font-size: 10pt; }
  .faces figure { max-width: 49%; margin-right: 0.5%; }
details.page { border: 0; padding: 0; }
  details::details-content { content-visibility: visible; display: contents; }
  details > summary { list-style: none; }
  details > summary::-webkit-details-marker { display: none; }
  figure, table, tr { break-inside: avoid; }
  h2, h3, h4 { break-after: avoid; }
  .glance figure img { width: 320px; }
  a { color: inherit; text-decoration: none; }
}
"""

#: The page's one script, inline: it checks the page (``#page-check``), opens a folded section a
#: link leads to, and opens them all for printing. It fetches nothing.
SCRIPT = """
(function () {
  var errors = [];
  window.addEventListener("error", function (e) {
    var t = e.target;
    errors.push(t && t.tagName ? "failed to load " + t.tagName.toLowerCase() : String(e.message));
  }, true);
  window.addEventListener("unhandledrejection", function (e) { errors.push("unhandled: " + e.reason); });
  document.addEventListener("securitypolicyviolation", function (e) {
    errors.push("blocked by the page's policy: " + e.violatedDirective + " " + e.blockedURI);
  });
  var consoleError = console.error;
  console.error = function () {
    errors.push(Array.prototype.join.call(arguments, " "));
    return consoleError.apply(console, arguments);
  };
  function openAll() { document.querySelectorAll("details").forEach(function (d) { d.open = true; }); }
  function openTarget() {
    var el = location.hash ? document.getElementById(location.hash.slice(1)) : null;
    for (; el; el = el.parentElement) { if (el.tagName === "DETAILS") { el.open = true; } }
  }
  window.addEventListener("beforeprint", openAll);
  window.addEventListener("hashchange", openTarget);
  function box(id) {
    var el = document.getElementById(id);
    if (!el) { return null; }
    var r = el.getBoundingClientRect();
    return [Math.round(r.left), Math.round(r.top), Math.round(r.width), Math.round(r.height)];
  }
  window.addEventListener("load", function () {
    openTarget();
    var images = document.images, loaded = 0;
    for (var i = 0; i < images.length; i++) {
      if (images[i].complete && images[i].naturalWidth > 0) { loaded++; }
    }
    var c = document.getElementById("page-check");
    c.setAttribute("data-images", String(images.length));
    c.setAttribute("data-images-loaded", String(loaded));
    c.setAttribute("data-errors", JSON.stringify(errors));
    c.setAttribute("data-summary-table", JSON.stringify(box("summary-table")));
    c.setAttribute("data-first-face", JSON.stringify(box("first-face")));
    c.setAttribute("data-details", String(document.querySelectorAll("details").length));
    c.setAttribute("data-checked", "1");
  });
})();
"""

_MIME = {".png": "image/png", ".gif": "image/gif"}


@dataclass(frozen=True)
class EmbeddedImage:
    """An image file as the page holds it: its ``data:`` URI and its size in pixels."""

    uri: str
    width: int
    height: int


def _size(data: bytes, suffix: str) -> tuple[int, int]:
    """Width and height from a PNG's IHDR or a GIF's logical screen."""
    if suffix == ".png" and data[:8] == b"\x89PNG\r\n\x1a\n":
        w, h = struct.unpack(">II", data[16:24])
        return int(w), int(h)
    if suffix == ".gif" and data[:3] == b"GIF":
        w, h = struct.unpack("<HH", data[6:10])
        return int(w), int(h)
    raise ValueError(f"not a {suffix} image")


def embedded_image(path: Path) -> EmbeddedImage:
    """A PNG or GIF file as a ``data:`` URI with its size.

    Parameters
    ----------
    path
        The image file.

    Returns
    -------
    EmbeddedImage
        Its URI (base64) and size.
    """
    suffix = path.suffix.lower()
    data = path.read_bytes()
    w, h = _size(data, suffix)
    return EmbeddedImage(f"data:{_MIME[suffix]};base64,{base64.b64encode(data).decode('ascii')}", w, h)


def _csp_hash(text: str) -> str:
    return "sha256-" + base64.b64encode(hashlib.sha256(text.encode()).digest()).decode("ascii")


@functools.cache
def _template() -> Any:
    from jinja2 import Environment, StrictUndefined

    env = Environment(
        autoescape=True, undefined=StrictUndefined, trim_blocks=False, keep_trailing_newline=True
    )
    text = (resources.files("horizon_plugin") / "templates" / "report.html.j2").read_text(encoding="utf-8")
    return env.from_string(text)


def _sections(blocks: list[Block]) -> tuple[list[Block], list[dict[str, Any]]]:
    """The first page's blocks before its first heading, and a section per heading."""
    intro: list[Block] = []
    sections: list[dict[str, Any]] = []
    for b in blocks:
        if isinstance(b, Heading):
            sections.append({"heading": b, "blocks": []})
        elif sections:
            sections[-1]["blocks"].append(b)
        else:
            intro.append(b)
    for s in sections:
        table = next((b for b in s["blocks"] if isinstance(b, Table)), None)
        s["table"] = table
        s["rest"] = [b for b in s["blocks"] if b is not table]
    return intro, sections


def render_html(pages: list[Page], folder: Path, glance: Image | None = None, footer: str = "") -> str:
    """The study's pages as one HTML document.

    Parameters
    ----------
    pages
        The first page, then the detail pages; pages under ``scenarios/`` fold under "Scenario by
        scenario".
    folder
        The study folder (the images' ``src`` are relative to it).
    glance
        The face shown beside the summary table (or ``None``).
    footer
        A line at the bottom (what made the page).

    Returns
    -------
    str
        The page.
    """
    first, rest = pages[0], pages[1:]
    intro, sections = _sections(first.blocks)
    anchors = {p.path: p.anchor for p in pages}
    cache: dict[str, EmbeddedImage] = {}

    def image(src: str) -> EmbeddedImage:
        if src not in cache:
            cache[src] = embedded_image(folder / src)
        return cache[src]

    return str(
        _template().render(
            first=first,
            intro=intro,
            sections=sections,
            details=[p for p in rest if not p.path.startswith("scenarios/")],
            scenarios=[p for p in rest if p.path.startswith("scenarios/")],
            glance=glance,
            footer=footer,
            style=STYLE,
            script=SCRIPT,
            style_hash=_csp_hash(STYLE),
            script_hash=_csp_hash(SCRIPT),
            kind=lambda b: type(b).__name__,
            anchor=lambda page: anchors.get(page, page.removesuffix(".md").replace("/", "-")),
            image=image,
        )
    )
