"""The ``asvtraj`` command line: a thin Typer shell over :mod:`asvtraj.api`.

Each command parses its options, calls the library, and maps our exceptions to exit statuses
(:mod:`asvtraj.cli.shell`). The modules below each register their commands on :data:`app`.
"""

from asvtraj.cli import chart, compare, inspect, plan  # noqa: F401 - each registers its commands
from asvtraj.cli.shell import app

__all__ = ["app"]
