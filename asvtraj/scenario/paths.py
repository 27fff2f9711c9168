"""Paths as a user reads them: the files a scenario names, written without ``.`` and ``..``
steps (``/tmp/x/my/../shared/a.yaml`` -> ``/tmp/x/shared/a.yaml``) in ``summary.json`` and in
messages, relative where they were given relative.
"""

from __future__ import annotations

import os
from pathlib import Path


def tidy(path: str | Path) -> Path:
    """``path`` with its ``..`` steps taken lexically (``os.path.normpath``), relative if it
    was relative; as given where that would name another file or folder (a ``..`` after a
    symbolic link goes up from the link's target, not from where the link is)."""
    given = Path(path)
    tidied = Path(os.path.normpath(given))
    if tidied == given:
        return given
    try:
        same = os.path.samefile(tidied, given) and os.path.samefile(tidied.parent, given.parent)
    except OSError:  # one of them does not exist: say it as given
        return given
    return tidied if same else given
