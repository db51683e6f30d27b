"""Sphinx configuration of the flexarm documentation site.

Build (from the repository root, after ``pip install -e ".[docs]"``)::

    python -m sphinx -W --keep-going -b html docs docs/_build/html

The site documents the checkout it lives in: ``src/`` is put first on ``sys.path``
(and on ``PYTHONPATH``, for the kernels that execute the example notebooks), so an
installed flexarm elsewhere is never the one documented.
"""

from __future__ import annotations

import importlib
import inspect
import os
import pkgutil
import re
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
SRC = DOCS.parent / "src"
sys.path.insert(0, str(SRC))
os.environ["PYTHONPATH"] = os.pathsep.join(
    [str(SRC), *filter(None, [os.environ.get("PYTHONPATH")])]
)
# The example kernels show every matplotlib Figure a cell returns as a PNG (flexarm's
# plotting returns Figures that are not attached to pyplot, so the cells stay plain
# Python): an IPython profile of the build's own, under _build, turns on the inline
# backend at kernel start. The caller's own IPython profile is not used.
_IPYTHONDIR = DOCS / "_build" / "ipython"
(_IPYTHONDIR / "profile_default").mkdir(parents=True, exist_ok=True)
(_IPYTHONDIR / "profile_default" / "ipython_kernel_config.py").write_text(
    'c.IPKernelApp.matplotlib = "inline"\nc.InlineBackend.figure_formats = {"png"}\n',
    encoding="utf-8",
)
os.environ["IPYTHONDIR"] = str(_IPYTHONDIR)
os.environ.pop("MPLBACKEND", None)  # the kernel's own (inline), not the caller's

import flexarm  # noqa: E402

project = "flexarm"
author = "the flexarm developers"
copyright = "the flexarm developers"
release = version = flexarm.__version__

extensions = [
    "myst_nb",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
]

# ---------------------------------------------------------------- sources
# docs/investigations is linked from the guide pages; _build and the generated
# API stubs are outputs.
exclude_patterns = ["_build", "**/.ipynb_checkpoints", "README.md"]
root_doc = "index"
templates_path = ["_templates"]


def _importable(module: str, name: str | None = None) -> bool:
    """Whether ``module`` imports (and, given ``name``, has that attribute)."""
    try:
        mod = importlib.import_module(module)
    except ImportError:
        return False
    return name is None or hasattr(mod, name)


# Examples that need an API still being built on other branches (issue 12): left
# out of the build until it is importable; tests/test_docs_examples.py skips them
# with the same rule (docs/examples/_requires.py holds the rule once).
sys.path.insert(0, str(DOCS / "examples"))
from _requires import missing_requirements  # noqa: E402

for _page in sorted((DOCS / "examples").glob("*.md")):
    if missing_requirements(_page):
        exclude_patterns.append(f"examples/{_page.name}")

# ---------------------------------------------------------------- MyST / notebooks
myst_enable_extensions = ["dollarmath", "colon_fence"]
# Headings become link targets (``page.md#a-heading``), as GitHub renders them.
myst_heading_anchors = 4
nb_execution_mode = "cache"
nb_execution_cache_path = str(DOCS / "_build" / ".jupyter_cache")
nb_execution_timeout = 900  # a fresh clone compiles the numba kernels in its first run
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_merge_streams = True
nb_kernel_rgx_aliases = {".*": "python3"}

# ---------------------------------------------------------------- API reference
autosummary_generate = True
autosummary_ignore_module_all = False
autodoc_default_options = {"member-order": "bysource"}
# The numpydoc sections give every type with its units and shape; the annotations
# (ArrayLike, FloatArray expanded by Python into long unions) would only repeat them.
autodoc_typehints = "none"
autodoc_class_signature = "mixed"
numpydoc_show_class_members = False  # autodoc lists the members itself
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# The packages of the reference (docs/architecture.md's stages; cli is the command
# line, documented in the guide; flexarm.validation and flexarm.models are
# deprecated forwarding shims). A stage merged later (identify) joins when it imports.
API_PACKAGES = [
    "flexarm.description",
    "flexarm.io",
    "flexarm.modal",
    "flexarm.fe",
    "flexarm.dynamics",
    "flexarm.analysis",
    "flexarm.simulation",
    "flexarm.control",
    "flexarm.sweep",
    "flexarm.identify",
    "flexarm.study",
    "flexarm.plotting",
    "flexarm.exceptions",
]


def _public_modules() -> list[str]:
    """The documented modules: API_PACKAGES and their public submodules."""
    names = ["flexarm"]
    for pkg in API_PACKAGES:
        if not _importable(pkg):
            continue
        names.append(pkg)
        module = importlib.import_module(pkg)
        for info in pkgutil.walk_packages(getattr(module, "__path__", []), pkg + "."):
            if not any(part.startswith("_") for part in info.name.split(".")):
                names.append(info.name)
    return names


def _kind(obj: object) -> str:
    if inspect.isclass(obj):
        return "exception" if issubclass(obj, BaseException) else "class"
    if inspect.isfunction(obj) or inspect.isbuiltin(obj):
        return "function"
    return "data"


def _public_names(module: object) -> list[str]:
    """``__all__``, or the functions and classes the module defines."""
    names = getattr(module, "__all__", None)
    if names is not None:
        return [n for n in names if not inspect.ismodule(getattr(module, n))]
    return [
        name
        for name, obj in vars(module).items()
        if not name.startswith("_")
        and (inspect.isclass(obj) or inspect.isfunction(obj))
        and obj.__module__ == module.__name__
    ]


def _defines(module: object, name: str) -> bool:
    """Whether the module's source assigns ``name`` at top level (data)."""
    try:
        source = inspect.getsource(module)  # type: ignore[arg-type]
    except (OSError, TypeError):
        return False
    return re.search(rf"^{re.escape(name)}\s*(:[^=\n]*)?=", source, re.M) is not None


def _relative(target: str, modname: str) -> str:
    """``target`` relative to ``modname`` when inside it (autosummary resolves names
    in the current module first and asks for them so)."""
    prefix = modname + "."
    return target[len(prefix) :] if target.startswith(prefix) else target


def api_layout() -> dict[str, dict[str, list]]:
    """Where each public object is documented: once, at its home module.

    The home of a function or class is the module that defines it when that module
    is documented, of a constant the documented module whose source assigns it;
    otherwise (a private defining module) the deepest documented module exporting
    it. Every other module exporting the object links to the home.
    """
    modules = _public_modules()
    mods = {name: importlib.import_module(name) for name in modules}
    public = {name: _public_names(mod) for name, mod in mods.items()}
    home: dict[int, str] = {}
    listers: dict[int, list[str]] = {}
    objects: dict[int, tuple[str, object]] = {}
    for modname in modules:
        for name in public[modname]:
            obj = getattr(mods[modname], name)
            key = id(obj)
            objects.setdefault(key, (name, obj))
            listers.setdefault(key, []).append(modname)
    for key, (name, obj) in objects.items():
        owner = getattr(obj, "__module__", None) if _kind(obj) != "data" else None
        if owner is None:
            owner = next((m for m in modules if _defines(mods[m], name)), None)
        if owner not in mods or getattr(mods[owner], name, None) is not obj:
            owner = max(listers[key], key=lambda m: m.count("."))
        home[key] = owner
    layout: dict[str, dict[str, list]] = {
        m: {"documented": [], "exported": [], "modules": []} for m in modules
    }
    for key, (name, obj) in objects.items():
        layout[home[key]]["documented"].append((name, _kind(obj)))
    for modname in modules:
        for name in public[modname]:
            key = id(getattr(mods[modname], name))
            if home[key] != modname:
                real = objects[key][0]
                target = _relative(f"{home[key]}.{real}", modname)
                layout[modname]["exported"].append(target)
        depth = modname.count(".") + 1
        layout[modname]["modules"] = [
            _relative(m, modname)
            for m in modules
            if m.startswith(modname + ".") and m.count(".") == depth
        ]
        layout[modname]["documented"].sort()
        layout[modname]["exported"].sort(key=lambda s: s.rsplit(".", 1)[1])
    return layout


autosummary_context = {"api": api_layout()}


def _data_docstring(app, what, name, obj, options, lines) -> None:
    """A constant's ``#:`` comment, never its type's docstring.

    autodoc documents a constant from the module it is documented in; one defined
    in a private module and exported by a public one has its ``#:`` comment there, and
    without it autodoc would show the docstring of ``float`` or ``int``.
    """
    if what not in ("data", "attribute") or inspect.getdoc(type(obj)) is None:
        return
    if [ln.strip() for ln in lines if ln.strip()] != [
        ln.strip() for ln in inspect.getdoc(type(obj)).splitlines() if ln.strip()
    ]:
        return
    from sphinx.errors import PycodeError
    from sphinx.pycode import ModuleAnalyzer

    short = name.rsplit(".", 1)[-1]
    lines[:] = []
    for modname, module in sorted(sys.modules.items()):
        if not modname.startswith("flexarm") or getattr(module, short, None) is not obj:
            continue
        try:
            docs = ModuleAnalyzer.for_module(modname).find_attr_docs()
        except PycodeError:  # a module without source: the next one
            continue
        if ("", short) in docs:
            lines[:] = list(docs[("", short)])
            return


def setup(app) -> None:
    app.connect("autodoc-process-docstring", _data_docstring)


# ---------------------------------------------------------------- HTML
html_theme = "pydata_sphinx_theme"
html_title = f"flexarm {release}"
html_static_path: list[str] = []
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
}
html_sidebars = {"**": ["sidebar-nav-bs"]}
html_show_sourcelink = False
