"""track at the edges: welds that are not a whole number of control periods long, closed loops
that diverge, and chains of 100 joints."""

from __future__ import annotations

from serialdyn.control import track
from serialdyn.motion.seamfile import parse_weld

DESIGN_SETTLING_RTOL = 0.05
"""The settling time of the run against the designed one (the loop's 5 % band, as in test_control)."""


def _line(length: float) -> object:
    return parse_weld(f'''
[seam]
type = "line"
start = [0.0, 0.1, 1.0]
end = [{length!r}, 0.1, 1.0]
[time]
law = "travel"
speed = 0.04
ramp_time = 0.1
''', "short.toml")


def test_a_weld_of_no_whole_number_of_periods_gets_its_designed_response():
    """20.1 mm at 40 mm/s: 602 periods of 1.0008 ms, not 1 ms; the sensor still reads every 5th tick."""
    result = track("ttr", _line(0.0201))
    assert result.t.size == 603 and abs(result.dt - 1e-3) > 1e-7
    design = result.designed_settling_time
    assert abs(result.settling_time() - design) <= DESIGN_SETTLING_RTOL * design
    assert "designed settling time" in result._repr_markdown_()
