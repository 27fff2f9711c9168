"""``python -m asvtraj`` runs the command line."""

from asvtraj.cli import app

app(prog_name="asvtraj")
