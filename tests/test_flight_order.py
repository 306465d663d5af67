"""The loop's outcome does not depend on the order of the flights in a file.

A joint fit's floating point does (the QR's rounding, the damping its flights share): the same two
flights reversed ended 1e-6 apart in rms before the loop took them in name order
(:func:`frisbee_gym.identify.data.in_name_order`), and on the real drives in another basin
(docs/identify.md, "Outcomes that do not hang on round-off"). In name order the two runs are one
computation, so they agree to the last bit.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from frisbee_gym.identify.data import FlightSet, in_name_order
from frisbee_gym.identify.select import identify
from frisbee_gym.identify.synth import THESIS_LIKE, make_flights


@pytest.fixture(scope="module")
def two_flights() -> FlightSet:
    data, _ = make_flights(THESIS_LIKE[:2], noise_m=0.002, seed=3, rate_hz=50, t_max=1.0)
    return data


def _named(data: FlightSet, names: list[str]) -> FlightSet:
    flights = tuple(replace(data.flights[i % data.n_flights], name=n) for i, n in enumerate(names))
    masks = tuple(np.arange(len(f.t)) == k for k, f in enumerate(flights))  # flight k's sample k flagged
    return replace(data, flights=flights, outliers=masks)


def test_names_sort_with_their_numbers_and_masks_follow(two_flights):
    data = _named(two_flights, ["throw10", "throw2", "a"])
    got = in_name_order(data)
    assert got.names == ["a", "throw2", "throw10"]
    for f, m in zip(got.flights, got.outliers, strict=True):  # each mask still flags its own flight's sample
        k = data.names.index(f.name)
        assert m[k] and m.sum() == 1


def test_a_set_in_order_is_returned_as_it_is(two_flights):
    assert in_name_order(two_flights) is two_flights


def test_equal_names_keep_their_order(two_flights):
    data = _named(two_flights, ["b", "a", "b"])
    got = in_name_order(data)
    assert got.names == ["a", "b", "b"]
    assert got.flights[1] is data.flights[0] and got.flights[2] is data.flights[2]


def test_the_flights_reversed_give_the_same_fit_to_the_last_bit(two_flights):
    ahead = identify(two_flights, "hummel-long", effects=())
    back = identify(replace(two_flights, flights=two_flights.flights[::-1]), "hummel-long", effects=())
    assert back.data.names == ahead.data.names == ["s1", "s2"]
    assert back.after.rms_m == ahead.after.rms_m
    assert back.after.coefficients == ahead.after.coefficients
    np.testing.assert_array_equal(back.after.initial_thesis, ahead.after.initial_thesis)
