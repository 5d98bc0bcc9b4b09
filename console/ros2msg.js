// ROS 2 CDR from a `ros2msg` schema alone: the text the Foxglove protocol
// advertises (a .msg definition, then `MSG: pkg/Type` blocks for the types it
// uses, as rosbag2 stores them). Decodes little- and big-endian CDR
// (encapsulation 00 01 / 00 00) and encodes little-endian; alignment is
// relative to the payload after the 4-byte header. No generated code: a new
// field or type in msg/ needs no change here.
"use strict";

const SEPARATOR = "=".repeat(80);
const PRIMITIVES = {
  bool: [1, (v, o, le) => v.getUint8(o) !== 0, (v, o, x) => v.setUint8(o, x ? 1 : 0)],
  byte: [1, (v, o) => v.getUint8(o), (v, o, x) => v.setUint8(o, x)],
  char: [1, (v, o) => v.getUint8(o), (v, o, x) => v.setUint8(o, x)],
  uint8: [1, (v, o) => v.getUint8(o), (v, o, x) => v.setUint8(o, x)],
  int8: [1, (v, o) => v.getInt8(o), (v, o, x) => v.setInt8(o, x)],
  uint16: [2, (v, o, le) => v.getUint16(o, le), (v, o, x) => v.setUint16(o, x, true)],
  int16: [2, (v, o, le) => v.getInt16(o, le), (v, o, x) => v.setInt16(o, x, true)],
  uint32: [4, (v, o, le) => v.getUint32(o, le), (v, o, x) => v.setUint32(o, x, true)],
  int32: [4, (v, o, le) => v.getInt32(o, le), (v, o, x) => v.setInt32(o, x, true)],
  // 64-bit integers as Numbers (exact below 2^53: counters and stamps).
  uint64: [8, (v, o, le) => Number(v.getBigUint64(o, le)), (v, o, x) => v.setBigUint64(o, BigInt(x), true)],
  int64: [8, (v, o, le) => Number(v.getBigInt64(o, le)), (v, o, x) => v.setBigInt64(o, BigInt(x), true)],
  float32: [4, (v, o, le) => v.getFloat32(o, le), (v, o, x) => v.setFloat32(o, x, true)],
  float64: [8, (v, o, le) => v.getFloat64(o, le), (v, o, x) => v.setFloat64(o, x, true)],
};
const FIELD = /^([A-Za-z0-9_/]+)(\[(<=)?(\d*)\])?\s+(\w+)\s*(.*)$/;

/** pkg/msg/Type -> pkg/Type (the MSG: blocks' spelling). */
function fullName(name) {
  const p = name.split("/");
  return p.length === 3 ? `${p[0]}/${p[2]}` : name;
}

class Ros2MsgSchema {
  /** `name`: pkg/msg/Type; `text`: the ros2msg schema. */
  constructor(name, text) {
    this.root = fullName(name);
    this.types = new Map();
    text.split(SEPARATOR).forEach((block, i) => {
      let lines = block.replace(/^\n+|\n+$/g, "").split("\n");
      let type = this.root;
      if (i > 0) {
        if (!lines[0].startsWith("MSG: ")) throw new Error(`schema block ${i}: no MSG: line`);
        type = fullName(lines[0].slice(5).trim());
        lines = lines.slice(1);
      }
      this.types.set(type, this.#fields(type, lines));
    });
  }

  #fields(type, lines) {
    const pkg = type.split("/")[0];
    const fields = [];
    for (const raw of lines) {
      const line = raw.split("#")[0].trim();
      if (!line) continue;
      const m = FIELD.exec(line);
      if (!m) throw new Error(`${type}: cannot read "${raw}"`);
      if (m[6].startsWith("=") || m[5].includes("=")) continue; // a constant
      let t = m[1];
      if (!(t in PRIMITIVES) && t !== "string" && t !== "wstring") {
        t = fullName(t.includes("/") ? t : `${pkg}/${t}`);
      }
      const array = m[2] ? (m[3] || !m[4] ? -1 : Number(m[4])) : null;
      fields.push([m[5], t, array]);
    }
    return fields;
  }

  /** A message from its CDR bytes (an ArrayBuffer view). */
  decode(bytes) {
    const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    const kind = view.getUint8(1);
    if (view.getUint8(0) !== 0 || kind > 1) throw new Error("not plain CDR");
    const r = { view, le: kind === 1, base: 4, pos: 4 };
    return this.#message(r, this.root);
  }

  #align(r, n) {
    r.pos += (n - ((r.pos - r.base) % n)) % n;
  }

  #value(r, t) {
    const p = PRIMITIVES[t];
    if (p) {
      this.#align(r, p[0]);
      const v = p[1](r.view, r.pos, r.le);
      r.pos += p[0];
      return v;
    }
    if (t === "string") {
      const n = this.#value(r, "uint32");
      const s = new TextDecoder().decode(new Uint8Array(r.view.buffer, r.view.byteOffset + r.pos, Math.max(0, n - 1)));
      r.pos += n;
      return s;
    }
    return this.#message(r, t);
  }

  #message(r, type) {
    const fields = this.types.get(type);
    if (!fields) throw new Error(`the schema has no definition of ${type}`);
    const out = {};
    for (const [name, t, array] of fields) {
      if (array === null) {
        out[name] = this.#value(r, t);
        continue;
      }
      const n = array < 0 ? this.#value(r, "uint32") : array;
      if (t === "float64" && n > 0) {
        // Sample data: one typed copy instead of n calls.
        this.#align(r, 8);
        const a = new Float64Array(n);
        for (let i = 0; i < n; i++) a[i] = r.view.getFloat64(r.pos + 8 * i, r.le);
        r.pos += 8 * n;
        out[name] = a;
      } else {
        const a = new Array(n);
        for (let i = 0; i < n; i++) a[i] = this.#value(r, t);
        out[name] = a;
      }
    }
    return out;
  }

  /** Little-endian CDR of `value` (encapsulation header included). */
  encode(value) {
    const w = { buf: new DataView(new ArrayBuffer(1024)), pos: 4 };
    w.buf.setUint8(1, 1);
    this.#write(w, this.root, value);
    return new Uint8Array(w.buf.buffer, 0, w.pos);
  }

  #put(w, t, x) {
    const p = PRIMITIVES[t];
    if (p) {
      w.pos += (p[0] - ((w.pos - 4) % p[0])) % p[0];
      this.#grow(w, p[0]);
      p[2](w.buf, w.pos, x);
      w.pos += p[0];
    } else if (t === "string") {
      const b = new TextEncoder().encode(x);
      this.#put(w, "uint32", b.length + 1);
      this.#grow(w, b.length + 1);
      new Uint8Array(w.buf.buffer).set(b, w.pos);
      w.pos += b.length + 1;
    } else {
      this.#write(w, t, x);
    }
  }

  #grow(w, n) {
    if (w.pos + n <= w.buf.byteLength) return;
    const bigger = new Uint8Array(Math.max(2 * w.buf.byteLength, w.pos + n));
    bigger.set(new Uint8Array(w.buf.buffer));
    w.buf = new DataView(bigger.buffer);
  }

  #write(w, type, v) {
    for (const [name, t, array] of this.types.get(type)) {
      const x = v[name];
      if (x === undefined) throw new Error(`${type}: field ${name} missing`);
      if (array === null) {
        this.#put(w, t, x);
        continue;
      }
      if (array < 0) this.#put(w, "uint32", x.length);
      for (const item of x) this.#put(w, t, item);
    }
  }
}

// A classic script (pages opened from disk cannot load modules).
globalThis.Ros2MsgSchema = Ros2MsgSchema;
