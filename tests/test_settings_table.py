"""The settings table (fortran/tables/settings.toml) is the one source of every
setting: the core's defaults and range and choice checks are generated from
it, and a new setting is one line of it. (The documentation's settings page
is generated from it too: tests/test_docs.py.)"""

import json
import math
import re
import subprocess
import sys

import pytest
import sphchannel
from conftest import ROOT
from sphchannel.settings import settings_schema

GENERATOR = ROOT / "fortran" / "tables" / "generate_tables.py"

SCHEMA = settings_schema()


def test_the_core_reports_every_default_of_the_table():
    # A body force, so that something drives the flow; every other setting
    # stays at its default.
    case = sphchannel.load_case(None, body_force=1e-4)
    assert [e["name"] for e in SCHEMA] == list(case.settings)
    for entry in SCHEMA:
        if entry["name"] != "body_force":
            assert case.settings[entry["name"]] == entry["default"], entry["name"]


def outside(entry):
    """Values just outside an entry's range (and non-finite ones)."""
    low_text, high_text = entry["range"][1:-1].split(",")
    low, high = float(low_text), float(high_text)
    closed_low, closed_high = entry["range"][0] == "[", entry["range"][-1] == "]"
    step = 1 if entry["type"] == "integer" else 1e-3 * max(1.0, abs(low), abs(high))
    values = []
    if math.isfinite(low):
        values.append(low - step if closed_low else low)
    if math.isfinite(high):
        values.append(high + step if closed_high else high)
    if entry["type"] != "integer":
        values += [math.inf, -math.inf, math.nan]
    if entry["type"] == "integer":
        values = [int(v) for v in values]
    return values


RANGED = [e for e in SCHEMA if "range" in e]


@pytest.mark.parametrize("entry", RANGED, ids=[e["name"] for e in RANGED])
def test_values_outside_the_range_are_refused_naming_setting_and_value(entry):
    name = entry["name"]
    for value in outside(entry):
        given = [value] if entry["type"] == "reals" else value
        with pytest.raises(sphchannel.CaseError) as caught:
            sphchannel.load_case("cases/poiseuille_re0.1.nml", **{name: given})
        assert (caught.value.kind, caught.value.setting) == ("value", name)
        message = str(caught.value)
        match = re.match(rf"setting {name} = (\S+) is not accepted: expected (.*)$", message)
        assert match, message
        assert match.group(2) == entry["accepted"]
        shown = match.group(1)
        if math.isnan(value):
            assert shown == "NaN", message
        elif math.isinf(value):
            assert shown == ("inf" if value > 0 else "-inf"), message
        else:
            assert float(shown) == pytest.approx(value, rel=1e-4, abs=1e-12), message


CHOICES = [e for e in SCHEMA if "choices" in e]


@pytest.mark.parametrize("entry", CHOICES, ids=[e["name"] for e in CHOICES])
def test_every_choice_is_accepted_and_others_are_refused(entry):
    # A list of texts (one a body) is tried on a case with one body; its
    # choices that need sizes of their own are tried in test_shapes.py.
    name = entry["name"]
    listed = entry["type"] == "texts"
    path = "cases/cylinder_channel.nml" if listed else "cases/poiseuille_re0.1.nml"
    for choice in entry["choices"][:1] if listed else entry["choices"]:
        size = {} if listed else {"nx": 20, "ny": 40}
        case = sphchannel.load_case(path, **size, **{name: choice})
        assert case.settings[name] == ([choice] if listed else choice)
    with pytest.raises(sphchannel.CaseError) as caught:
        sphchannel.load_case(path, **{name: "bogus"})
    assert (caught.value.kind, caught.value.setting) == ("value", name)
    assert str(caught.value).startswith(f"setting {name} = bogus is not accepted")
    for choice in entry["choices"]:
        assert f"'{choice}'" in str(caught.value)


def test_a_new_setting_is_one_line_of_the_table(tmp_path):
    # The table's header says so: the generator makes of the line the
    # setting's member and default, its reading, its range check, its JSON
    # and its listing; nothing else is edited.
    table = (ROOT / "fortran" / "tables" / "settings.toml").read_text()
    assert "Adding a setting: one line here" in table
    line = ('drag_coefficient = { type = "real", default = 0.25, range = "[0, 2]", '
            'unit = "", meaning = "a new setting" }\n')
    grown = table.replace("[output]\n", line + "\n[output]\n", 1)
    (tmp_path / "settings.toml").write_text(grown)
    done = subprocess.run([sys.executable, str(GENERATOR), "settings", str(tmp_path / "settings.toml"),
                           str(tmp_path / "out.f90"), str(tmp_path / "out.json")],
                          capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    fortran = (tmp_path / "out.f90").read_text()
    for code in ("real(dp) :: drag_coefficient", "s%drag_coefficient = 0.25_dp",
                 "call read_real(items, s%drag_coefficient, ok)",
                 "s%drag_coefficient >= 0.0_dp .and. s%drag_coefficient <= 2.0_dp",
                 "call refuse('drag_coefficient'", "call j%add('drag_coefficient', s%drag_coefficient)"):
        assert code in fortran, code
    entries = json.loads((tmp_path / "out.json").read_text())
    added = [e for e in entries if e["name"] == "drag_coefficient"]
    assert added and added[0]["default"] == 0.25 and added[0]["range"] == "[0, 2]"
    assert len(entries) == len(SCHEMA) + 1
