"""Thermo rows and error lines of a LIGGGHTS log."""

from cathode_dem.simulate import liggghts_log
from cathode_dem.simulate.deck import THERMO_COLUMNS


def test_segment_thermo_merges_the_blocks_of_a_run_that_stops_every_interval():
    """``run N upto every M`` prints a block per stop, each starting on the row the last
    one ended on: one row per step, in order."""
    header = "Step Time Atoms KinEng " + " ".join(c[2:] for c in THERMO_COLUMNS[4:-1]) + " CPU"

    def row(step, value):
        return " ".join([str(step)] + [str(value)] * (len(THERMO_COLUMNS) - 1))

    text = "\n".join(
        [
            "LIGGGHTS",
            header,
            row(100, 0),
            row(200, 1.5),
            "Loop time of 1",
            "  12 settings made for type",
            header,
            row(200, 1.5),
            row(300, 2.5),
            "Loop time of 2 on 1 procs",
            "System init",
        ]
    )
    rows = liggghts_log.segment_thermo(text)
    assert [r["step"] for r in rows] == [100, 200, 300]
    assert rows[2]["v_out_am"] == 2.5
    counters = liggghts_log.segment_counters(rows)
    assert (counters["step_start"], counters["step_end"]) == (100, 300)


def test_liggghts_error_lines_are_collected():
    errors = liggghts_log.liggghts_errors(
        "x\nERROR: Lost atoms (foo.cpp:1)\n", "ERROR: Lost atoms (foo.cpp:1)"
    )
    assert errors == ["ERROR: Lost atoms (foo.cpp:1)"]
