"""The motion-search signal the cell paces by: on from the first search to the end of the last."""
import pytest

from agile_cell.actions.interfaces.search_signal import MotionSearchSignal


def test_the_signal_is_on_while_a_search_runs_and_off_after_it_even_when_it_fails():
    published = []
    signal = MotionSearchSignal(published.append)
    with signal.searching():
        assert signal.on and published == [True]
    assert not signal.on and published == [True, False]
    with pytest.raises(ValueError):
        with signal.searching():
            raise ValueError("no motion")
    assert not signal.on and published == [True, False, True, False]


def test_overlapping_searches_give_one_on_and_one_off():
    published = []
    signal = MotionSearchSignal(published.append)
    with signal.searching():
        with signal.searching():
            pass
        assert signal.on
    assert published == [True, False]
