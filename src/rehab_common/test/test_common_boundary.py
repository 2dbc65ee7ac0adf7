"""Boundary checks: joints mapped by name, wrong sizes and non-finite values refused with a reason."""
import math

import pytest

from rehab_common.core.boundary import JointSampleMapper, first_non_finite, stamp_to_ns


def test_maps_by_name_not_index():
    mapper = JointSampleMapper(['knee', 'hip'])
    assert mapper.map(['hip', 'ankle', 'knee'], [1.0, 2.0, 3.0], [0.1, 0.2, 0.3]) is None
    assert list(mapper.position) == [3.0, 1.0] and list(mapper.velocity) == [0.3, 0.1]


@pytest.mark.parametrize('names, pos, vel, words', [
    (['knee'], [1.0, 2.0], [0.0], 'positions'),
    (['knee'], [1.0], [], 'velocities'),
    (['hip'], [1.0], [0.0], 'missing'),
    (['knee'], [math.nan], [0.0], 'non-finite'),
    (['knee'], [1.0], [math.inf], 'non-finite'),
])
def test_refuses_with_a_reason_and_keeps_the_last_good_sample(names, pos, vel, words):
    mapper = JointSampleMapper(['knee'])
    mapper.map(['knee'], [0.5], [0.0])
    reason = mapper.map(names, pos, vel)
    assert reason and words in reason
    assert mapper.position[0] == 0.5


def test_velocity_optional_and_config_rules():
    assert JointSampleMapper(['knee'], need_velocity=False).map(['knee'], [1.0], []) is None
    with pytest.raises(ValueError):
        JointSampleMapper([])
    with pytest.raises(ValueError):
        JointSampleMapper(['knee', 'knee'])


def test_helpers():
    assert first_non_finite([1.0, math.nan]) == 1 and first_non_finite([1.0]) is None
    assert stamp_to_ns(2, 5) == 2_000_000_005
