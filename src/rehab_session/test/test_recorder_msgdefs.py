"""Pure tests of core.msgdefs: the rosbag2 ros2msg schema text."""

from pathlib import Path
import re
import subprocess
import sys

from mcap_ros2._dynamic import generate_dynamic
import pytest
from rosbags.typesys import get_types_from_msg

from rehab_session.core.msgdefs import SEPARATOR, MsgDefError, build_definition, field_dependencies, split_type

PREFIX = [Path(sys.prefix)]
SHARE = Path(sys.prefix) / 'share'


def test_jointstate_contains_header_and_time_once():
    text = build_definition('sensor_msgs/msg/JointState', PREFIX)
    root = (SHARE / 'sensor_msgs/msg/JointState.msg').read_text()
    assert text.startswith(root.rstrip('\n'))
    blocks = text.split(SEPARATOR + '\n')
    assert [b.splitlines()[0] for b in blocks[1:]] == ['MSG: std_msgs/Header', 'MSG: builtin_interfaces/Time']
    assert (SHARE / 'std_msgs/msg/Header.msg').read_text().strip() in blocks[1]
    assert 'int32 sec' in blocks[2] and 'uint32 nanosec' in blocks[2]
    assert len(SEPARATOR) == 80 and set(SEPARATOR) == {'='}


def test_dependencies_deduplicated_and_constants_skipped():
    text = build_definition('diagnostic_msgs/msg/DiagnosticArray', PREFIX)
    names = [ln for ln in text.splitlines() if ln.startswith('MSG: ')]
    assert names == ['MSG: std_msgs/Header', 'MSG: builtin_interfaces/Time',
                     'MSG: diagnostic_msgs/DiagnosticStatus', 'MSG: diagnostic_msgs/KeyValue']
    status = (SHARE / 'diagnostic_msgs/msg/DiagnosticStatus.msg').read_text()
    assert field_dependencies(status, 'diagnostic_msgs') == ['diagnostic_msgs/KeyValue']
    assert field_dependencies('Header h\nPoint[] p # c\nint8 A=1\nstring<=5 s', 'geometry_msgs') == \
        ['std_msgs/Header', 'geometry_msgs/Point']


@pytest.mark.parametrize('type_name', ['sensor_msgs/msg/JointState', 'geometry_msgs/msg/WrenchStamped',
                                       'diagnostic_msgs/msg/DiagnosticArray'])
def test_definition_parses_in_mcap_ros2_and_rosbags(type_name):
    text = build_definition(type_name, PREFIX)
    assert type_name in generate_dynamic(type_name, text)
    types = get_types_from_msg(text, type_name)
    assert type_name in types


def test_missing_type_and_bad_name():
    with pytest.raises(MsgDefError):
        build_definition('sensor_msgs/msg/NoSuchType', PREFIX)
    with pytest.raises(MsgDefError):
        split_type('JointState')
    assert split_type('a/msg/B') == ('a', 'B') == split_type('a/B')


def test_core_imports_without_rclpy():
    code = ("import sys; sys.modules['rclpy'] = None\n"
            "import rehab_session.core.bag_writer, rehab_session.core.bag_reader, "
            "rehab_session.core.recovery, rehab_session.core.recorder, rehab_session.core.msgdefs\n")
    pkg = Path(__file__).resolve().parents[1]
    r = subprocess.run([sys.executable, '-c', code], env={'PYTHONPATH': str(pkg)}, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    core = (pkg / 'rehab_session' / 'core')
    for f in core.glob('*.py'):
        src = f.read_text()
        assert not re.search(r'^\s*(from|import)\s+(rclpy|\w+_msgs)', src, re.M), f
        assert 'time.time' not in src and 'sleep(' not in src, f
