"""The data's credit: derived from what the scenario read (a chart's kind and producer, a
GeoJSON file's own attribution), once each, in summary.json as ``attribution`` and under
every map; nothing for data of unknown origin, and no key for a scenario that read none."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from asvtraj.scenario.attribution import (
    KARTVERKET,
    NOAA,
    OPENSTREETMAP,
    chart_credit,
    geojson_credit,
    unique_credits,
)
from asvtraj.scenario.loader import load_scenario

from .conftest import PAPER, ROOT, SCENARIOS

DATA = Path(os.environ.get("ASVTRAJ_DATA", ROOT.parent / "shared" / "data"))


def test_each_kind_of_chart_gets_its_licence_s_credit() -> None:
    assert chart_credit("Kartverket") == KARTVERKET == "© Kartverket, CC BY 4.0"
    assert chart_credit("OpenStreetMap") == OPENSTREETMAP
    assert chart_credit("S-57", 550, "Produced by NOAA") == NOAA == "Chart data: NOAA"
    assert chart_credit("S-57", 562, "Produced by UKHO") == "Chart data: UKHO"
    assert chart_credit("S-57", None, "") is None and chart_credit("vector") is None


def test_a_geojson_file_s_own_attribution_wins_and_a_named_producer_is_known() -> None:
    assert geojson_credit({"type": "FeatureCollection", "attribution": "City of X"}) == \
        "City of X"
    assert geojson_credit({"properties": {"source": "Kartverket Sjøkart via seacharts"}}) == \
        KARTVERKET
    assert geojson_credit({"properties": {"source": "a survey of ours"}}) is None
    assert geojson_credit([1, 2]) is None
    assert unique_credits([NOAA, None, KARTVERKET, NOAA]) == (NOAA, KARTVERKET)


def test_chelsea_piers_credits_nyc_dcp_from_its_file() -> None:
    scenario = load_scenario(SCENARIOS / "chelsea_piers.yaml")
    [credit] = scenario.attribution
    assert credit.startswith("New York City Department of City Planning")
    assert load_scenario(PAPER).attribution == ()


def test_summary_json_lists_the_credit_only_where_data_was_read(tmp_path, cli) -> None:
    source = json.loads((SCENARIOS / "geo_marina.geojson").read_text())
    source["attribution"] = "Harbour office of nowhere, CC0"
    (tmp_path / "geo_marina.geojson").write_text(json.dumps(source))
    (tmp_path / "marina.yaml").write_text((SCENARIOS / "geo_marina.yaml").read_text())
    result = cli("plan", tmp_path / "marina.yaml", "--objective", "min_control", "--out",
                 tmp_path / "out", "--no-figures")
    assert result.exit_code == 0, result.output
    summary = json.loads((tmp_path / "out" / "geo_marina" / "min_control" /
                          "summary.json").read_text())
    assert summary["attribution"] == ["Harbour office of nowhere, CC0"]


@pytest.mark.skipif(not (DATA / "charts" / "US5BOSBE.000").exists(),
                    reason="the NOAA cell is absent")
def test_an_enc_cell_is_credited_to_its_producing_agency() -> None:
    from asvtraj.scenario.charts import chart_attribution
    from asvtraj.scenario.gdal_layers import layer_names
    cell = DATA / "charts" / "US5BOSBE.000"
    assert chart_attribution(cell, layer_names(cell)) == NOAA
