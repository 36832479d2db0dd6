"""The one CSV reader (sbhm.io.read_csv): header units, comments, BOM, column choice, the
unit assumed for a column without one, and the refusals (issue 11: header units)."""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import pytest

from sbhm import GRAVITY, InputError
from sbhm.io import check_output_file, read_csv, split_header, write_text_atomic


def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "header, quantity, want",
    [
        ("lumbar [kN]", "force", ("lumbar", "kN")),
        ("lumbar (kN)", "force", ("lumbar", "kN")),
        ("lumbar_kN", "force", ("lumbar", "kN")),
        ("head.a_m_s2", "acceleration", ("head.a", "m/s2")),
        ("a_g", "acceleration", ("a", "g")),
        ("time_ms", "time", ("time", "ms")),
        ("v_mm_s", "velocity", ("v", "mm/s")),
        ("seat_m", "force", ("seat_m", None)),  # m is no force unit: part of the name
        ("seat_base", "force", ("seat_base", None)),
        ("a_g", None, ("a_g", None)),  # quantity unknown: no suffix is a unit
        ("head [furlong]", "force", ("head", "furlong")),  # brackets are always the unit (checked by the reader)
        ("(kN)", "force", ("(kN)", None)),
    ],
)
def test_split_header(header: str, quantity: str | None, want: tuple[str, str | None]) -> None:
    assert split_header(header, quantity) == want


def test_time_in_ms_and_acceleration_in_g_from_the_header(tmp_path: Path) -> None:
    # issue 11: `time [ms]` was read as seconds and `a [g]` as m/s^2
    p = write(tmp_path / "a.csv", "time [ms],a [g]\n0,0\n10,1\n20,0.5\n")
    table = read_csv(p, "acceleration")
    np.testing.assert_allclose(table.time, [0.0, 0.01, 0.02], rtol=1e-15)
    np.testing.assert_allclose(table["a"], [0.0, GRAVITY, 0.5 * GRAVITY], rtol=1e-15)
    assert table.units == {"a": "g"} and table.assumed == {} and table.notes() == ()
    assert table.time_column.unit == "ms" and table.time_column.unit_source == "header"
    assert table.sha256 == hashlib.sha256(p.read_bytes()).hexdigest() and table.path == p


def test_head_in_g_and_lumbar_in_kn(tmp_path: Path) -> None:
    # issue 11: `head [g]` judged as m/s^2 and `lumbar [kN]` as N
    p = write(tmp_path / "in.csv", "time [s],head [g],lumbar [kN],neck_lbf\n0,0,0,0\n0.001,80,3.3,100\n0.002,0,0,0\n")
    table = read_csv(p, lambda name: "acceleration" if name == "head" else "force")
    assert table["head"][1] == pytest.approx(80 * 9.80665, rel=1e-15)
    assert table["lumbar"][1] == pytest.approx(3300.0, rel=1e-15)
    assert table["neck"][1] == pytest.approx(444.82216152605, rel=1e-15)
    assert table.names == ("head", "lumbar", "neck")


def test_a_column_without_a_unit_says_which_unit_was_assumed(tmp_path: Path) -> None:
    p = write(tmp_path / "in.csv", "time,head\n0,0\n0.001,5\n")
    table = read_csv(p, "acceleration")
    assert table.column("head").assumed and table.column("head").unit == "m/s2"
    assert table.assumed == {"time": "s", "head": "m/s2"}
    assert table.notes() == ("in.csv: column 'time' has no unit; read as s (time)",
                             "in.csv: column 'head' has no unit; read as m/s2 (acceleration)")
    # an explicit unit from the caller is applied, and is not "assumed"
    table = read_csv(p, "acceleration", units="g")
    assert table["head"][1] == pytest.approx(5 * GRAVITY) and table.column("head").unit_source == "caller"
    table = read_csv(p, "acceleration", units={"head": "g", "time": "ms"})
    assert table.time[1] == pytest.approx(1e-6) and table.assumed == {}


def test_a_header_unit_that_contradicts_the_caller_is_refused(tmp_path: Path) -> None:
    p = write(tmp_path / "in.csv", "time,lumbar [kN]\n0,0\n0.001,5\n")
    with pytest.raises(InputError, match=r"column 'lumbar': the header says 'kN' but --unit says 'N'$"):
        read_csv(p, "force", units="N", units_from="--unit")
    # the same unit spelled differently is no contradiction
    assert read_csv(p, "force", units="KN")["lumbar"][1] == 5000.0


@pytest.mark.parametrize(
    "text, quantity, message",
    [
        ("time,a [furlong]\n0,0\n1,1\n", "acceleration", r"column 'a': unknown unit 'furlong'; known units: force N"),
        ("time,a [kN]\n0,0\n1,1\n", "acceleration", r"column 'a' holds acceleration values but its unit is 'kN'; use m/s2 or g"),
        ("time [kg],a\n0,0\n1,1\n", "acceleration", r"column 'time' holds time values but its unit is 'kg'"),
        ("time,a [g]\n0,0\n1,1\n", None, r"is in 'g', which cannot be applied here"),
    ],
)
def test_unknown_or_misfit_units_are_refused(tmp_path: Path, text: str, quantity: str | None, message: str) -> None:
    with pytest.raises(InputError, match=message):
        read_csv(write(tmp_path / "u.csv", text), quantity)


def test_comments_blank_lines_bom_and_quoted_headers(tmp_path: Path) -> None:
    p = tmp_path / "c.csv"
    p.write_bytes('\ufeff# a comment\n\n"time [s]","a, up [m/s2]"\n# another\n0,1\n0.5,2\n\n'.encode())
    table = read_csv(p, "acceleration")
    assert table.names == ("a, up",) and table.has_header
    np.testing.assert_array_equal(table.time, [0.0, 0.5])
    q = tmp_path / "bom.csv"
    q.write_bytes("\ufeff0,0\n0.01,100\n".encode())
    table = read_csv(q, "acceleration")
    assert not table.has_header and table.names == ("column 2",)
    np.testing.assert_array_equal(table.time, [0.0, 0.01])  # the BOM did not make the first row a header


def test_column_choice(tmp_path: Path) -> None:
    p = write(tmp_path / "m.csv", "t,ax,az [g]\n0,5,0\n0.01,6,1\n")
    assert read_csv(p, "acceleration", columns="az")["az"][1] == pytest.approx(GRAVITY)
    assert read_csv(p, "acceleration", columns="az [g]").names == ("az",)  # by the cell as written
    assert read_csv(p, "acceleration", columns={"floor": "ax"}).names == ("floor",)
    assert read_csv(p, "acceleration").names == ("ax", "az")
    with pytest.raises(InputError, match=r"has several signal columns \(ax, az \[g\]\); choose one by name"):
        read_csv(p, "acceleration", single=True)
    with pytest.raises(InputError, match=r"has no column 'ay'; its columns are ax, az \[g\]"):
        read_csv(p, "acceleration", columns="ay")
    with pytest.raises(InputError, match="'t' is the time column"):
        read_csv(p, "acceleration", columns="t")
    with pytest.raises(InputError, match="units given for 'ay', which is not a column"):
        read_csv(p, "acceleration", units={"ay": "g"})
    q = write(tmp_path / "n.csv", "0,1\n0.01,2\n")
    with pytest.raises(InputError, match="has no header row, so it has no column 'az'"):
        read_csv(q, "acceleration", columns="az")
    assert read_csv(q, "force", names=["lumbar"]).names == ("lumbar",)
    with pytest.raises(InputError, match="has no header row and 1 signal column; name it"):
        read_csv(q, "force", names=["a", "b"])
    r = write(tmp_path / "d.csv", "t,lumbar [kN],lumbar_N\n0,1,1\n0.01,2,2\n")
    with pytest.raises(InputError, match="has 2 columns named 'lumbar'"):
        read_csv(r, "force", columns="lumbar")
    with pytest.raises(InputError, match="has the column 'lumbar' twice"):
        read_csv(r, "force")


@pytest.mark.parametrize(
    "text, message",
    [
        ("t,a\n0,0\n0.01,abc\n", r"line 3: values must be numbers, got 'abc'"),
        ("0,0\n0.01,1,5\n", r"line 2: expected 2 columns, got 3"),
        ("0\n0.01\n", "needs a time column and a signal column"),
        ("t,a\n0,0\n0.02,1\n0.01,2\n", r"line 4: time must be strictly increasing, got 0.01 after 0.02 s"),
        ("t,a\n0,0\n0.01,nan\n", r"line 3: column 'a' must be a finite number, got nan"),
        ("", "is empty"),
        ("# only a comment\n\n", "is empty"),
        ("t,a\n", "has 0 data rows; at least 2 samples are needed"),
        ("t,a,t\n0,0,0\n1,1,1\n", "has the column name 't' twice in its header"),
    ],
)
def test_malformed_files(tmp_path: Path, text: str, message: str) -> None:
    with pytest.raises(InputError, match=message):
        read_csv(write(tmp_path / "bad.csv", text), "acceleration")


def test_missing_binary_and_folder_inputs(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"^input file .*nope.csv does not exist$"):
        read_csv(tmp_path / "nope.csv", "force")
    with pytest.raises(InputError, match="is not a file"):
        read_csv(tmp_path, "force")
    b = tmp_path / "b.csv"
    b.write_bytes(b"\xff\xfe\x00\x81")
    with pytest.raises(InputError, match="is not a UTF-8 text"):
        read_csv(b, "force", what="reference file")


def test_values_are_read_only_and_min_rows(tmp_path: Path) -> None:
    p = write(tmp_path / "in.csv", "t,f\n0,0\n1,1\n")
    table = read_csv(p, "force")
    with pytest.raises(ValueError):
        table["f"][0] = 3.0
    with pytest.raises(InputError, match="at least 3 samples"):
        read_csv(p, "force", min_rows=3, what="reference file")


def test_output_file_is_checked_before_work_and_written_atomically(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"^--out .*missing.*fitted.json: the folder .*missing does not exist$"):
        check_output_file(tmp_path / "missing" / "fitted.json", "--out")
    with pytest.raises(InputError, match="is a folder; give a file name"):
        check_output_file(tmp_path, "--out")
    p = write_text_atomic(tmp_path / "x.json", "{}\n")
    assert p.read_text() == "{}\n" and sorted(x.name for x in tmp_path.iterdir()) == ["x.json"]
