"""The documentation site builds with the README's command, and nothing in it is broken.

The tests of the built site are slow (a full Sphinx build, the examples executed or
read from the cache): ``python -m pytest -m slow tests/test_docs_site.py``; the link
checker's own test is fast. The build command is taken from the README (the one line
starting ``python -m sphinx``), so the documented command is the one tested. Every
local ``href`` / ``src`` of every built page must name a file that exists, and the
landing page, an API page and the example pages must carry their figures; where
Chromium is installed, those pages are rendered headless and the screenshots must not
be blank (docs/checking-the-site.md).
"""

from __future__ import annotations

import html.parser
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

ROOT = Path(__file__).resolve().parents[1]
HTML = ROOT / "docs" / "_build" / "html"


def readme_build_command() -> list[str]:
    """The README's site build command, on its own line in a code block."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"^```[a-z]*\n(.*?)^```", text, re.M | re.S)
    lines = [
        line.strip()
        for block in blocks
        for line in block.splitlines()
        if line.strip().startswith("python -m sphinx")
    ]
    assert len(lines) == 1, f"README must show one sphinx build line; found {lines}"
    return shlex.split(lines[0])


class _Links(html.parser.HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.targets: list[str] = []
        self.images: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        for key, value in attrs:
            if key in ("href", "src") and value:
                self.targets.append(value)
                if tag == "img" and key == "src":
                    self.images.append(value)


def _parse(page: Path) -> _Links:
    parser = _Links()
    parser.feed(page.read_text(encoding="utf-8"))
    return parser


def _local(target: str) -> str | None:
    """The path part of a link to a local file; None for external or in-page links."""
    parts = urlsplit(target)
    if parts.scheme or parts.netloc or target.startswith(("#", "mailto:", "data:")):
        return None
    return unquote(parts.path) or None


def broken_links(root: Path) -> list[str]:
    """``page -> target`` for every local href/src under ``root`` naming no file."""
    broken = []
    for page in sorted(root.rglob("*.html")):
        if page.relative_to(root).parts[0] == "_static":
            continue  # the theme's assets (a Jinja macro file among them), not pages
        for target in _parse(page).targets:
            path = _local(target)
            if path is not None and not (page.parent / path).exists():
                broken.append(f"{page.relative_to(root)} -> {target}")
    return broken


def test_broken_link_check_finds_a_broken_link(tmp_path: Path) -> None:
    # The checker itself, on pages written here: one good link, one broken, the
    # external and in-page ones ignored.
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "b.html").write_text("<p>b</p>", encoding="utf-8")
    (tmp_path / "_static").mkdir()
    (tmp_path / "_static" / "macros.html").write_text('<a href="{{ x }}">', "utf-8")
    (tmp_path / "a.html").write_text(
        '<a href="sub/b.html#x">ok</a><a href="missing.html">bad</a>'
        '<a href="https://example.org/">ext</a><a href="#top">top</a>'
        '<img src="sub/none.png">',
        encoding="utf-8",
    )
    assert broken_links(tmp_path) == [
        "a.html -> missing.html",
        "a.html -> sub/none.png",
    ]


@pytest.fixture(scope="module")
def built_site() -> Path:
    command = readme_build_command()
    assert command[:3] == ["python", "-m", "sphinx"]
    assert "-W" in command
    assert command[-1] == "docs/_build/html"
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    done = subprocess.run(
        [sys.executable, *command[1:]],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=3000,
        check=False,
    )
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    assert "WARNING:" not in done.stderr, done.stderr[-3000:]  # Sphinx warnings
    return HTML


@pytest.mark.slow
def test_site_has_no_broken_internal_link(built_site: Path) -> None:
    assert broken_links(built_site) == []


def _figures(page: Path) -> list[str]:
    return [s for s in _parse(page).images if s.endswith(".png")]


@pytest.mark.slow
def test_pages_carry_their_figures(built_site: Path) -> None:
    assert any("shaping_cost" in s for s in _figures(built_site / "index.html"))
    examples = sorted((built_site / "examples").glob("[0-9]*.html"))
    assert len(examples) >= 4  # the pages whose API is importable here
    for page in examples:
        assert _figures(page), f"{page.name} shows no figure"
    api = built_site / "api" / "generated" / "flexarm.simulation.run.html"
    text = api.read_text(encoding="utf-8")
    assert 'id="flexarm.simulation.run.simulate"' in text
    assert "Parameters" in text
    assert "Returns" in text


def _chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.slow
@pytest.mark.skipif(
    _chromium() is None, reason="no chromium on PATH (apt-get install chromium)"
)
@pytest.mark.parametrize(
    "page",
    [
        "index.html",
        "api/generated/flexarm.simulation.run.html",
        "examples/04_shaped_move.html",
    ],
)
def test_pages_render_in_headless_chromium(
    built_site: Path, page: str, tmp_path: Path
) -> None:
    from matplotlib.image import imread

    shot = tmp_path / "page.png"
    subprocess.run(
        [
            str(_chromium()),
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            f"--screenshot={shot}",
            "--window-size=1280,1600",
            (built_site / page).as_uri(),
        ],
        capture_output=True,
        timeout=120,
        check=True,
    )
    image = imread(shot)
    assert image.shape[:2] == (1600, 1280)
    # A rendered page: text and figures, not a blank or an error page of one colour.
    rgb = image[..., :3].reshape(-1, 3)
    dark = (rgb.mean(axis=1) < 0.5).mean()
    colours = len({tuple(c) for c in (rgb[::97] * 255).astype(int)})
    assert dark > 0.005
    assert colours > 20
