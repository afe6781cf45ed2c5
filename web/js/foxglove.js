// A minimal browser client of the Foxglove WebSocket protocol (subprotocol foxglove.websocket.v1)
// for JSON channels: subscribes to the topics asked for as soon as they are advertised, decodes
// Message Data frames, and reconnects by itself with backoff (0.5 s doubling to 5 s), subscribing
// again on every new connection.

export const SUBPROTOCOL = 'foxglove.websocket.v1';
const OP_MESSAGE_DATA = 0x01;
const BACKOFF_FIRST_MS = 500;
const BACKOFF_MAX_MS = 5000;

export class FoxgloveConnection {
  /**
   * @param {string} url   ws:// or wss:// address
   * @param {string[]} topics  topics to subscribe to
   * @param {{onMessage(topic: string, payload: any, timestampNs: number): void,
   *          onState(state: {connected: boolean, attempt: number, retryInMs: number|null,
   *                          everConnected: boolean}): void,
   *          onStatus?(status: {level: number, message: string}): void,
   *          onServerInfo?(info: any): void,
   *          onConnectFailed?(): void}} handlers
   */
  constructor(url, topics, handlers) {
    this.url = url;
    this.topics = new Set(topics);
    this.handlers = handlers;
    this.ws = null;
    this.channels = new Map(); // channel id → channel (as advertised)
    this.subscriptions = new Map(); // subscription id → channel
    this.subscribedChannels = new Set();
    this.nextSubscriptionId = 1;
    this.backoffMs = BACKOFF_FIRST_MS;
    this.attempt = 0;
    this.connected = false;
    this.everConnected = false;
    this.retryTimer = null;
    this.stopped = true;
    this.decoder = new TextDecoder();
  }

  start() {
    this.stopped = false;
    if (!this.ws && !this.retryTimer) this.#open();
  }

  stop() {
    this.stopped = true;
    clearTimeout(this.retryTimer);
    this.retryTimer = null;
    if (this.ws) this.ws.close();
  }

  /** Topics advertised by the server on the current connection. */
  advertisedTopics() {
    return [...this.channels.values()].map((c) => c.topic);
  }

  #open() {
    this.retryTimer = null;
    this.attempt += 1;
    let ws;
    try {
      ws = new WebSocket(this.url, [SUBPROTOCOL]);
    } catch (err) {
      this.#scheduleRetry();
      return;
    }
    ws.binaryType = 'arraybuffer';
    this.ws = ws;
    this.channels.clear();
    this.subscriptions.clear();
    this.subscribedChannels.clear();
    let opened = false;

    ws.onopen = () => {
      opened = true;
      this.connected = true;
      this.everConnected = true;
      this.attempt = 0;
      this.backoffMs = BACKOFF_FIRST_MS;
      this.#emitState(null);
    };
    ws.onmessage = (ev) => {
      if (typeof ev.data === 'string') this.#onText(ev.data);
      else this.#onBinary(ev.data);
    };
    ws.onclose = () => {
      if (this.ws !== ws) return;
      this.ws = null;
      this.connected = false;
      this.channels.clear();
      this.subscriptions.clear();
      this.subscribedChannels.clear();
      if (!opened && this.handlers.onConnectFailed) this.handlers.onConnectFailed();
      if (!this.stopped) this.#scheduleRetry();
      else this.#emitState(null);
    };
    ws.onerror = () => {
      // The close event follows and carries the reconnect.
    };
  }

  #scheduleRetry() {
    const delay = this.backoffMs;
    this.backoffMs = Math.min(BACKOFF_MAX_MS, this.backoffMs * 2);
    this.retryTimer = setTimeout(() => this.#open(), delay);
    this.#emitState(delay);
  }

  #emitState(retryInMs) {
    this.handlers.onState({
      connected: this.connected,
      attempt: this.attempt,
      retryInMs,
      everConnected: this.everConnected,
    });
  }

  #send(msg) {
    if (this.ws && this.ws.readyState === WebSocket.OPEN) this.ws.send(JSON.stringify(msg));
  }

  #onText(text) {
    let msg;
    try {
      msg = JSON.parse(text);
    } catch {
      return;
    }
    switch (msg.op) {
      case 'serverInfo':
        this.handlers.onServerInfo?.(msg);
        break;
      case 'advertise': {
        const wanted = [];
        for (const ch of msg.channels ?? []) {
          this.channels.set(ch.id, ch);
          if (this.topics.has(ch.topic) && !this.subscribedChannels.has(ch.id)) {
            const id = this.nextSubscriptionId++;
            this.subscriptions.set(id, ch);
            this.subscribedChannels.add(ch.id);
            wanted.push({ id, channelId: ch.id });
          }
        }
        if (wanted.length > 0) this.#send({ op: 'subscribe', subscriptions: wanted });
        break;
      }
      case 'unadvertise':
        for (const id of msg.channelIds ?? []) {
          this.channels.delete(id);
          this.subscribedChannels.delete(id);
          for (const [sid, ch] of this.subscriptions) if (ch.id === id) this.subscriptions.delete(sid);
        }
        break;
      case 'status':
        this.handlers.onStatus?.({ level: msg.level, message: msg.message });
        break;
      default:
        break;
    }
  }

  #onBinary(buf) {
    if (!(buf instanceof ArrayBuffer) || buf.byteLength < 13) return;
    const view = new DataView(buf);
    if (view.getUint8(0) !== OP_MESSAGE_DATA) return;
    const ch = this.subscriptions.get(view.getUint32(1, true));
    if (!ch) return;
    const timestampNs = Number(view.getBigUint64(5, true));
    let payload;
    try {
      payload = JSON.parse(this.decoder.decode(new Uint8Array(buf, 13)));
    } catch {
      return;
    }
    this.handlers.onMessage(ch.topic, payload, timestampNs);
  }
}
