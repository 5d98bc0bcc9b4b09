"""ROS 2 CDR from a ``ros2msg`` schema alone (the text rosbag2 and the
Foxglove protocol carry: a .msg definition, then ``MSG: pkg/Type`` blocks for
the types it uses), with no generated message classes: what a viewer without
ROS does. Decodes and encodes little-endian CDR (encapsulation 00 01 00 00;
big endian 00 00 decodes too), alignment relative to the payload start."""

from __future__ import annotations

import re
import struct

SEPARATOR = "=" * 80
PRIMITIVES = {
    "bool": ("?", 1), "byte": ("B", 1), "char": ("B", 1), "uint8": ("B", 1), "int8": ("b", 1),
    "uint16": ("H", 2), "int16": ("h", 2), "uint32": ("I", 4), "int32": ("i", 4),
    "uint64": ("Q", 8), "int64": ("q", 8), "float32": ("f", 4), "float64": ("d", 8),
}
FIELD = re.compile(r"^(?P<type>[A-Za-z0-9_/]+)(?P<array>\[(?P<size><=)?(?P<n>\d*)\])?\s+(?P<name>\w+)\s*(?P<default>.*)$")


class Schema:
    """The types of one schema: name -> [(field, type, array)], where type
    is a primitive, 'string' or a full type name, and array is None, -1
    (unbounded or bounded sequence) or a fixed length."""

    def __init__(self, name: str, text: str):
        self.root = _full(name)
        self.types: dict[str, list[tuple[str, str, int | None]]] = {}
        blocks = text.split(SEPARATOR)
        for i, block in enumerate(blocks):
            lines = block.strip("\n").splitlines()
            if i == 0:
                type_name = self.root
            else:
                assert lines and lines[0].startswith("MSG: "), lines[:1]
                type_name = _full(lines[0][5:].strip())
                lines = lines[1:]
            self.types[type_name] = self._fields(type_name, lines)

    def _fields(self, type_name: str, lines: list[str]):
        package = type_name.split("/")[0]
        fields = []
        for raw in lines:
            line = raw.split("#", 1)[0].strip()
            if not line:
                continue
            m = FIELD.match(line)
            assert m, f"{type_name}: cannot read {raw!r}"
            if "=" in m["name"] or m["default"].startswith("="):
                continue  # a constant
            t = m["type"]
            if t not in PRIMITIVES and t not in ("string", "wstring"):
                t = _full(t if "/" in t else f"{package}/{t}")
            array = None
            if m["array"]:
                array = -1 if (m["size"] or not m["n"]) else int(m["n"])
            fields.append((m["name"], t, array))
        return fields

    def decode(self, data: bytes) -> dict:
        if data[:2] == b"\x00\x01":
            reader = _Reader(data[4:], "<")
        elif data[:2] == b"\x00\x00":
            reader = _Reader(data[4:], ">")
        else:
            raise ValueError(f"encapsulation {data[:2].hex()}: not plain CDR")
        return reader.message(self, self.root)

    def encode(self, value: dict) -> bytes:
        w = _Writer()
        w.message(self, self.root, value)
        return b"\x00\x01\x00\x00" + bytes(w.buf)


def _full(name: str) -> str:
    """pkg/msg/Type -> pkg/Type (the MSG: blocks' spelling)."""
    parts = name.split("/")
    return f"{parts[0]}/{parts[-1]}" if len(parts) == 3 else name


class _Reader:
    def __init__(self, buf: bytes, order: str):
        self.buf, self.pos, self.order = buf, 0, order

    def align(self, n: int):
        self.pos += (-self.pos) % n

    def prim(self, t: str):
        fmt, size = PRIMITIVES[t]
        self.align(size)
        (v,) = struct.unpack_from(self.order + fmt, self.buf, self.pos)
        self.pos += size
        return v

    def string(self) -> str:
        n = self.prim("uint32")
        s = self.buf[self.pos:self.pos + n]
        if len(s) != n:
            raise ValueError("string beyond the message")
        self.pos += n
        return s.rstrip(b"\x00").decode()

    def value(self, schema: Schema, t: str):
        if t in PRIMITIVES:
            return self.prim(t)
        if t == "string":
            return self.string()
        return self.message(schema, t)

    def message(self, schema: Schema, t: str) -> dict:
        if t not in schema.types:
            raise KeyError(f"the schema has no definition of {t}")
        out = {}
        for name, ft, array in schema.types[t]:
            if array is None:
                out[name] = self.value(schema, ft)
                continue
            n = self.prim("uint32") if array < 0 else array
            if ft in PRIMITIVES and ft not in ("bool",):
                fmt, size = PRIMITIVES[ft]
                if n:
                    self.align(size)
                out[name] = list(struct.unpack_from(f"{self.order}{n}{fmt}", self.buf, self.pos))
                self.pos += n * size
            else:
                out[name] = [self.value(schema, ft) for _ in range(n)]
        return out


class _Writer:
    def __init__(self):
        self.buf = bytearray()

    def align(self, n: int):
        self.buf.extend(b"\x00" * ((-len(self.buf)) % n))

    def prim(self, t: str, v):
        fmt, size = PRIMITIVES[t]
        self.align(size)
        self.buf.extend(struct.pack("<" + fmt, v))

    def value(self, schema: Schema, t: str, v):
        if t in PRIMITIVES:
            self.prim(t, v)
        elif t == "string":
            b = v.encode() + b"\x00"
            self.prim("uint32", len(b))
            self.buf.extend(b)
        else:
            self.message(schema, t, v)

    def message(self, schema: Schema, t: str, v: dict):
        for name, ft, array in schema.types[t]:
            x = v[name]
            if array is None:
                self.value(schema, ft, x)
                continue
            if array < 0:
                self.prim("uint32", len(x))
            for item in x:
                self.value(schema, ft, item)
