"""message_definition: the full ros2msg text of every contract type, parseable by rosbags."""
from __future__ import annotations

import pytest
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from rehab_robot import graph
from rehab_robot.bag.msgdefs import SEPARATOR, message_definition

TYPES = sorted({t.type_name for t in graph.TOPICS})


@pytest.mark.parametrize('type_name', TYPES)
def test_definition_parses_to_the_same_fields_as_rosbags_jazzy(type_name):
    store = get_typestore(Stores.ROS2_JAZZY)
    text = message_definition(type_name).text
    parts = text.split(SEPARATOR + '\n')
    types = get_types_from_msg(parts[0], type_name)
    for part in parts[1:]:
        header, body = part.split('\n', 1)
        pkg, name = header.removeprefix('MSG: ').split('/')
        types.update(get_types_from_msg(body, f'{pkg}/msg/{name}'))
    for name, (consts, fields) in types.items():
        assert [f[0] for f in fields] == [f[0] for f in store.fielddefs[name][1]], name


@pytest.mark.parametrize('type_name', TYPES)
def test_hash_is_the_installed_rihs01(type_name):
    assert message_definition(type_name).rihs01 == get_typestore(Stores.ROS2_JAZZY).hash_rihs01(type_name)


def test_each_nested_type_appears_once():
    text = message_definition('geometry_msgs/msg/PoseArray').text
    assert text.count('MSG: std_msgs/Header') == 1 and text.count('MSG: builtin_interfaces/Time') == 1


def test_unknown_type_is_a_lookup_error():
    with pytest.raises(LookupError):
        message_definition('nope_msgs/msg/Nothing')


def test_vendored_tf_message_parses_like_rosbags_and_carries_the_jazzy_hash():
    store = get_typestore(Stores.ROS2_JAZZY)
    definition = message_definition('tf2_msgs/msg/TFMessage')
    parts = definition.text.split(SEPARATOR + '\n')
    assert parts[0] == 'geometry_msgs/TransformStamped[] transforms\n'
    assert parts[1].startswith('MSG: geometry_msgs/TransformStamped\n# This expresses a transform')  # installed file
    assert definition.text.count('MSG: geometry_msgs/Quaternion') == 1
    assert definition.rihs01 == store.hash_rihs01('tf2_msgs/msg/TFMessage')
