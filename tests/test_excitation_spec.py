"""The one excitation grammar (sbhm.excitation_spec): strings and tables to the same
excitation objects, relative files, the inverse, and one-sentence errors."""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import pytest

import sbhm
from sbhm import GRAVITY, InputError
from sbhm.excitation import HalfSine, PiecewiseAcceleration, Sine
from sbhm.excitation_spec import KINDS, ExcitationSpec, describe, parse, to_spec


def same(a: object, b: object) -> None:
    """The two excitations give the same base motion (exactly)."""
    assert type(a) is type(b)
    if isinstance(a, PiecewiseAcceleration):
        for name in ("t", "a", "s", "v", "u"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    else:
        assert a == b


@pytest.mark.parametrize(
    "spec, want",
    [
        ("upthrow", sbhm.upthrow()),
        ("upthrow:5", sbhm.upthrow(5.0)),  # the calibration's positional peak velocity
        ("upthrow:peak_velocity=7,rise_time=0.03", sbhm.upthrow(7.0, rise_time=0.03)),
        ("upthrow: peak_velocity = 7 , start=0.01,flight_time=0", sbhm.upthrow(7.0, flight_time=0.0, start=0.01)),
        ("halfsine:peak=100,duration=0.02", sbhm.half_sine(100.0, 0.02)),
        ("halfsine:peak=100,duration=0.02,start=0.005", sbhm.half_sine(100.0, 0.02, 0.005)),
        ("sine:amplitude=1.5,frequency=4", sbhm.sine(1.5, 4.0)),
        ("none", sbhm.no_motion()),
    ],
)
def test_spec_strings(spec: str, want: object) -> None:
    got = parse(spec)
    same(got.excitation, want)
    assert got.kind == spec.split(":")[0] and got.files == {}


@pytest.mark.parametrize(
    "table, spec",
    [
        ({"kind": "upthrow", "peak_velocity": 7, "rise_time": 0.03}, "upthrow:peak_velocity=7,rise_time=0.03"),
        ({"kind": "halfsine", "peak": 100, "duration": 0.02, "start": None}, "halfsine:peak=100,duration=0.02"),
        ({"kind": "sine", "frequency": 4, "amplitude": "1.5"}, "sine:amplitude=1.5,frequency=4"),
        ({"kind": "none"}, "none"),
    ],
)
def test_tables_parse_as_the_strings_do(table: dict, spec: str) -> None:  # type: ignore[type-arg]
    a, b = parse(table), parse(spec)
    same(a.excitation, b.excitation)
    assert a.to_spec() == spec == b.to_spec()
    same(parse(a.to_dict()).excitation, a.excitation)


def test_files_resolve_against_the_base_dir_and_read_header_units(tmp_path: Path) -> None:
    floor = tmp_path / "floor.csv"
    floor.write_text("time [ms],a [g]\n0,0\n10,1\n20,0\n100,0\n")
    got = parse("csv:floor.csv,quantity=acceleration", base_dir=tmp_path)
    same(got.excitation, sbhm.acceleration_record([0.0, 0.01, 0.02, 0.1], [0.0, GRAVITY, 0.0, 0.0]))
    assert got.files == {str(floor): hashlib.sha256(floor.read_bytes()).hexdigest()}
    assert got.to_spec() == "csv:floor.csv,quantity=acceleration"
    same(parse({"kind": "csv", "file": "floor.csv"}, base_dir=tmp_path).excitation, got.excitation)
    same(parse(f"csv:{floor}").excitation, got.excitation)  # an absolute path needs no base_dir
    vel = tmp_path / "v.csv"
    vel.write_text("t,v_mm_s,other\n0,0,1\n0.01,2000,1\n0.03,2000,1\n")
    table = parse("table:v.csv,column=v", base_dir=tmp_path)
    same(table.excitation, sbhm.velocity_table([0.0, 0.01, 0.03], [0.0, 2.0, 2.0]))
    plain = tmp_path / "plain.csv"
    plain.write_text("t,d\n0,0\n0.01,5\n0.02,0\n")
    same(parse("csv:plain.csv,quantity=displacement,unit=mm", base_dir=tmp_path).excitation,
         sbhm.displacement_record([0.0, 0.01, 0.02], [0.0, 0.005, 0.0]))


@pytest.mark.parametrize(
    "spec, message",
    [
        ("shake", r"unknown kind 'shake'; use one of upthrow, halfsine, sine, table, csv, none$"),
        ("upthrow:speed=5", r"unknown key 'speed' for upthrow; use peak_velocity, rise_time, flight_time, stop_time, restitution, start$"),
        ("upthrow:peak_velocity=fast", r"peak_velocity \[m/s\] must be a number, got 'fast'$"),
        ("upthrow:peak_velocity=inf", r"peak_velocity \[m/s\] must be finite"),
        ("upthrow:peak_velocity=-1", r"peak_velocity \[m/s\] must be > 0, got -1$"),
        ("upthrow:5,6", r"'6' must be KEY=VALUE"),
        ("upthrow:peak_velocity=1,peak_velocity=2", "peak_velocity is given twice"),
        ("halfsine:peak=3", r"halfsine needs duration= \(halfsine:peak=A,duration=T\[,start=S\]\)$"),
        ("halfsine:100,0.02", r"'100' must be KEY=VALUE"),
        ("sine:amplitude=1", "sine needs frequency="),
        ("none:3", "'none' takes no arguments"),
        ("csv", "csv needs file="),
        ("csv:missing.csv", r"base-motion file .*missing.csv does not exist$"),
        ("csv:floor.csv,quantity=jerk", r"quantity must be one of acceleration, velocity, displacement, got 'jerk'$"),
        ("csv:floor.csv,unit=kN", r"column 'a': the header says 'g' but unit= says 'kN'$"),
        ("table:floor.csv", r"column 'a' holds velocity values but its unit is 'g'"),
        ({"peak": 3}, "has no kind; give kind = one of upthrow"),
        ({"kind": "jolt"}, r"kind must be one of upthrow, .* got 'jolt'$"),
        ({"kind": "upthrow", "peak_velocity": True}, "peak_velocity .* must be a number, got True"),
        ({"kind": "csv", "file": 3}, "file must be a non-empty text, got 3"),
        (7, "must be a spec string"),
    ],
)
def test_bad_specs_are_one_sentence_naming_the_key(tmp_path: Path, spec: object, message: str) -> None:
    (tmp_path / "floor.csv").write_text("time [ms],a [g]\n0,0\n10,1\n")
    with pytest.raises(InputError, match=message) as info:
        parse(spec, base_dir=tmp_path, what="--excitation")  # type: ignore[arg-type]
    assert str(info.value).startswith("--excitation ") and "\n" not in str(info.value)


def test_to_spec_recovers_built_excitations_exactly() -> None:
    for exc in (sbhm.upthrow(), sbhm.upthrow(7.0, rise_time=0.03), sbhm.upthrow(3.3, 0.011, 0.0, 0.004, 0.55, start=0.02),
                sbhm.upthrow(5.0, start=0.01), sbhm.half_sine(150.0, 0.008, start=0.003), sbhm.sine(3.0, 7.5), sbhm.no_motion()):
        spec = to_spec(exc)
        same(parse(spec).excitation, exc)
    assert to_spec(sbhm.upthrow(7.0, rise_time=0.03)) == "upthrow:peak_velocity=7,rise_time=0.03"
    assert to_spec(sbhm.half_sine(100.0, 0.02)) == "halfsine:peak=100,duration=0.02"
    with pytest.raises(InputError, match="cannot be written as a spec"):
        to_spec(sbhm.acceleration_record([0.0, 0.01], [0.0, 1.0]))


def test_every_kind_round_trips_through_its_spec(tmp_path: Path) -> None:
    (tmp_path / "r.csv").write_text("t,x\n0,0\n0.01,1\n0.02,0\n")
    specs = {"upthrow": "upthrow:peak_velocity=6.5,restitution=0.1", "halfsine": "halfsine:peak=90,duration=0.01,start=0.002",
             "sine": "sine:amplitude=2,frequency=3.25", "table": "table:r.csv", "csv": "csv:r.csv,quantity=velocity,column=x",
             "none": "none"}
    assert set(specs) == set(KINDS)
    for kind, spec in specs.items():
        got = parse(spec, base_dir=tmp_path)
        assert isinstance(got, ExcitationSpec) and got.kind == kind and got.to_spec() == spec
        same(parse(got.to_spec(), base_dir=tmp_path).excitation, got.excitation)
        same(parse(got.to_dict(), base_dir=tmp_path).excitation, got.excitation)


def test_describe_records_what_was_run(tmp_path: Path) -> None:
    d = describe(sbhm.upthrow(5.0))
    assert d["label"] == "upthrow 5 m/s" and d["spec"] == "upthrow:peak_velocity=5" and d["kind"] == "piecewise_acceleration"
    assert d["t_s"] == sbhm.upthrow(5.0).t.tolist()
    h = describe(sbhm.half_sine(100.0, 0.02))
    assert h["kind"] == "half_sine" and h["peak_m_s2"] == 100.0 and h["spec"] == "halfsine:peak=100,duration=0.02"
    assert describe(sbhm.sine(1.0, 2.0))["frequency_hz"] == 2.0
    (tmp_path / "r.csv").write_text("t,x\n0,0\n0.01,1\n0.02,0\n")
    got = parse("csv:r.csv", base_dir=tmp_path).describe()
    assert got["spec"] == "csv:r.csv" and list(got["files"]) == [str(tmp_path / "r.csv")]
    assert describe(sbhm.acceleration_record([0.0, 0.01], [0.0, 1.0]))["spec"] is None
    assert isinstance(parse("halfsine:peak=1,duration=1").excitation, HalfSine)
    assert isinstance(parse("sine:amplitude=1,frequency=1").excitation, Sine)
