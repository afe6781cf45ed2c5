// Fixed-size ring buffers of decimated windows: one x column (simulated time, s) and, per trace,
// the window's min, max and last value. Nothing is allocated after construction.

/** 10 min at the dashboard's at most 50 windows per second. */
export const RING_CAPACITY = 10 * 60 * 50;

export class WindowRing {
  /**
   * @param {string[]} traces names of the traces kept (e.g. ['accel', 'twin'])
   * @param {number} capacity windows kept; the oldest is overwritten
   */
  constructor(traces, capacity = RING_CAPACITY) {
    this.capacity = capacity;
    this.traces = traces;
    this.t = new Float64Array(capacity);
    this.cols = {};
    for (const name of traces) {
      this.cols[name] = {
        min: new Float64Array(capacity),
        max: new Float64Array(capacity),
        last: new Float64Array(capacity),
      };
    }
    this.head = 0; // index of the next write
    this.size = 0;
  }

  clear() {
    this.head = 0;
    this.size = 0;
  }

  /** Time of the newest window, or NaN when empty. */
  latestT() {
    return this.size === 0 ? NaN : this.t[(this.head - 1 + this.capacity) % this.capacity];
  }

  /**
   * Appends one window. `values[name]` is `{min, max, last}` with null/undefined for "no finite
   * value" (kept as NaN).
   */
  push(t, values) {
    const i = this.head;
    this.t[i] = t;
    for (const name of this.traces) {
      const v = values[name];
      const c = this.cols[name];
      c.min[i] = num(v && v.min);
      c.max[i] = num(v && v.max);
      c.last[i] = num(v && v.last);
    }
    this.head = (i + 1) % this.capacity;
    if (this.size < this.capacity) this.size += 1;
  }

  /** Ring index of the k-th oldest window (0 ≤ k < size). */
  index(k) {
    return (this.head - this.size + k + this.capacity) % this.capacity;
  }

  /** Position (0..size) of the first window with t ≥ t0: binary search, times are ascending. */
  lowerBound(t0) {
    let lo = 0;
    let hi = this.size;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (this.t[this.index(mid)] < t0) lo = mid + 1;
      else hi = mid;
    }
    return lo;
  }
}

function num(v) {
  return typeof v === 'number' && Number.isFinite(v) ? v : NaN;
}
