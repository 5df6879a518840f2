"""config/foxglove_layout.json: a Foxglove layout whose every topic and message path exists in the contract."""
from __future__ import annotations

import json
import re

import pytest

from rehab_robot import graph
from rehab_robot.bag.tf import TF_STATIC_TOPIC, TF_TOPIC
from rehab_robot.config import config_path, load_emg_muscles
from rehab_robot.core.dh import JOINT_NAMES, ExoGeometry
from rehab_robot.core.exo9_urdf import exo9_urdf

LAYOUT_FILE = config_path('foxglove_layout.json')
CONTRACT = {t.name: t for t in graph.TOPICS}
EXTRA_TOPICS = {TF_TOPIC, TF_STATIC_TOPIC}
EMG = load_emg_muscles()
#: How many elements the contract puts in each array a path may index.
ARRAY_SIZES = {
    (graph.SIM_HUMAN_POSE.name, 'poses'): len(graph.ARM_POSE_POINTS),
    (graph.HUMAN_ARM_POSE.name, 'poses'): len(graph.ARM_POSE_POINTS),
    (graph.EMG_ENVELOPE.name, 'data'): len(EMG.channels),
    (graph.EMG_TRIGGER.name, 'position'): len(EMG.movement_names),
    (graph.JOINT_STATES.name, 'position'): len(JOINT_NAMES),
    (graph.CONTROLLER_STATUS.name, 'status'): 1,
}
NUMERIC = {'double', 'float', 'octet', 'boolean', 'int8', 'uint8', 'int16', 'uint16', 'int32', 'uint32', 'int64',
           'uint64', 'byte', 'char'}
SEGMENT = re.compile(r'^(?P<name>[A-Za-z_]\w*)(\[(?P<index>\d+)\])?$')


@pytest.fixture(scope='module')
def layout():
    return json.loads(LAYOUT_FILE.read_text(encoding='utf8'))


def _mosaic_ids(node) -> list[str]:
    if isinstance(node, str):
        return [node]
    if node is None:
        return []
    return _mosaic_ids(node['first']) + _mosaic_ids(node['second'])


def _panel_ids(layout) -> list[str]:
    """Every panel the layout shows: the mosaic tree and, recursively, each Tab panel's tab layouts."""
    ids, queue = [], _mosaic_ids(layout['layout'])
    while queue:
        pid = queue.pop(0)
        ids.append(pid)
        if pid.startswith('Tab!'):
            for tab in layout['configById'][pid]['tabs']:
                queue.extend(_mosaic_ids(tab['layout']))
    return ids


def _paths(layout) -> list[tuple[str, str, bool]]:
    """(panel id, message path, must be numeric) of every message path a panel reads."""
    out = []
    for pid, cfg in layout['configById'].items():
        kind = pid.split('!')[0]
        if kind == 'Plot':
            out += [(pid, p['value'], True) for p in cfg['paths']]
            if 'xAxisPath' in cfg:
                out.append((pid, cfg['xAxisPath']['value'], True))
        elif kind == 'StateTransitions':
            out += [(pid, p['value'], False) for p in cfg['paths']]
    return out


def _topics(layout) -> list[str]:
    topics = [path.split('.', 1)[0] for _, path, _ in _paths(layout)]
    for pid, cfg in layout['configById'].items():
        if pid.startswith('RawMessages!'):
            topics.append(cfg['topicPath'].split('.', 1)[0])
        if pid.startswith('3D!'):
            topics += list(cfg.get('topics', {}))
    return topics


def _field_type(type_name: str, field: str) -> str:
    fields = graph.msg_class(type_name).get_fields_and_field_types()
    if field not in fields:
        raise AssertionError(f'{type_name} has no field {field!r} (fields: {", ".join(fields)})')
    return fields[field]


def _element(type_text: str) -> tuple[str, bool]:
    """(element type, is an array) of a rosidl field type ('sequence<geometry_msgs/Pose>', 'double[3]')."""
    m = re.fullmatch(r'sequence<([^,>]+)(,\s*\d+)?>', type_text) or re.fullmatch(r'(.+)\[\d+\]', type_text)
    return (m.group(1), True) if m else (type_text, False)


def _resolve(path: str) -> str:
    """The rosidl type at the end of a Foxglove message path, checking every field and index on the way."""
    topic, _, rest = path.partition('.')
    type_name = CONTRACT[topic].type_name
    current, first = type_name, True
    for segment in rest.split('.'):
        m = SEGMENT.match(segment)
        assert m, f'{path}: cannot read segment {segment!r}'
        element, is_array = _element(_field_type(current, m['name']))
        if m['index'] is not None:
            assert is_array, f'{path}: {m["name"]} is not an array'
            size = ARRAY_SIZES.get((topic, m['name'])) if first else None
            assert first and size is not None, f'{path}: no known size for {m["name"]} (add it to ARRAY_SIZES)'
            assert int(m['index']) < size, f'{path}: index {m["index"]} beyond the {size} elements of {m["name"]}'
        else:
            assert not is_array, f'{path}: {m["name"]} is an array and needs an index'
        current, first = ('/'.join((element.split('/')[0], 'msg', element.split('/')[1])) if '/' in element
                          else element), False
    return current


def test_layout_has_the_sections_foxglove_exports(layout):
    assert {'configById', 'layout', 'globalVariables', 'userNodes', 'playbackConfig'} <= set(layout)


def test_every_shown_panel_is_configured_and_every_configured_panel_is_shown(layout):
    shown = _panel_ids(layout)
    assert len(shown) == len(set(shown))
    assert set(shown) == set(layout['configById'])


def test_every_topic_is_a_contract_topic_or_tf(layout):
    unknown = sorted(set(_topics(layout)) - set(CONTRACT) - EXTRA_TOPICS)
    assert not unknown


def test_every_message_path_names_existing_fields_and_plots_numbers(layout):
    assert _paths(layout)
    for pid, path, numeric in _paths(layout):
        end = _resolve(path)
        assert not numeric or end in NUMERIC, f'{pid}: {path} ends in {end}, which a plot cannot draw'


def test_path_checker_catches_a_wrong_field_a_missing_index_and_an_index_too_far():
    with pytest.raises(AssertionError, match='no field'):
        _resolve(f'{graph.TASK_TARGET.name}.point.w')
    with pytest.raises(AssertionError, match='needs an index'):
        _resolve(f'{graph.SIM_HUMAN_POSE.name}.poses.position.x')
    with pytest.raises(AssertionError, match='beyond'):
        _resolve(f'{graph.EMG_ENVELOPE.name}.data[{len(EMG.channels)}]')


def test_three_d_panel_shows_the_robot_in_the_world_frame(layout):
    (cfg,) = [c for pid, c in layout['configById'].items() if pid.startswith('3D!')]
    assert cfg['followTf'] == graph.WORLD_FRAME
    assert cfg['topics'][graph.ROBOT_DESCRIPTION.name]['visible'] is True
    links = set(re.findall(r'<link name="([^"]+)"', exo9_urdf(ExoGeometry())))
    assert {key.removeprefix('frame:') for key in cfg['transforms']} <= links


def test_the_wrist_path_is_plotted_x_against_z_for_the_wrist_and_the_target(layout):
    wrist = graph.ARM_POSE_POINTS.index('wrist')
    pairs = {(c['xAxisPath']['value'], c['paths'][0]['value']) for c in layout['configById'].values()
             if c.get('xAxisVal') == 'custom'}
    assert pairs == {(f'{graph.SIM_HUMAN_POSE.name}.poses[{wrist}].position.x',
                      f'{graph.SIM_HUMAN_POSE.name}.poses[{wrist}].position.z'),
                     (f'{graph.TASK_TARGET.name}.point.x', f'{graph.TASK_TARGET.name}.point.z')}


@pytest.mark.parametrize('topic, field, names', [
    (graph.EMG_ENVELOPE.name, 'data', EMG.channels),
    (graph.EMG_TRIGGER.name, 'position', EMG.movement_names),
    (graph.JOINT_STATES.name, 'position', JOINT_NAMES),
])
def test_indexed_series_are_labelled_with_the_channel_they_read(layout, topic, field, names):
    series = [p for c in layout['configById'].values() for p in c.get('paths', [])
              if p['value'].startswith(f'{topic}.{field}[')]
    assert [p['value'] for p in series] == [f'{topic}.{field}[{k}]' for k in range(len(names))]
    assert [p['label'] for p in series] == list(names)


def test_every_force_sensor_has_its_x_and_y_force_plotted(layout):
    values = {p['value'] for c in layout['configById'].values() for p in c.get('paths', [])}
    for sensor in graph.FORCE_SENSORS:
        assert {f'{graph.force_topic(sensor)}.wrench.force.{a}' for a in 'xy'} <= values


def test_controller_status_is_shown_raw_and_as_state_transitions(layout):
    cfgs = layout['configById']
    assert any(pid.startswith('RawMessages!') and c['topicPath'] == graph.CONTROLLER_STATUS.name
               for pid, c in cfgs.items())
    assert any(p['value'].startswith(graph.CONTROLLER_STATUS.name + '.')
               for pid, c in cfgs.items() if pid.startswith('StateTransitions!') for p in c['paths'])
