"""``asvtraj chart FILE``: what a nautical chart holds, so a user can choose an origin and an
area: its layers, feature counts, depth ranges and bounds in lat/lon, and a preview PNG."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from asvtraj.cli.shell import DebugOpt, app, guard

ChartArg = Annotated[Path, typer.Argument(help="Chart file: an S-57 cell (.000), a FileGDB "
                                          "folder, GeoPackage, Shapefile ... (any vector file "
                                          "GDAL reads), or package:DIST/PATH for a file "
                                          "inside an installed Python package.",
                                          show_default=False, metavar="FILE")]


@app.command()
def chart(ctx: typer.Context, file: ChartArg,
          preview: Annotated[Path | None, typer.Option(
              "--preview", help="Where to write the preview PNG (default: FILE's name + "
              ".png in the current folder).")] = None,
          debug: DebugOpt = False) -> None:
    """List a chart's layers (features, depth ranges, lat/lon bounds) and draw a preview."""
    with guard(ctx, debug):
        from asvtraj.output.chart_preview import chart_figure
        from asvtraj.output.style import save
        from asvtraj.scenario.charts import chart_layers, chart_path
        from asvtraj.scenario.paths import tidy

        file = chart_path(str(file), Path())  # relative to the current folder, if given so
        kind, layers = chart_layers(file)
        typer.echo(f"{file}: {kind} chart, {len(layers)} layers")
        boxes = []
        for layer in layers:
            if not layer.features:
                continue
            line = f"  {layer.name:<24} {layer.features:>6} {layer.geometry or '-':<18}"
            if layer.depth_range is not None:
                low, high = layer.depth_range
                line += f" {layer.depth_field} {low:g}..{high:g} m"
            typer.echo(line)
            if layer.bounds_lonlat is not None:
                boxes.append(layer.bounds_lonlat)
        if boxes:
            west, south = min(b[0] for b in boxes), min(b[1] for b in boxes)
            east, north = max(b[2] for b in boxes), max(b[3] for b in boxes)
            typer.echo(f"bounds: lat {south:.5f}..{north:.5f}, lon {west:.5f}..{east:.5f}; "
                       f"centre (for origin:) lat {(south + north) / 2:.5f}, "
                       f"lon {(west + east) / 2:.5f}")
        out = preview or Path(f"{file.name}.png")
        save(chart_figure(file, layers), out)
        typer.echo(f"wrote {tidy(out)}")
