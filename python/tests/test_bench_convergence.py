"""The convergence study's settings parse as steps, iterations and, optionally, the lift's waypoint step."""
import pytest

from pathlib import Path

from unidiffgrasp.bench.convergence import DEFAULT_SETTINGS, Setting, changed, parse_settings


def test_settings_are_exact_fractions_or_decimals_with_iterations():
    assert parse_settings("1/500:100,0.001:50") == [Setting("1/500", 0.002, 100, None), Setting("0.001", 0.001, 50, None)]
    steps = [s.time_step for s in parse_settings(DEFAULT_SETTINGS)]
    assert steps[0] == pytest.approx(1 / 240) and min(steps) == pytest.approx(1e-3)


def test_a_lift_step_becomes_the_simulators_flag():
    one_move, waypoints = parse_settings("1/500:100:0,1/500:100:0.01")
    assert one_move.lift_step == 0.0 and waypoints.lift_step == 0.01
    assert waypoints.flags()[-2:] == ("--lift-step", "0.01")
    assert "--lift-step" not in parse_settings("1/500:100")[0].flags()


@pytest.mark.parametrize("bad", ["1/500", "1/500:100:0:1"])
def test_a_setting_without_iterations_or_with_extra_fields_is_an_error(bad):
    with pytest.raises(ValueError):
        parse_settings(bad)


def test_trials_that_came_out_otherwise_are_counted_per_category_and_method():
    a, b, c = Path("keep/laptop_000"), Path("keep/laptop_001"), Path("keep/pot_000")
    first = {("part-guided", a): True, ("part-guided", b): False, ("part-guided", c): True}
    now = {("part-guided", a): False, ("part-guided", b): False, ("part-guided", c): True}
    by_category = changed(first, now, lambda d: d.name.rsplit("_", 1)[0])
    assert by_category == {("laptop", "part-guided"): 1}
    assert changed(first, first, lambda d: "") == {}
