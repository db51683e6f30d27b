"""Which example pages need an API that is not importable here (yet).

An example page may name, in its front matter, the modules it needs::

    flexarm_requires: flexarm.identify, flexarm.cli._identify

``docs/conf.py`` leaves such a page out of the site and ``tests/test_docs_examples.py``
skips it, with the missing module as the reason, until every module imports (issue 12's
``flexarm identify`` and ``flexarm sweep`` are built on other branches).
"""

from __future__ import annotations

import importlib
import re
from pathlib import Path

_FRONT = re.compile(r"\A---\n(.*?)\n---\n", re.S)
_KEY = re.compile(r"^flexarm_requires:\s*(.+)$", re.M)


def required_modules(page: Path) -> list[str]:
    """The modules named by the page's ``flexarm_requires`` front-matter key."""
    front = _FRONT.match(page.read_text(encoding="utf-8"))
    found = _KEY.search(front.group(1)) if front else None
    if found is None:
        return []
    return [m.strip() for m in found.group(1).strip("[] ").split(",") if m.strip()]


def missing_requirements(page: Path) -> list[str]:
    """The required modules of ``page`` that do not import."""
    missing = []
    for name in required_modules(page):
        try:
            importlib.import_module(name)
        except ImportError:
            missing.append(name)
    return missing
