"""Sensor logs: the flight,t,ax..p format (round trip, errors naming line and column) and the flatball-ins
converter on the three real logs (tests/data/flatball-ins) and on crafted bad copies of them."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest

from frisbee_gym.cli import main as cli_main
from frisbee_gym.identify.data import DataError
from frisbee_gym.identify.sensorlog import (
    CHANNELS,
    FLATBALL_INS,
    G0,
    SensorFlight,
    SensorLog,
    convert_flatball_ins,
    import_logs,
    read_sensor_log,
    write_sensor_log,
)

DATA = Path(__file__).parent / "data" / "flatball-ins"
LOGS = {"001-rb": "2025-08-31-001-rb.csv", "003-rf": "2025-08-31-003-rf.csv", "005-rh": "2025-08-31-005-rh.csv"}


def _raw_rows(name: str) -> dict[int, list[str]]:
    """idx -> fields of the raw file, read here with the csv module alone (an independent reading)."""
    out = {}
    for r in csv.reader((DATA / LOGS[name]).read_text().splitlines()):
        if len(r) == 31 and r[0].isdigit():
            out.setdefault(int(r[0]), r)
    return out


@pytest.fixture(scope="module")
def converted():
    return {k: convert_flatball_ins(DATA / v) for k, v in LOGS.items()}


# ----------------------------------------------------------------------------------------------
# the real logs


@pytest.mark.parametrize("name, release_idx, flight_rows", [("001-rb", 1589, 241), ("003-rf", 854, 273),
                                                             ("005-rh", 735, 256)])
def test_throw_found_where_the_spin_up_ends_and_the_spin_collapses(converted, name, release_idx, flight_rows):
    f = converted[name]
    assert f.name == Path(LOGS[name]).stem
    assert f.info["raw_idx0"] + f.release_row == release_idx
    # the notes' first look (REAL-DATA-NOTES.md) counted about 245, 275, 255 rows from release to impact
    assert f.impact_row - f.release_row == flight_rows
    raw = _raw_rows(name)
    gz = [abs(float(raw[release_idx + k][9])) for k in (-1, 0, 1)]
    assert abs(gz[1] - gz[0]) > 0.01 * gz[1]  # the spin still changes fast into the release row
    assert abs(gz[2] - gz[1]) < 0.01 * gz[1]  # and is steady after it


@pytest.mark.parametrize("name, spin_dps", [("001-rb", 3390), ("003-rf", -3777), ("005-rh", -3317)])
def test_values_are_the_raw_ones_in_si_units(converted, name, spin_dps):
    f = converted[name]
    raw = _raw_rows(name)
    idx0 = f.info["raw_idx0"]
    for k in range(0, f.n_rows, 37):
        if np.isnan(f.data[k, 0]) or idx0 + k not in raw:
            continue
        r = [float(x) for x in raw[idx0 + k]]
        np.testing.assert_allclose(f.data[k, :3], np.array(r[4:7]) * 9.80665, rtol=1e-12)
        np.testing.assert_allclose(f.data[k, 3:6], np.radians(r[7:10]), rtol=1e-12)
        assert f.data[k, 6] == r[2]
    spin = f.channel("gz")[f.release_row]
    assert math.degrees(spin) == pytest.approx(spin_dps, abs=15)


def test_rest_rows_are_still_and_read_one_g(converted):
    for f in converted.values():
        rest = f.data[f.rest_mask]
        acc = np.linalg.norm(rest[:, :3], axis=1)
        gyro = np.linalg.norm(rest[:, 3:6], axis=1)
        assert f.rest[0][1] - f.rest[0][0] >= 250
        assert np.nanmax(gyro) < math.radians(1.0)
        # |a| at rest is 1 g to within the board's offsets (0.965 g right side up, 1.03 g upside down)
        assert np.nanmedian(acc) == pytest.approx(G0, rel=0.04)
        assert f.rest[0][0] > f.impact_row


def test_defects_of_the_real_files_are_handled_and_recorded(converted):
    notes = {k: " | ".join(f.info["notes"]) for k, f in converted.items()}
    assert "glued into the header after 'fe-acc-z' (idx 2428)" in notes["003-rf"]
    assert "idx 2312 repeated" in notes["003-rf"] and "skips from 2310 to 2312" in notes["003-rf"]
    assert "torn final write" in notes["005-rh"]
    # no row is lost in the kept stretch but the defects' own; every barometer value is there
    for f in converted.values():
        assert np.all(np.isfinite(f.data[:, 6]))
        assert np.all(np.isfinite(f.data[f.release_row:f.impact_row + 1]))


def test_rows_per_barometer_reading_match_the_firmware(converted):
    # one reading per 10 Hz task period (>= 100 ms) over rows of 10 ms + work: 7-9 rows
    for f in converted.values():
        assert 7.5 < f.info["rows_per_baro"] < 8.6


def test_sensor_line_makes_the_log_self_contained(tmp_path, converted):
    log = SensorLog(flights=tuple(converted.values()), sensor=FLATBALL_INS)
    p = tmp_path / "log.csv"
    write_sensor_log(p, log)
    back = read_sensor_log(p)
    assert back.sensor == FLATBALL_INS
    assert back.names == log.names
    for a, b in zip(log.flights, back.flights, strict=True):
        np.testing.assert_allclose(b.data, a.data, rtol=1e-8, equal_nan=True)
        assert (b.rest, b.release_row, b.impact_row, b.t) == (a.rest, a.release_row, a.impact_row, None)
        assert b.info == a.info


# ----------------------------------------------------------------------------------------------
# crafted bad raw files


def _crafted(tmp_path, edit, name="001-rb") -> Path:
    lines = (DATA / LOGS[name]).read_text().splitlines()
    edit(lines)
    p = tmp_path / "bad.csv"
    p.write_text("\n".join(lines) + "\n")
    return p


def _set(lines, lineno, field, value):
    r = lines[lineno - 1].split(",")
    r[field] = value
    lines[lineno - 1] = ",".join(r)


@pytest.mark.parametrize("edit, line, column", [
    (lambda ls: _set(ls, 1700, 4, "x1"), 1700, "acc-x"),  # not a number
    (lambda ls: _set(ls, 1700, 8, ""), 1700, "gy"),  # a missing value (001 spells the gyro gx, gy, gz)
    (lambda ls: _set(ls, 1700, 2, "inf"), 1700, "patm-pa"),  # infinite
    (lambda ls: _set(ls, 1700, 6, "17.5"), 1700, "az"),  # beyond the +-16 g range
    (lambda ls: _set(ls, 1700, 0, "12.5"), 1700, "idx"),  # idx not a whole number
    (lambda ls: _set(ls, 1700, 0, "5"), 1700, "idx"),  # idx goes back
    (lambda ls: ls.__setitem__(1699, ls[1699] + ",7"), 1700, "(extra field)"),  # a field too many
    (lambda ls: ls.__setitem__(1699, ",".join(ls[1699].split(",")[:20])), 1700, "fe-acc-x"),  # too few
    (lambda ls: ls.__setitem__(1699, ls[1698].split(",", 1)[0] + ",9," + ls[1699].split(",", 2)[2]), 1700,
     "idx"),  # a repeated idx with other values
    (lambda ls: ls.__setitem__(0, ls[0].replace("acc-y", "accy")), 1, "accy"),  # unknown header field
    (lambda ls: ls.__setitem__(0, ls[0].replace("idx", "index")), 1, "idx"),  # not a flatball-ins header
])
def test_bad_raw_input_names_line_and_column(tmp_path, edit, line, column):
    with pytest.raises(DataError) as exc:
        convert_flatball_ins(_crafted(tmp_path, edit))
    assert (exc.value.line, exc.value.column) == (line, column)
    assert f"line {line}" in str(exc.value)


def test_a_skipped_idx_keeps_its_place_as_an_empty_row(tmp_path):
    f = convert_flatball_ins(_crafted(tmp_path, lambda ls: ls.pop(1700 - 1)))  # the row of idx 1698
    k = 1698 - f.info["raw_idx0"]
    assert np.all(np.isnan(f.data[k]))
    assert np.isfinite(f.data[k + 1, 6]) and np.isfinite(f.data[k - 1, 6])
    assert "skips from 1697 to 1699" in " ".join(f.info["notes"])


def test_a_log_without_a_throw_is_refused(tmp_path):
    p = _crafted(tmp_path, lambda ls: ls.__delitem__(slice(1400, len(ls))))  # cut before the throw
    with pytest.raises(ValueError, match="no throw"):
        convert_flatball_ins(p)


# ----------------------------------------------------------------------------------------------
# the sensor-log format


def _log_text(rows: str, meta: str = "") -> str:
    return meta + "flight,t,ax,ay,az,gx,gy,gz,p\n" + rows


@pytest.mark.parametrize("text, line, column", [
    ("flight,time,ax,ay,az,gx,gy,gz,p\na,,1,2,3,4,5,6,7\n", 1, None),  # unknown header
    (_log_text("a,,1,2,3,4,5,6\n"), 2, "p"),  # too few fields
    (_log_text("a,,1,2,zz,4,5,6,7\n"), 2, "az"),  # not a number
    (_log_text("a,,1,2,3,inf,5,6,7\n"), 2, "gx"),  # infinite
    (_log_text(",,1,2,3,4,5,6,7\n"), 2, "flight"),  # no flight name
    (_log_text("a,0.1,1,2,3,4,5,6,7\na,,1,2,3,4,5,6,7\n"), 3, "t"),  # t in some rows only
    (_log_text("a,0.1,1,2,3,4,5,6,7\na,0.1,1,2,3,4,5,6,7\n"), 3, "t"),  # t repeats
    (_log_text("a,,1,,,,,,\nb,,1,,,,,,\na,,1,,,,,,\n"), 4, "flight"),  # a flight's rows split
    (_log_text("a,,1,,,,,,\n", '# sensor: {"accel_range": 1}\n'), 1, None),  # an incomplete sensor line
    (_log_text("a,,1,,,,,,\n", '# flight: {"name": "b"}\n'), 1, None),  # a flight line of no flight
    (_log_text("a,,1,,,,,,\n", '# flight: {"name": "a", "rest": [[0, 5]]}\n'), 1, None),  # rest beyond rows
])
def test_bad_sensor_log_names_line_and_column(tmp_path, text, line, column):
    p = tmp_path / "log.csv"
    p.write_text(text)
    with pytest.raises(DataError) as exc:
        read_sensor_log(p)
    assert (exc.value.line, exc.value.column) == (line, column)


def test_empty_channels_and_clock(tmp_path):
    p = tmp_path / "log.csv"
    p.write_text(_log_text("a,0.0,1,,3,,,,\na,0.01,,,,,,,94000\nb,,,,,0.5,,,\n"))
    log = read_sensor_log(p)
    a, b = log.flights
    np.testing.assert_array_equal(a.t, [0.0, 0.01])
    assert a.channel("ax")[0] == 1 and np.isnan(a.channel("ay")).all() and a.channel("p")[1] == 94000
    assert b.t is None and b.channel("gx")[0] == 0.5 and log.sensor is None
    with pytest.raises(ValueError, match="unknown channel"):
        a.channel("q")
    assert CHANNELS == ("ax", "ay", "az", "gx", "gy", "gz", "p")
    with pytest.raises(ValueError, match="data must be"):
        SensorFlight(name="x", data=np.zeros((3, 6)))


# ----------------------------------------------------------------------------------------------
# the command line


def test_cli_import_log_writes_one_flight_per_file(tmp_path, capsys):
    out = tmp_path / "log.csv"
    raws = [str(DATA / v) for v in LOGS.values()]
    assert cli_main(["import-log", *raws, "--format", "flatball-ins", "--out", str(out)]) == 0
    log = read_sensor_log(out)
    assert log.names == [Path(v).stem for v in LOGS.values()]
    assert log.sensor == FLATBALL_INS
    assert "release at row 100" in capsys.readouterr().out


def test_cli_import_log_bad_file_exits_2_naming_the_place(tmp_path, capsys):
    bad = _crafted(tmp_path, lambda ls: _set(ls, 1700, 4, "x1"))
    assert cli_main(["import-log", str(bad), "--out", str(tmp_path / "o.csv")]) == 2
    err = capsys.readouterr().err
    assert "line 1700" in err and "acc-x" in err and str(bad) in err
    with pytest.raises(ValueError, match="a second file named"):
        import_logs([DATA / LOGS["001-rb"], DATA / LOGS["001-rb"]])
