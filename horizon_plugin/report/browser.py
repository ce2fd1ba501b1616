"""``report.html`` opened as a reader opens it: in headless Chromium, driven by its own command line.

Two runs of the same browser on the same window: ``--dump-dom`` after the page's inline script has
written into ``#page-check`` how many images loaded (naturalWidth > 0), the errors it met and where
the summary table and the first face are; and ``--screenshot`` of the top of the page. The
browser's own console output (``--enable-logging=stderr``) is kept too: the page logs nothing, so
any console line is a fault. No network is needed or used (the page allows nothing but itself).
"""

from __future__ import annotations

import json
import shutil
import subprocess
import tempfile
from dataclasses import asdict, dataclass, field
from html.parser import HTMLParser
from pathlib import Path
from typing import Any

from horizon_plugin.core.errors import HorizonError, UserInputError

__all__ = ["CHROMIUM_NAMES", "WINDOW_PX", "PageCheck", "check_page", "find_chromium"]

#: The executables tried, in order (Debian's package installs ``chromium``).
CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
#: The window the page is rendered in, pixels (the screenshot's size).
WINDOW_PX = (1280, 1300)


def find_chromium() -> str | None:
    """The Chromium executable on PATH, or ``None``.

    Returns
    -------
    str or None
        Its path.
    """
    return next((p for p in map(shutil.which, CHROMIUM_NAMES) if p), None)


@dataclass(frozen=True)
class PageCheck:
    """What the browser made of the page.

    ``images`` and ``images_loaded`` count the page's images and those with naturalWidth > 0;
    ``errors`` are what the page's script caught (failed loads, script errors, blocked requests,
    console errors), ``console`` the browser's console lines; the rectangles are
    ``[left, top, width, height]`` in CSS pixels (the screenshot's, at a device scale of 1).
    """

    chromium: str
    window_px: tuple[int, int]
    images: int
    images_loaded: int
    errors: list[str]
    console: list[str]
    summary_table_rect: list[int] | None
    first_face_rect: list[int] | None
    details: int
    screenshot: str
    extra: dict[str, str] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        """Every image loaded and nothing went wrong."""
        return self.images > 0 and self.images_loaded == self.images and not self.errors and not self.console

    def to_dict(self) -> dict[str, Any]:
        """The check as JSON-ready data (with ``ok``)."""
        return {**asdict(self), "ok": self.ok}


class _CheckParser(HTMLParser):
    """Finds ``#page-check``'s attributes in a dumped DOM."""

    def __init__(self) -> None:
        super().__init__()
        self.attrs: dict[str, str] | None = None

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        d = {k: v or "" for k, v in attrs}
        if d.get("id") == "page-check":
            self.attrs = d


def _run(
    chromium: str, profile: Path, url: str, args: list[str], timeout_s: float
) -> subprocess.CompletedProcess[str]:
    w, h = WINDOW_PX
    cmd = [
        chromium,
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--no-first-run",
        "--no-default-browser-check",
        "--hide-scrollbars",
        "--force-device-scale-factor=1",
        f"--user-data-dir={profile}",
        f"--window-size={w},{h}",
        "--enable-logging=stderr",
        "--v=0",
        *args,
        url,
    ]
    try:
        return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s, check=False)
    except subprocess.TimeoutExpired:
        raise HorizonError(f"{chromium} did not finish rendering {url} within {timeout_s:g} s") from None


def _console(stderr: str) -> list[str]:
    return [line.strip() for line in stderr.splitlines() if ":CONSOLE" in line]


def check_page(html: Path, screenshot: Path, timeout_s: float = 120.0) -> PageCheck:
    """Render a page in headless Chromium: its images, its errors, and a screenshot of its top.

    Parameters
    ----------
    html
        The page (a file).
    screenshot
        The PNG to write (the window, :data:`WINDOW_PX`).
    timeout_s
        Give up on a browser run after this long.

    Returns
    -------
    PageCheck
        What the page's script recorded and the browser printed.
    """
    chromium = find_chromium()
    if chromium is None:
        raise UserInputError(
            f"no Chromium on PATH (tried {', '.join(CHROMIUM_NAMES)}); install Debian's chromium"
        )
    url = html.resolve().as_uri()
    version = subprocess.run(
        [chromium, "--version"], capture_output=True, text=True, check=False
    ).stdout.strip()
    with tempfile.TemporaryDirectory(prefix="horizon-chromium-") as tmp:
        dom = _run(chromium, Path(tmp) / "a", url, ["--virtual-time-budget=10000", "--dump-dom"], timeout_s)
        parser = _CheckParser()
        parser.feed(dom.stdout)
        a = parser.attrs
        if a is None or a.get("data-checked") != "1":
            raise HorizonError(
                f"{html}: the page's check did not run in {chromium} (exit {dom.returncode}): "
                + (dom.stderr.strip().splitlines() or ["no output"])[-1]
            )
        shot = screenshot.with_name(f".{screenshot.stem}.partial.png")
        pic = _run(chromium, Path(tmp) / "b", url, [f"--screenshot={shot}"], timeout_s)
        if not shot.is_file():
            raise HorizonError(f"{chromium} wrote no screenshot (exit {pic.returncode})")
        shot.replace(screenshot)
    return PageCheck(
        chromium=version or chromium,
        window_px=WINDOW_PX,
        images=int(a.get("data-images", "0")),
        images_loaded=int(a.get("data-images-loaded", "0")),
        errors=[str(e) for e in json.loads(a.get("data-errors", "[]"))],
        console=_console(dom.stderr) + _console(pic.stderr),
        summary_table_rect=json.loads(a.get("data-summary-table", "null")),
        first_face_rect=json.loads(a.get("data-first-face", "null")),
        details=int(a.get("data-details", "0")),
        screenshot=str(screenshot),
    )
