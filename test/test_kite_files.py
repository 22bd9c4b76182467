"""Kite definitions: YAML and the thesis' text format agree; bad files fail naming file and field."""
import dataclasses
from pathlib import Path

import pytest
import yaml

from kite_sim_ros.io.kite_files import load_kite, read_kite_yaml, read_thesis_text
from kite_sim_ros.io.schema import ConfigError
from kite_sim_ros.model.geometry import aspect_ratio
from kite_sim_ros.paths import config_dir

KITES = config_dir() / "kites"
AERO_ONLY = {"airfoil": "unspecified", "camber_pct": 0.0, "aspect_ratio": None, "aero_table": None}


@pytest.mark.parametrize("name", ["ap2_thesis", "sgs136"])
def test_yaml_and_thesis_text_carry_the_same_kite(name):
    from_yaml, from_text = load_kite(name), read_thesis_text(KITES / f"{name}.txt")
    assert from_text.mass_properties == from_yaml.mass_properties
    assert from_text.cg == from_yaml.cg
    for surface in ("wing", "ht", "vt"):
        stripped = dataclasses.replace(getattr(from_yaml, surface), **AERO_ONLY)
        assert getattr(from_text, surface) == stripped, surface


def test_thesis_aspect_ratios_follow_from_the_geometry():
    # The thesis' AR values (wing 9.91, HT 4.66, VT 1.91 = h^2/S) are the planform's own.
    from_text = read_thesis_text(KITES / "ap2_thesis.txt")
    for surface, wanted in (("wing", 9.91), ("ht", 4.66), ("vt", 1.91)):
        assert aspect_ratio(from_text, surface) == pytest.approx(wanted, abs=0.006)
        assert aspect_ratio(load_kite("ap2_thesis"), surface) == wanted


def test_sgs136_has_the_fuselage_of_table_6_1():
    fuselage = load_kite("sgs136").fuselage
    assert (fuselage.length, fuselage.max_diameter) == (6.278, 0.991)
    assert 3.4 * (fuselage.top_area + fuselage.side_area) / 2 == pytest.approx(10.149, abs=1e-3)
    assert load_kite("ap2_thesis").fuselage is None


def _write_variant(tmp_path, edit):
    data = yaml.safe_load((KITES / "ap2_thesis.yaml").read_text())
    edit(data)
    path = tmp_path / "variant.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _delete(keys):
    def edit(data):
        node = data
        for key in keys[:-1]:
            node = node[key]
        del node[keys[-1]]
    return edit


def _set(keys, value):
    def edit(data):
        node = data
        for key in keys[:-1]:
            node = node[key]
        node[keys[-1]] = value
    return edit


BAD = [
    ("missing field", _delete(["wing", "span"]), "wing.span", "missing"),
    ("missing section", _delete(["ht"]), "ht", "missing"),
    ("unknown key", _set(["vt", "sweep"], 3.0), "vt.sweep", "unknown key"),
    ("unknown top-level key", _set(["colour"], "red"), "colour", "unknown key"),
    ("negative mass", _set(["mass_properties", "mass"], -33.0), "mass_properties.mass", "> 0"),
    ("zero inertia", _set(["mass_properties", "Ixx"], 0.0), "mass_properties.Ixx", "> 0"),
    ("zero span", _set(["ht", "span"], 0.0), "ht.span", ">= 0.01"),
    ("negative chord", _set(["wing", "root_chord"], -0.6), "wing.root_chord", ">= 0.01"),
    ("zero taper", _set(["wing", "taper"], 0.0), "wing.taper", "> 0"),
    ("negative taper", _set(["vt", "taper"], -0.7), "vt.taper", "> 0"),
    ("flap chord 100 %", _set(["wing", "control", "chord_pct"], 100.0), "wing.control.chord_pct", "< 100"),
    ("zero deflection limit", _set(["ht", "control", "max_deflection_deg"], 0.0),
     "ht.control.max_deflection_deg", "> 0"),
    ("negative deflection limit", _set(["vt", "control", "max_deflection_deg"], -30.0),
     "vt.control.max_deflection_deg", "> 0"),
    ("text for a number", _set(["wing", "span"], "long"), "wing.span", "number"),
    ("NaN", _set(["wing", "span"], float("nan")), "wing.span", "finite"),
    ("not a mapping", _set(["cg"], [1.7, 0, 0]), "cg", "mapping"),
    ("missing aero table", _set(["ht", "aero_table"], "nowhere.csv"), "ht.aero_table", "no such file"),
]


@pytest.mark.parametrize("label,edit,field,words", BAD, ids=[b[0] for b in BAD])
def test_bad_definition_names_file_and_field(tmp_path, label, edit, field, words):
    path = _write_variant(tmp_path, edit)
    with pytest.raises(ConfigError) as info:
        read_kite_yaml(path)
    assert info.value.field == field
    assert str(path) in str(info.value) and field in str(info.value) and words in str(info.value)


def test_yaml_syntax_error_names_the_line(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("name: x\nwing: {span: 5.5\nht: 1\n")
    with pytest.raises(ConfigError) as info:
        read_kite_yaml(path)
    assert info.value.line is not None and str(path) in str(info.value)


def _text_variant(tmp_path, line_number, replacement):
    lines = (KITES / "ap2_thesis.txt").read_text().splitlines()
    lines[line_number - 1] = replacement
    path = tmp_path / "variant.txt"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_thesis_text_bad_value_names_line_and_field(tmp_path):
    lines = (KITES / "ap2_thesis.txt").read_text().splitlines()
    number = next(i for i, l in enumerate(lines, 1) if "#wing taper ratio" in l)
    path = _text_variant(tmp_path, number, "-0.667 #wing taper ratio")
    with pytest.raises(ConfigError) as info:
        read_thesis_text(path)
    assert (info.value.field, info.value.line) == ("wing.taper", number)
    path = _text_variant(tmp_path, number, "0,667 #wing taper ratio")
    with pytest.raises(ConfigError) as info:
        read_thesis_text(path)
    assert (info.value.field, info.value.line) == ("wing.taper", number)


def test_thesis_text_too_short_names_the_first_missing_field(tmp_path):
    lines = (KITES / "ap2_thesis.txt").read_text().splitlines()
    cut = next(i for i, l in enumerate(lines) if "#Control surface deflections" in l)
    path = tmp_path / "short.txt"
    path.write_text("\n".join(lines[:cut]) + "\n")
    with pytest.raises(ConfigError) as info:
        read_thesis_text(path)
    assert info.value.field == "wing.control.max_deflection_deg"


def test_unknown_kite_name_lists_the_known_ones():
    with pytest.raises(FileNotFoundError) as info:
        load_kite("ap3")
    assert "ap2_thesis" in str(info.value) and "sgs136" in str(info.value)


def test_kite_loads_by_path_too():
    assert load_kite(str(KITES / "sgs136.yaml")) == load_kite("sgs136")
    assert load_kite(Path(KITES / "ap2_thesis.txt")).mass_properties.mass == 33.01
