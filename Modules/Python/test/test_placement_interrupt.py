"""An exception of the progress callable (KeyboardInterrupt included) during the automatic placement stops the
placement there, not when it ends: the placement reports progress while it runs."""
import pytest

import smsm


def test_keyboard_interrupt_during_the_placement_stops_it(model, patient):
    calls = []

    def progress(fraction):
        calls.append(fraction)
        if len(calls) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        smsm.segment(model, patient, placement="auto", progress=progress)
    # The placement ends at progress 0.1: the second call came from within it, and the segmentation stopped there.
    assert len(calls) in (2, 3), calls
    assert calls[1] < 0.1, calls


def test_the_same_segmentation_without_the_interrupt_runs_to_its_end(model, patient):
    calls = []
    result = smsm.segment(model, patient, placement="auto", progress=calls.append)
    assert result.placement == "auto"
    assert calls[-1] == 1.0
    assert any(0.0 < c < 1.0 for c in calls)
