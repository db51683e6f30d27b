"""Optional dependencies, imported lazily with a message naming the extra."""

from __future__ import annotations

import importlib
from types import ModuleType

from flexarm.exceptions import MissingExtraError

__all__ = ["optional_import"]


def optional_import(module: str, extra: str) -> ModuleType:
    """Import ``module``, or say which flexarm extra installs it.

    Parameters
    ----------
    module : str
        Module to import, e.g. ``"control"`` (python-control).
    extra : str
        The flexarm extra that provides it, e.g. ``"control"``.

    Returns
    -------
    module
        The imported module.

    Raises
    ------
    MissingExtraError
        ``module`` is not installed (a ModuleNotFoundError); the message reads
        ``... pip install "flexarm[EXTRA]"``. The CLI prints it as one line, exit 2.

    Examples
    --------
    >>> optional_import("math", "none").sqrt(4.0)
    2.0
    """
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as err:
        missing = err.name
        if missing is not None and missing not in (module, module.split(".")[0]):
            raise  # the module is there but one of its own imports is missing
        raise MissingExtraError(
            f"`{module}` is needed here but not installed; install it with "
            f'pip install "flexarm[{extra}]"',
            name=module,
        ) from err
