"""Byte layout of a ROS 2 CDR message, from its ros2msg schema and one sample message.

Used by the columnar reader: when every message of a topic has the same record length and the
same values in every string/sequence length prefix, the byte offset of each leaf field is the
same in all of them, so a field can be gathered for a whole MCAP chunk with one numpy index
operation instead of decoding messages one by one (our choice for the 1 h / 1 kHz budget; the
seeds are silent on storage). CDR rules (XCDR1, as rmw_fastrtps/cyclonedds write them): 4-byte
encapsulation header; each primitive aligned to its size relative to the end of that header;
strings and unbounded/bounded sequences are a uint32 length then the elements; fixed arrays
have no length. Pure: no ROS imports.
"""
from __future__ import annotations

from dataclasses import dataclass
import re
import struct
from typing import Dict, List, Tuple

SEPARATOR = '=' * 80
PRIM = {  # ros2msg primitive -> (size in bytes, numpy dtype)
    'bool': (1, '<u1'), 'byte': (1, '<u1'), 'char': (1, '<u1'), 'uint8': (1, '<u1'), 'int8': (1, '<i1'),
    'int16': (2, '<i2'), 'uint16': (2, '<u2'), 'int32': (4, '<i4'), 'uint32': (4, '<u4'),
    'float32': (4, '<f4'), 'int64': (8, '<i8'), 'uint64': (8, '<u8'), 'float64': (8, '<f8'),
}
_ARRAY = re.compile(r'^(?P<base>[^\[]+)(\[(?P<bound><=)?(?P<n>\d*)\])?$')
HEADER = 'std' + '_msgs/Header'


class LayoutError(ValueError):
    """The schema cannot be parsed or the sample does not match it."""


@dataclass(frozen=True)
class Leaf:
    """One primitive value in a message: dotted path, byte offset in the CDR data, dtype or 'string'."""

    path: str
    offset: int
    dtype: str          # numpy dtype, or 'string'
    length: int = 0     # string length without the terminating NUL, bytes


@dataclass(frozen=True)
class Layout:
    """Leaves of one sample message plus the (offset, value) of every length prefix."""

    leaves: Tuple[Leaf, ...]
    prefixes: Tuple[Tuple[int, int], ...]
    size: int           # CDR data size of the sample, bytes


def parse_schema(type_name: str, text: str) -> Dict[str, List[Tuple[str, str]]]:
    """Split a ros2msg schema (root + ``MSG: pkg/Type`` blocks) into ``{pkg/Type: [(type, name)]}``."""
    root = _short(type_name)
    blocks: Dict[str, List[Tuple[str, str]]] = {}
    current, lines = root, []  # type: ignore[var-annotated]
    for raw in text.splitlines() + [SEPARATOR]:
        if raw.strip() == SEPARATOR:
            blocks[current] = _fields(lines, current.split('/')[0])
            current, lines = '', []
        elif raw.startswith('MSG: ') and not current:
            current = _short(raw[5:].strip())
        else:
            lines.append(raw)
    blocks.pop('', None)
    return blocks


def _short(type_name: str) -> str:
    parts = type_name.strip().split('/')
    return f'{parts[0]}/{parts[-1]}' if len(parts) >= 2 else type_name.strip()


def _fields(lines: List[str], pkg: str) -> List[Tuple[str, str]]:
    out = []
    for raw in lines:
        line = raw.split('#', 1)[0].strip()
        if not line:
            continue
        parts = line.split()
        if len(parts) < 2:
            raise LayoutError(f'cannot parse field line {raw!r}')
        ftype, name = parts[0], parts[1]
        if '=' in name or (len(parts) > 2 and parts[2].startswith('=')):
            continue  # constant
        m = _ARRAY.match(ftype)
        if m is None:
            raise LayoutError(f'cannot parse field type {ftype!r}')
        base = m.group('base')
        if base.startswith(('string<=', 'wstring<=')):
            base = base.split('<=')[0]
        if base not in PRIM and base not in ('string', 'wstring'):
            base = HEADER if base == 'Header' else (_short(base) if '/' in base else f'{pkg}/{base}')
        suffix = ftype[len(m.group('base')):]
        out.append((base + suffix, name))
    return out


class _Walker:
    def __init__(self, types: Dict[str, List[Tuple[str, str]]], data: bytes) -> None:
        self.types, self.data = types, data
        self.leaves: List[Leaf] = []
        self.prefixes: List[Tuple[int, int]] = []

    def align(self, pos: int, n: int) -> int:
        return 4 + ((pos - 4 + n - 1) // n) * n

    def u32(self, pos: int) -> int:
        if pos + 4 > len(self.data):
            raise LayoutError('sample message shorter than its schema')
        return struct.unpack_from('<I', self.data, pos)[0]

    def walk(self, type_name: str, pos: int, path: str) -> int:
        fields = self.types.get(type_name)
        if fields is None:
            raise LayoutError(f'type {type_name} is not defined in the schema')
        for ftype, name in fields:
            m = _ARRAY.match(ftype)
            assert m is not None
            base, n_fixed = m.group('base'), m.group('n')
            p = f'{path}{name}'
            if m.group(2) is None:
                pos = self.value(base, pos, p)
                continue
            if n_fixed and not m.group('bound'):
                count = int(n_fixed)
            else:
                pos = self.align(pos, 4)
                count = self.u32(pos)
                self.prefixes.append((pos, count))
                pos += 4
            for i in range(count):
                pos = self.value(base, pos, f'{p}[{i}]')
        return pos

    def value(self, base: str, pos: int, path: str) -> int:
        if base in PRIM:
            size, dtype = PRIM[base]
            pos = self.align(pos, size)
            if pos + size > len(self.data):
                raise LayoutError('sample message shorter than its schema')
            self.leaves.append(Leaf(path, pos, dtype))
            return pos + size
        if base == 'string':
            pos = self.align(pos, 4)
            n = self.u32(pos)
            self.prefixes.append((pos, n))
            self.leaves.append(Leaf(path, pos + 4, 'string', max(n - 1, 0)))
            return pos + 4 + n
        if base == 'wstring':
            raise LayoutError('wstring fields are not supported by the fast path')
        return self.walk(base, pos, path + '.')


def message_layout(type_name: str, schema_text: str, data: bytes) -> Layout:
    """Layout of one CDR message (``data`` includes the 4-byte encapsulation header).

    Raises:
        LayoutError: schema unparsable, unknown nested type, big-endian data or sample too short.
    """
    if len(data) < 4 or data[1] != 1:
        raise LayoutError('only little-endian plain CDR is supported by the fast path')
    types = parse_schema(type_name, schema_text)
    w = _Walker(types, data)
    end = w.walk(_short(type_name), 4, '')
    return Layout(tuple(w.leaves), tuple(w.prefixes), end)
