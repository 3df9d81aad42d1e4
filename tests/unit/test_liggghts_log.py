"""Thermo rows and error lines of a LIGGGHTS log."""

from cathode_dem.simulate import liggghts_log
from cathode_dem.simulate.deck import THERMO_COLUMNS


def test_segment_thermo_takes_the_last_run_block():
    header = "Step Time Atoms KinEng " + " ".join(c[2:] for c in THERMO_COLUMNS[4:-1]) + " CPU"
    row0 = " ".join(["100"] + ["0"] * (len(THERMO_COLUMNS) - 1))
    row1 = " ".join(["200"] + ["1.5"] * (len(THERMO_COLUMNS) - 1))
    text = "\n".join(
        [
            "LIGGGHTS",
            header,
            "0 " + row0[4:],
            "Loop time of 1",
            header,
            row0,
            row1,
            "Loop time of 2 on 1 procs",
            "System init",
        ]
    )
    rows = liggghts_log.segment_thermo(text)
    assert [r["step"] for r in rows] == [100, 200]
    assert rows[1]["v_out_am"] == 1.5


def test_segment_counters_average_the_die_force_after_the_first_row():
    def row(step: int, die_fz: float) -> dict:
        values = dict.fromkeys(THERMO_COLUMNS, 0.0)
        return values | {"step": step, "atoms": 10.0, "v_die_fz": die_fz}

    rows = [row(0, -100.0), row(10, -2.0), row(20, -4.0)]
    # the paste pushes the die down (negative z force): a positive axial force
    assert liggghts_log.segment_counters(rows)["die_axial_force"] == 3.0


def test_liggghts_error_lines_are_collected():
    errors = liggghts_log.liggghts_errors(
        "x\nERROR: Lost atoms (foo.cpp:1)\n", "ERROR: Lost atoms (foo.cpp:1)"
    )
    assert errors == ["ERROR: Lost atoms (foo.cpp:1)"]
