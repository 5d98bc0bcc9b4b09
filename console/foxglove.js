// A Foxglove protocol client (subprotocol foxglove.sdk.v1): channel
// advertisements with their ros2msg schemas, subscriptions, binary message
// data, client publishing and parameters.
"use strict";

class FoxgloveClient {
  constructor(url, handlers) {
    this.url = url;
    this.on = handlers; // {open, close, message(topic, msg), status(text), serverInfo(info)}
    this.channels = new Map(); // id -> {topic, schemaName, schema}
    this.byTopic = new Map();
    this.subs = new Map(); // subscription id -> channel id
    this.clientChannels = new Map(); // topic -> client channel id
    this.nextId = 1;
    this.connect();
  }

  connect() {
    const ws = new WebSocket(this.url, ["foxglove.sdk.v1"]);
    ws.binaryType = "arraybuffer";
    ws.onopen = () => this.on.open?.();
    ws.onclose = () => {
      this.on.close?.();
      this.channels.clear();
      this.byTopic.clear();
      this.subs.clear();
      this.clientChannels.clear();
      setTimeout(() => this.connect(), 1000);
    };
    ws.onmessage = (e) => (typeof e.data === "string" ? this.#text(JSON.parse(e.data)) : this.#binary(e.data));
    this.ws = ws;
  }

  #text(msg) {
    switch (msg.op) {
      case "serverInfo":
        this.on.serverInfo?.(msg);
        break;
      case "advertise": {
        const subs = [];
        for (const c of msg.channels) {
          try {
            c.decoder = new Ros2MsgSchema(c.schemaName, c.schema);
          } catch (e) {
            this.on.status?.(`${c.topic}: ${e.message}`);
            continue;
          }
          this.channels.set(c.id, c);
          this.byTopic.set(c.topic, c);
          if (this.on.wants?.(c.topic)) {
            const id = this.nextId++;
            this.subs.set(id, c.id);
            subs.push({ id, channelId: c.id });
          }
        }
        if (subs.length) this.ws.send(JSON.stringify({ op: "subscribe", subscriptions: subs }));
        this.on.advertised?.();
        break;
      }
      case "unadvertise":
        for (const id of msg.channelIds) {
          const c = this.channels.get(id);
          if (c) this.byTopic.delete(c.topic);
          this.channels.delete(id);
        }
        break;
      case "status":
        this.on.status?.(msg.message);
        break;
      default:
        break;
    }
  }

  #binary(buf) {
    const view = new DataView(buf);
    if (view.getUint8(0) !== 1) return; // message data
    const channel = this.channels.get(this.subs.get(view.getUint32(1, true)));
    if (!channel) return;
    try {
      this.on.message?.(channel.topic, channel.decoder.decode(new Uint8Array(buf, 13)));
    } catch (e) {
      this.on.status?.(`${channel.topic}: cannot decode: ${e.message}`);
    }
  }

  /** Publish `value` on `topic` (a command topic the server advertised, whose schema encodes it). */
  publish(topic, value) {
    const c = this.byTopic.get(topic);
    if (!c) throw new Error(`${topic} is not advertised`);
    let id = this.clientChannels.get(topic);
    if (id === undefined) {
      id = this.nextId++;
      this.clientChannels.set(topic, id);
      this.ws.send(JSON.stringify({
        op: "advertise",
        channels: [{ id, topic, encoding: "cdr", schemaName: c.schemaName }],
      }));
    }
    const cdr = c.decoder.encode(value);
    const frame = new Uint8Array(5 + cdr.length);
    const view = new DataView(frame.buffer);
    view.setUint8(0, 1);
    view.setUint32(1, id, true);
    frame.set(cdr, 5);
    this.ws.send(frame);
  }

  /** Find the advertised topic whose name ends with `/suffix`. */
  topic(suffix) {
    for (const t of this.byTopic.keys()) if (t === suffix || t.endsWith("/" + suffix)) return t;
    return null;
  }
}

globalThis.FoxgloveClient = FoxgloveClient;
