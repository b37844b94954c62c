"""The convergence study's settings parse as steps and iterations."""
import pytest

from unidiffgrasp.bench.convergence import DEFAULT_SETTINGS, parse_settings


def test_settings_are_exact_fractions_or_decimals_with_iterations():
    assert parse_settings("1/500:100,0.001:50") == [("1/500", 0.002, 100), ("0.001", 0.001, 50)]
    steps = [s for _, s, _ in parse_settings(DEFAULT_SETTINGS)]
    assert steps[0] == pytest.approx(1 / 240) and min(steps) == pytest.approx(1e-3)


def test_a_setting_without_iterations_is_an_error():
    with pytest.raises(ValueError):
        parse_settings("1/500")
