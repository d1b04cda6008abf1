"""A protobuf decoder of the tests' own, driven by a FileDescriptorSet (descriptor.proto's field numbers):
what the Foxglove tests decode the bridge's and the MCAP file's messages with, independently of the
SDK that encoded them. Strict: every field must be declared in the schema, with its declared wire
type."""

from __future__ import annotations

import struct
from typing import Any

_VARINT_TYPES = {3, 4, 5, 8, 13, 14, 17, 18}  # int64 uint64 int32 bool uint32 enum sint32 sint64
_FIXED64_TYPES = {1: "<d", 6: "<Q", 16: "<q"}  # double fixed64 sfixed64
_FIXED32_TYPES = {2: "<f", 7: "<I", 15: "<i"}  # float fixed32 sfixed32
_WIRE_OF = {**dict.fromkeys(_VARINT_TYPES, 0), **dict.fromkeys(_FIXED64_TYPES, 1), **dict.fromkeys(_FIXED32_TYPES, 5)}
_WIRE_OF.update({9: 2, 11: 2, 12: 2})  # string, message, bytes


def _varint(buf: bytes, i: int) -> tuple[int, int]:
    value = shift = 0
    while True:
        b = buf[i]
        i += 1
        value |= (b & 0x7F) << shift
        shift += 7
        if not b & 0x80:
            return value, i


def _fields(buf: bytes):
    """(number, wire type, raw value) of each field of a protobuf message; ValueError if it is cut."""
    i = 0
    while i < len(buf):
        key, i = _varint(buf, i)
        number, wire = key >> 3, key & 7
        if wire == 0:
            value, i = _varint(buf, i)
        elif wire == 1:
            value, i = buf[i : i + 8], i + 8
        elif wire == 2:
            n, i = _varint(buf, i)
            value, i = buf[i : i + n], i + n
        elif wire == 5:
            value, i = buf[i : i + 4], i + 4
        else:
            raise ValueError(f"field {number}: wire type {wire}")
        if i > len(buf):
            raise ValueError(f"field {number}: runs past the end of the message")
        yield number, wire, value


def message_types(file_descriptor_set: bytes) -> dict[str, dict[int, tuple[str, int, str, bool]]]:
    """Full message name -> {field number: (name, type, type name, repeated)} of every message (nested ones
    too) of a FileDescriptorSet."""
    out: dict[str, dict[int, tuple[str, int, str, bool]]] = {}

    def message(prefix: str, buf: bytes) -> None:
        name, fields, nested = "", {}, []
        for n, _, v in _fields(buf):
            if n == 1:
                name = v.decode()
            elif n == 2:
                f = {k: val for k, _, val in _fields(v)}
                fields[f[3]] = (f[1].decode(), f[5], f.get(6, b"").decode().lstrip("."), f.get(4) == 3)
            elif n == 3:
                nested.append(v)
        full = f"{prefix}.{name}" if prefix else name
        out[full] = fields
        for v in nested:
            message(full, v)

    for number, _, file_bytes in _fields(file_descriptor_set):
        assert number == 1  # FileDescriptorSet.file
        package, messages = "", []
        for n, _, v in _fields(file_bytes):
            if n == 2:
                package = v.decode()
            elif n == 4:
                messages.append(v)
        for v in messages:
            message(package, v)
    return out


def decode_protobuf(types: dict, type_name: str, buf: bytes) -> dict[str, Any]:
    """A message decoded strictly by its schema: every field must be declared, with its declared wire type."""
    msg: dict[str, Any] = {}
    for number, wire, value in _fields(buf):
        if number not in types[type_name]:
            raise ValueError(f"{type_name}: field {number} is not in the schema")
        name, kind, sub, repeated = types[type_name][number]
        if repeated and wire == 2 and kind in _WIRE_OF and _WIRE_OF[kind] != 2:  # packed scalars
            values = list(_scalars(kind, value))
        elif wire != _WIRE_OF.get(kind):
            raise ValueError(f"{type_name}.{name}: wire type {wire} for a field of type {kind}")
        elif kind == 11:
            values = [decode_protobuf(types, sub, value)]
        elif kind == 9:
            values = [value.decode("utf-8")]
        elif kind == 12:
            values = [bytes(value)]
        else:
            values = list(_scalars(kind, value if wire != 0 else _encode_varint(value)))
        if repeated:
            msg.setdefault(name, []).extend(values)
        elif len(values) != 1:
            raise ValueError(f"{type_name}.{name}: packed values for a field that is not repeated")
        else:
            msg[name] = values[0]
    return msg


def _encode_varint(v: int) -> bytes:
    out = bytearray()
    while True:
        out.append((v & 0x7F) | (0x80 if v > 0x7F else 0))
        v >>= 7
        if not v:
            return bytes(out)


def _scalars(kind: int, buf: bytes):
    if kind in _FIXED64_TYPES:
        yield from (v for (v,) in struct.iter_unpack(_FIXED64_TYPES[kind], buf))
    elif kind in _FIXED32_TYPES:
        yield from (v for (v,) in struct.iter_unpack(_FIXED32_TYPES[kind], buf))
    else:
        i = 0
        while i < len(buf):
            v, i = _varint(buf, i)
            if kind in (17, 18):  # zigzag
                v = (v >> 1) ^ -(v & 1)
            elif kind == 8:
                v = bool(v)
            yield v
