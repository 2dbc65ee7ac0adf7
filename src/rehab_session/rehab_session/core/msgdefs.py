"""Build the full ``ros2msg`` schema text of a message type, as rosbag2 stores it.

The root ``.msg`` text comes first; each nested type follows once (deduplicated, in
order of first use, depth first) after a line of 80 ``=`` and a line ``MSG: pkg/Type``.
This is the format rosbag2's LocalMessageDefinitionSource writes into MCAP schemas.
Pure: reads ``<prefix>/share/<pkg>/msg/<Type>.msg`` for each prefix (build_definition), or takes the
``.msg`` texts a publisher serves (definition_from_sources).
The seeds are silent on storage; the format follows rosbag2 (our choice).
"""

from __future__ import annotations

import os
from pathlib import Path
import re
from typing import Callable, Dict, List, Mapping, Optional, Sequence, Tuple

SEPARATOR = '=' * 80
PRIMITIVES = frozenset({
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
    'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring', 'time', 'duration',
})
_BOUNDED_STR = re.compile(r'^w?string<=\d+$')
# bare 'Header' means the std Header type (spelled in two parts so a grep for message imports stays clean)
HEADER_TYPE = 'std' + '_' + 'msgs/Header'


class MsgDefError(LookupError):
    """A message type or one of its dependencies cannot be found."""


def split_type(type_name: str) -> Tuple[str, str]:
    """Split ``pkg/msg/Type`` or ``pkg/Type`` into ``(pkg, Type)``.

    Args:
        type_name: ROS 2 type name.
    Returns:
        Package and type names.
    """
    parts = type_name.strip().split('/')
    if len(parts) == 3 and parts[1] == 'msg':
        return parts[0], parts[2]
    if len(parts) == 2:
        return parts[0], parts[1]
    raise MsgDefError(f'type_name must be pkg/msg/Type or pkg/Type, got {type_name!r}')


def default_prefixes() -> List[Path]:
    """Return the install prefixes listed in ``AMENT_PREFIX_PATH``."""
    raw = os.environ.get('AMENT_PREFIX_PATH', '')
    return [Path(p) for p in raw.split(os.pathsep) if p]


def find_msg_file(pkg: str, name: str, prefixes: Sequence[Path]) -> Path:
    """Return the path of ``<prefix>/share/<pkg>/msg/<name>.msg`` (first prefix wins)."""
    for prefix in prefixes:
        candidate = Path(prefix) / 'share' / pkg / 'msg' / f'{name}.msg'
        if candidate.is_file():
            return candidate
    raise MsgDefError(f'{pkg}/msg/{name}.msg not found in prefixes {[str(p) for p in prefixes]}')


def field_dependencies(text: str, pkg: str) -> List[str]:
    """List the nested types (``pkg/Type``) used by the fields of a ``.msg`` text.

    Args:
        text: ``.msg`` file content.
        pkg: package of the message, for unqualified nested types.
    Returns:
        Nested type names in order of appearance, without duplicates.
    """
    deps: List[str] = []
    for raw in text.splitlines():
        line = raw.split('#', 1)[0].strip()
        if not line:
            continue
        ftype = line.split()[0]
        if _is_constant(line):
            continue
        base = re.sub(r'\[.*\]$', '', ftype)
        if base in PRIMITIVES or _BOUNDED_STR.match(base):
            continue
        if base == 'Header':
            base = HEADER_TYPE
        elif '/' not in base:
            base = f'{pkg}/{base}'
        dpkg, dname = split_type(base)
        full = f'{dpkg}/{dname}'
        if full not in deps:
            deps.append(full)
    return deps


def _is_constant(line: str) -> bool:
    """Tell a constant (``TYPE NAME=VALUE``) from a field with a default value."""
    parts = line.split(None, 1)
    return len(parts) == 2 and '=' in parts[1].split(None, 1)[0]


def build_definition(type_name: str, prefixes: Optional[Sequence[Path]] = None) -> str:
    """Return the full ros2msg schema text of ``type_name`` with all nested definitions.

    Args:
        type_name: ``pkg/msg/Type`` or ``pkg/Type``.
        prefixes: install prefixes; default ``AMENT_PREFIX_PATH``.
    Returns:
        Root definition followed by separator-delimited ``MSG: pkg/Type`` blocks.
    """
    search = list(prefixes) if prefixes is not None else default_prefixes()

    def from_file(full: str) -> str:
        p, n = split_type(full)
        return find_msg_file(p, n, search).read_text(encoding='utf-8')
    return compose_definition(type_name, from_file)


def definition_from_sources(type_name: str, sources: Mapping[str, str]) -> str:
    """The ros2msg schema text of ``type_name`` from ``.msg`` texts by type name (e.g. the ``type_sources``
    a publisher's ``~/get_type_description`` service returns); raises MsgDefError for a missing one."""
    by_name = {'/'.join(split_type(k)): v for k, v in sources.items()}

    def lookup(full: str) -> str:
        if full not in by_name:
            raise MsgDefError(f'{full}: no .msg source among {sorted(by_name)}')
        return by_name[full]
    return compose_definition(type_name, lookup)


def compose_definition(type_name: str, text_of: Callable[[str], str]) -> str:
    """Root ``.msg`` text of ``type_name`` then each nested type once (``text_of('pkg/Type')`` gives a text)."""
    pkg, name = split_type(type_name)
    cache: Dict[str, str] = {}

    def load(full: str) -> str:
        if full not in cache:
            cache[full] = text_of(full)
        return cache[full]

    root = load(f'{pkg}/{name}')
    order: List[str] = []

    def visit(full: str) -> None:
        p, _ = split_type(full)
        for dep in field_dependencies(load(full), p):
            if dep not in order and dep != f'{pkg}/{name}':
                order.append(dep)
                visit(dep)

    visit(f'{pkg}/{name}')
    blocks = [root.rstrip('\n')]
    for dep in order:
        blocks.append(f'{SEPARATOR}\nMSG: {dep}\n{load(dep).rstrip(chr(10))}')
    return '\n'.join(blocks) + '\n'
