"""--set parsing: typed by the node's parameter table, refused with a reason when wrong."""
import pytest

from rehab_scenarios.overrides import OverrideError, merged_parameters, parse_overrides, parse_value
from rehab_scenarios.scenarios import KNEE_ASSIST


def test_public_parameter_names_of_knee_assist_are_accepted_and_typed():
    items = ['knee_sim:human.frequency_hz=1', 'knee_sim:human.amplitude_rad=0.35',
             'knee_sim:human.step_time_s=40', 'knee_sim:human.frequency_after_step_hz=0.5',
             'adaptive_oscillator:initial_frequency_rad_s=7', 'adaptive_oscillator:epsilon=1',
             'knee_assistance:mode=transparent', 'knee_assistance:assist_gain=0.3']
    params = merged_parameters(KNEE_ASSIST, parse_overrides(items, KNEE_ASSIST))
    frequency = params['knee_sim']['human.frequency_hz']
    assert frequency == 1.0 and isinstance(frequency, float)
    assert params['knee_assistance']['mode'] == 'transparent'
    assert params['adaptive_oscillator']['epsilon'] == 1.0
    assert params['knee_sim']['lockstep'] is True        # scenario defaults survive


@pytest.mark.parametrize('item, words', [
    ('knee_sim:human.frequency_hz=99', 'maximum'),
    ('knee_assistance:mode=turbo', 'one of'),
    ('knee_sim:no_such=1', 'no parameter'),
    ('nobody:x=1', 'no node'),
    ('knee_sim=1', 'NODE:PARAM=VALUE'),
    ('knee_sim:lockstep=3', 'expected a bool'),
])
def test_bad_overrides_are_refused_with_the_reason(item, words):
    with pytest.raises(OverrideError, match=words):
        parse_overrides([item], KNEE_ASSIST)


def test_parse_value():
    assert parse_value('true') is True and parse_value('3') == 3 and parse_value('0.5') == 0.5
    assert parse_value('assist') == 'assist'
