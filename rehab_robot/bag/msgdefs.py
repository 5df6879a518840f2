"""Full message definitions ('ros2msg' text, as rosbag2 embeds them) and RIHS01 type hashes.

Read from the installed interface packages' ``share/<pkg>/msg/<Name>.msg`` and ``.json`` files (found
through the ament index, else under this interpreter's prefix, where the PyPI wheels put them),
falling back to rosbags' Jazzy typestore for a type whose files are missing. The text is the
top-level ``.msg`` followed by every nested type once, each after a line of 80 ``=`` and
``MSG: pkg/Name`` — the layout rosbag2, Foxglove, PlotJuggler and mcap-ros2-support parse.
"""
from __future__ import annotations

import functools
import json
import os
import re
import sys
from dataclasses import dataclass
from pathlib import Path

SEPARATOR = '=' * 80
PRIMITIVES = frozenset((
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16', 'int32', 'uint32',
    'int64', 'uint64', 'string', 'wstring'))


@dataclass(frozen=True, kw_only=True)
class MessageDefinition:
    """A type's full ros2msg text and its RIHS01 hash ('' when unknown)."""
    type_name: str      # 'pkg/msg/Name'
    text: str
    rihs01: str


def _share_dirs(package: str) -> list[Path]:
    dirs = []
    try:
        from ament_index_python.packages import get_package_share_directory
        dirs.append(Path(get_package_share_directory(package)))
    except Exception:  # noqa: BLE001 - not in the ament index (AMENT_PREFIX_PATH unset): try the prefix
        pass
    dirs.append(Path(sys.prefix) / 'share' / package)
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if prefix:
            dirs.append(Path(prefix) / 'share' / package)
    return dirs


def _interface_file(type_name: str, suffix: str) -> Path | None:
    pkg, kind, name = type_name.split('/')
    for share in _share_dirs(pkg):
        path = share / kind / f'{name}{suffix}'
        if path.is_file():
            return path
    return None


def _nested_types(text: str, package: str) -> list[str]:
    """Non-primitive field types of a .msg text, as 'pkg/msg/Name', in field order.

    Constants and defaults only ever have primitive types, so the field's type alone decides.
    """
    out = []
    for line in text.splitlines():
        words = line.split('#', 1)[0].split()
        if len(words) < 2:
            continue
        base = re.sub(r'\[.*\]$', '', words[0]).split('<=')[0]
        if base in PRIMITIVES:
            continue
        if '/' in base:
            pkg, name = base.split('/')[0], base.split('/')[-1]
        elif base == 'Header':
            pkg, name = 'std_msgs', 'Header'
        else:
            pkg, name = package, base
        out.append(f'{pkg}/msg/{name}')
    return out


#: .msg texts of interfaces whose packages have no wheel here (tf2_msgs), verbatim from their
#: source (ros2/geometry2, Jazzy), so the embedded definition is the one rosbag2 writes: this top
#: level followed by the installed nested .msg files. Their RIHS01 hashes come from rosbags.
VENDORED_MSG = {
    'tf2_msgs/msg/TFMessage': 'geometry_msgs/TransformStamped[] transforms\n',
}


def _local_text(type_name: str) -> str | None:
    path = _interface_file(type_name, '.msg')
    return VENDORED_MSG.get(type_name) if path is None else path.read_text()


def _local_hash(type_name: str) -> str:
    path = _interface_file(type_name, '.json')
    if path is None:
        return ''
    for entry in json.loads(path.read_text()).get('type_hashes', []):
        if entry.get('type_name') == type_name:
            return entry.get('hash_string', '')
    return ''


def _typestore():
    from rosbags.typesys import Stores, get_typestore
    return get_typestore(Stores.ROS2_JAZZY)


@functools.lru_cache(maxsize=None)
def message_definition(type_name: str) -> MessageDefinition:
    """The full definition of ``pkg/msg/Name``; raises LookupError if no source knows it."""
    top = _local_text(type_name)
    if top is None:
        try:
            store = _typestore()
            text, _ = store.generate_msgdef(type_name, ros_version=2)
            return MessageDefinition(type_name=type_name, text=text, rihs01=store.hash_rihs01(type_name))
        except Exception as exc:  # noqa: BLE001 - rosbags raises its own error types
            raise LookupError(f'no message definition for {type_name!r}: {exc}') from exc
    parts = [top.rstrip('\n') + '\n']
    seen = {type_name}
    queue = _nested_types(top, type_name.split('/')[0])
    while queue:
        nested = queue.pop(0)
        if nested in seen:
            continue
        seen.add(nested)
        text = _local_text(nested)
        if text is None:
            raise LookupError(f'{type_name}: nested type {nested} has no .msg file installed')
        parts.append(f'{SEPARATOR}\nMSG: {nested.replace("/msg/", "/")}\n{text.rstrip(chr(10))}\n')
        queue.extend(_nested_types(text, nested.split('/')[0]))
    rihs01 = _local_hash(type_name)
    if not rihs01 and type_name in VENDORED_MSG:
        rihs01 = _typestore().hash_rihs01(type_name)
    return MessageDefinition(type_name=type_name, text=''.join(parts), rihs01=rihs01)
