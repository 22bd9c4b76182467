"""Aero tables (docs/model.md §3): post-stall model, continuity, symmetry, the AP2 wing's physics,
the O(1) lookup, file formats and their errors."""
import math
from pathlib import Path

import numpy as np
import pytest

from kite_sim_ros.io.aero_files import (read_aero_csv, read_xflr5_polar, surface_table,
                                        write_aero_csv)
from kite_sim_ros.io.kite_files import load_kite
from kite_sim_ros.io.schema import ConfigError
from kite_sim_ros.model.aero_tables import (aero_lookup, attached_flow_points, finite_aspect_ratio_factors,
                                     full_envelope_table, kirke_2d, post_stall_coefficients)
from kite_sim_ros.model.geometry import aspect_ratio
from kite_sim_ros.paths import config_dir

AERO = config_dir() / "aero"
SURFACES = [(k, s) for k in ("ap2_thesis", "sgs136") for s in ("wing", "ht", "vt")]


@pytest.fixture(scope="module")
def tables():
    return {(k, s): surface_table(load_kite(k), s) for k, s in SURFACES}


def lookup(table, alpha_deg):
    return aero_lookup(table.coefficients(), math.radians(alpha_deg))


def _polar_path(kite, surface):
    """The lifting-line polar beside the table a kite's surface names (<table>_polar.csv)."""
    table = Path(getattr(load_kite(kite), surface).aero_table)
    return AERO / f"{table.stem}_polar.csv"


@pytest.mark.parametrize("kite,surface", SURFACES)
def test_post_stall_region_is_kirke_with_the_ar_factors(tables, kite, surface):
    definition = load_kite(kite)
    table = tables[kite, surface]
    s = getattr(definition, surface)
    polar = read_aero_csv(_polar_path(kite, surface), full_range=False)
    # Away from the joins: 5° beyond the polar (where Kirke starts) up to 175° (the ±180° join).
    a = table.alpha_deg
    away = ((a >= polar.alpha_deg[-1] + 5) | (a <= polar.alpha_deg[0] - 5)) & (np.abs(a) <= 175)
    assert away.sum() > 700
    wanted = post_stall_coefficients(a[away], s.camber_pct, aspect_ratio(definition, surface))
    for got, want in zip((table.cl, table.cd, table.cm), wanted):
        np.testing.assert_allclose(got[away], want, rtol=0, atol=1e-9)


def test_ar_factors_at_the_thesis_aspect_ratios():
    # eq 5.8, 5.9 at AR 9.91 (AR² = 98.2081): -0.176775 + 0.558924 + 0.3965 and
    # -0.098208 + 0.35676 + 0.4548
    kappa_l, kappa_d = finite_aspect_ratio_factors(9.91)
    assert kappa_l == pytest.approx(0.778649, abs=1e-6)
    assert kappa_d == pytest.approx(0.713352, abs=1e-6)


@pytest.mark.parametrize("camber", [0.0, 2.6, 4.0, 8.0])
def test_kirke_drag_is_never_a_thrust_and_lift_mirrors(camber):
    alpha = np.linspace(-180, 180, 3601)
    cl, cd, cm = kirke_2d(alpha, camber)
    assert np.all(cd >= 0)
    assert np.all(cd[np.abs(np.abs(alpha) - 90) < 70] > 0.1)
    # Positive post-stall alpha pitches the nose down, negative alpha up: both restore.
    assert np.all(cm[(alpha > 0) & (alpha < 180)] < 0) and np.all(cm[(alpha < 0) & (alpha > -180)] > 0)
    # Camber raises the peak drag with the concave side into the flow (alpha = +90°).
    assert cd[alpha == 90][0] >= cd[alpha == -90][0]
    if camber == 0.0:
        np.testing.assert_allclose(cl, -cl[::-1], atol=1e-12)
        np.testing.assert_allclose(cd, cd[::-1], atol=1e-12)


@pytest.mark.parametrize("kite,surface", SURFACES)
def test_tables_have_no_jump_above_0_05_anywhere(tables, kite, surface):
    table = tables[kite, surface]
    assert np.abs(np.diff(table.cl)).max() <= 0.05
    assert np.abs(np.diff(table.cd)).max() <= 0.05


@pytest.mark.parametrize("kite,surface", SURFACES)
def test_tables_have_1024_samples_no_thrust_and_close_at_180_deg(tables, kite, surface):
    table = tables[kite, surface]
    assert len(table.alpha_deg) == 1024
    assert np.all(table.cd >= 0)
    # -180° and 180° are the same angle.
    assert table.cl[0] == table.cl[-1] and table.cd[0] == table.cd[-1] and table.cm[0] == table.cm[-1]


@pytest.mark.parametrize("kite,surface", SURFACES)
def test_the_table_follows_the_polar_to_stall_and_never_lifts_more_past_it(tables, kite, surface):
    table = tables[kite, surface]
    polar = read_aero_csv(_polar_path(kite, surface), full_range=False)
    low, high = np.argmin(polar.cl), np.argmax(polar.cl)
    attached = slice(low, high + 1)
    for got, want in zip(lookup_all(table, polar.alpha_deg[attached]),
                         (polar.cl[attached], polar.cd[attached], polar.cm[attached])):
        np.testing.assert_allclose(got, want, atol=2e-3)     # linear between 0.35° samples
    # past the stall points the lift falls away on both sides (no second, spline-made maximum)
    a = table.alpha_deg
    assert table.cl[(a > polar.alpha_deg[high]) & (a < 90.0)].max() <= polar.cl[high] + 1e-12
    assert table.cl[(a < polar.alpha_deg[low]) & (a > -90.0)].min() >= polar.cl[low] - 1e-12
    # the lifting line's points past stall (strip-count dependent) are not what the table holds
    past = np.arange(len(polar.alpha_deg)) > high
    if past.any():
        assert np.abs(lookup_all(table, polar.alpha_deg[past])[0] - polar.cl[past]).max() > 0.05


def lookup_all(table, alpha_deg):
    """C_L, C_D, C_M arrays at the given angles."""
    return np.array([lookup(table, float(x)) for x in alpha_deg]).T


def test_a_polar_without_an_attached_flow_range_is_refused(tmp_path):
    with pytest.raises(ValueError, match="attached-flow"):
        attached_flow_points(np.linspace(1.0, -1.0, 21))          # lift falling with α
    assert attached_flow_points([0.0, -0.5, 0.0, 1.0, 1.3, 1.1]) == slice(1, 5)


@pytest.mark.parametrize("kite,surface", [(k, s) for k, s in SURFACES if s != "wing"])
def test_symmetric_tails_have_odd_lift_and_even_drag(tables, kite, surface):
    table = tables[kite, surface]
    assert abs(lookup(table, 0.0)[0]) < 1e-3
    np.testing.assert_allclose(table.cl, -table.cl[::-1], atol=1e-3)
    np.testing.assert_allclose(table.cd, table.cd[::-1], atol=1e-3)
    np.testing.assert_allclose(table.cm, -table.cm[::-1], atol=1e-3)


def test_ap2_wing_has_the_physics_of_a_4_percent_cambered_wing_of_ar_9_9(tables):
    table = tables["ap2_thesis", "wing"]
    ar = aspect_ratio(load_kite("ap2_thesis"), "wing")
    # Helmbold's lift slope, 2 pi AR / (2 + sqrt(4 + AR^2)) = 5.14 /rad at AR 9.91.
    helmbold = 2 * math.pi * ar / (2 + math.sqrt(4 + ar**2))
    slope = (lookup(table, 4.0)[0] - lookup(table, -2.0)[0]) / math.radians(6.0)
    assert slope == pytest.approx(helmbold, rel=0.10)
    zero_lift = -lookup(table, 0.0)[0] / slope
    assert -5.0 <= math.degrees(zero_lift) <= -3.0
    positive = (table.alpha_deg > 0) & (table.alpha_deg < 40)
    i = np.argmax(np.where(positive, table.cl, -np.inf))
    assert 12.0 <= table.alpha_deg[i] <= 18.0
    assert 1.2 <= table.cl[i] <= 1.6
    assert 1.0 <= lookup(table, 90.0)[1] <= 1.6
    post_stall = (table.alpha_deg >= table.alpha_deg[i] + 5) & (table.alpha_deg < 180)
    assert np.all(table.cm[post_stall] < 0)


def test_lookup_is_linear_interpolation_on_the_circle(tables):
    table = tables["ap2_thesis", "wing"]
    rng = np.random.default_rng(1)
    for alpha in rng.uniform(-179.99, 179.99, 200):
        got = lookup(table, alpha)
        for k, values in enumerate((table.cl, table.cd, table.cm)):
            # the same interpolation, to rounding of the degree/radian conversion
            assert got[k] == pytest.approx(np.interp(alpha, table.alpha_deg, values), abs=1e-10)
        wrapped = aero_lookup(table.coefficients(), math.radians(alpha) + 4 * math.pi)
        assert wrapped == pytest.approx(got, abs=1e-9)
    assert lookup(table, 180.0) == pytest.approx(lookup(table, -180.0), abs=1e-12)
    assert lookup(table, float(table.alpha_deg[300]))[1] == pytest.approx(table.cd[300], abs=1e-12)


@pytest.mark.parametrize("kite,surface", SURFACES)
def test_committed_table_is_what_the_generator_builds_from_its_polar(tables, kite, surface):
    definition = load_kite(kite)
    s = getattr(definition, surface)
    polar = read_aero_csv(_polar_path(kite, surface), full_range=False)
    rebuilt = full_envelope_table(polar.alpha_deg, polar.cl, polar.cd, polar.cm, s.camber_pct,
                                  aspect_ratio(definition, surface))
    committed = read_aero_csv(Path(s.aero_table))
    for a, b in zip((rebuilt.cl, rebuilt.cd, rebuilt.cm), (committed.cl, committed.cd, committed.cm)):
        np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-11)


def test_lifting_line_reproduces_the_committed_polar():
    pytest.importorskip("aerosandbox")
    import importlib.util
    spec = importlib.util.spec_from_file_location(
        "generate_aero_tables", config_dir().parent / "scripts" / "generate_aero_tables.py")
    generator = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(generator)
    polar = read_aero_csv(AERO / "ap2_ht_polar.csv", full_range=False)

    def committed(alpha):
        i = int(np.flatnonzero(polar.alpha_deg == alpha)[0])
        return polar.cl[i], polar.cd[i], polar.cm[i]

    for alpha in (4.0, 8.0):
        _, _, cl, cd, cm = generator.lifting_line_point(("ap2_thesis", "ht", alpha))
        assert (cl, cd, cm) == pytest.approx(committed(alpha), rel=1e-6, abs=1e-9)
        # the symmetric tail's negative half is the mirror image
        assert (-cl, cd, -cm) == pytest.approx(committed(-alpha), rel=1e-6, abs=1e-9)


def test_every_surface_of_every_kite_names_its_table():
    # the three AP2s share the thesis geometry's tables
    for kite in ("ap2", "ap2_thesis", "ap2_2017", "sgs136"):
        definition = load_kite(kite)
        for surface in ("wing", "ht", "vt"):
            path = Path(getattr(definition, surface).aero_table)
            assert path.is_absolute() and path.name == f"{kite.split('_')[0]}_{surface}.csv"


# --- file formats and their errors -------------------------------------------------------------

def _xflr5_text(rows):
    header = ["xflr5 v6.47", "", " Wing name :        AP2 wing", " Wing polar name :  T1-35.0 m/s-LLT",
              " Freestream speed : 35.000 m/s", "",
              "  alpha     Beta       CL          CDi        CDv        CD         CY         "
              "Cl         Cm         Cn        Cni       QInf        XCP",
              " ---------- -------- ----------- ---------- ---------- ---------- ---------- "
              "---------- ---------- ---------- ---------- ---------- ----------"]
    return "\n".join(header + rows) + "\n"


def _xflr5_row(alpha, cl, cd, cm):
    # Distinct junk in the columns the reader must ignore.
    return (f"{alpha:10.3f} {0.0:8.3f} {cl:11.6f} {0.9:10.6f} {0.8:10.6f} {cd:10.6f} {7.7:10.6f} "
            f"{6.6:10.6f} {cm:10.6f} {5.5:10.6f} {4.4:10.6f} {35.0:10.4f} {0.25:10.4f}")


def test_xflr5_export_is_read_from_columns_0_2_5_8_and_extended(tmp_path):
    alpha = np.arange(-10.0, 15.5, 0.5)
    cl, cd, cm = 0.4 + 0.09 * alpha, 0.01 + 0.0005 * alpha**2, -0.1 + 0.0 * alpha
    path = tmp_path / "wing_polar.txt"
    path.write_text(_xflr5_text([_xflr5_row(*r) for r in zip(alpha, cl, cd, cm)]))
    polar = read_xflr5_polar(path)
    np.testing.assert_allclose(polar.alpha_deg, alpha)
    np.testing.assert_allclose(polar.cl, cl, atol=1e-6)
    np.testing.assert_allclose(polar.cd, cd, atol=1e-6)
    np.testing.assert_allclose(polar.cm, cm, atol=1e-6)
    table = full_envelope_table(polar.alpha_deg, polar.cl, polar.cd, polar.cm, 4.0, 9.91)
    a = table.alpha_deg
    away = (a >= 20.0) & (a <= 175.0)
    np.testing.assert_allclose(table.cd[away], post_stall_coefficients(a[away], 4.0, 9.91)[1], atol=1e-9)
    assert lookup(table, 5.0)[0] == pytest.approx(0.85, abs=1e-3)


def test_malformed_polar_row_names_file_and_line(tmp_path):
    rows = [_xflr5_row(a, 0.1 * a, 0.01, -0.1) for a in range(-5, 6)]
    rows[4] = "   -1.000    0.000   nan-ish"
    path = tmp_path / "bad.txt"
    path.write_text(_xflr5_text(rows))
    with pytest.raises(ConfigError) as info:
        read_xflr5_polar(path)
    assert info.value.line == 8 + 5 and str(path) in str(info.value)


def test_polar_with_a_gap_or_going_backwards_is_refused(tmp_path):
    alpha = [-5.0, -4.0, -3.0, 4.0, 5.0, 6.0]
    path = tmp_path / "gap.txt"
    path.write_text(_xflr5_text([_xflr5_row(a, 0.1 * a, 0.01, -0.1) for a in alpha]))
    with pytest.raises(ConfigError, match="gap") as info:
        read_xflr5_polar(path)
    assert info.value.line == 8 + 4
    alpha = [-5.0, -4.0, -3.0, -3.5, -2.0, -1.0]
    path.write_text(_xflr5_text([_xflr5_row(a, 0.1 * a, 0.01, -0.1) for a in alpha]))
    with pytest.raises(ConfigError, match="not increasing") as info:
        read_xflr5_polar(path)
    assert info.value.line == 8 + 4


def _table_file(tmp_path, edit):
    table = read_aero_csv(AERO / "ap2_ht.csv")
    columns = [table.alpha_deg, table.cl, table.cd, table.cm]
    columns = edit(columns)
    path = tmp_path / "table.csv"
    write_aero_csv(path, *columns, header_lines=["test"])
    return path


def test_table_with_a_missing_row_names_the_line(tmp_path):
    path = _table_file(tmp_path, lambda cols: [np.delete(c, 500) for c in cols])
    with pytest.raises(ConfigError, match="spacing") as info:
        read_aero_csv(path)
    assert info.value.line == 1 + 1 + 501          # '#' line, column names, then row 501


def test_table_that_does_not_cover_the_circle_is_refused(tmp_path):
    path = _table_file(tmp_path, lambda cols: [c[:-10] for c in cols])
    with pytest.raises(ConfigError, match=r"\[-180, 180\]"):
        read_aero_csv(path)


def test_table_with_text_in_a_cell_names_the_line(tmp_path):
    path = _table_file(tmp_path, lambda cols: cols)
    lines = path.read_text().splitlines()
    lines[100] = "-145.0,0.1,abc,0.0"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(ConfigError) as info:
        read_aero_csv(path)
    assert info.value.line == 101


def test_a_polar_whose_lift_only_falls_is_refused_naming_the_file(tmp_path):
    import dataclasses
    alpha = np.arange(-10.0, 11.0, 1.0)
    path = tmp_path / "falling_polar.csv"
    write_aero_csv(path, alpha, -0.1 * alpha, 0.01 + 0 * alpha, 0 * alpha, header_lines=["test"])
    kite = load_kite("ap2_thesis")
    broken = dataclasses.replace(kite, ht=dataclasses.replace(kite.ht, aero_table=str(path)))
    with pytest.raises(ConfigError, match="attached-flow") as info:
        surface_table(broken, "ht")
    assert info.value.path == str(path)
