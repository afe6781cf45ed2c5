// Scrolling time plots of decimated windows (uPlot): per trace, the windows' last value as the
// line and their min–max as a shaded band with thin edges, so that a spike of one sample inside a
// 20 ms window stays visible at any zoom. Beyond ~2 points per pixel, windows are merged into
// buckets (min of mins, max of maxes, last of lasts) before drawing, which keeps every peak.

import uPlot from '/vendor/uPlot.esm.js';

/**
 * At most this many points per pixel of plot width go to the canvas: beyond it, windows are
 * merged into buckets. More is invisible, and costs (a 10 min window is 30k windows per trace).
 */
const POINTS_PER_PIXEL = 1;

/** A y range symmetric about zero (the signals oscillate about rest), never degenerate. */
function symmetricRange(_u, dataMin, dataMax) {
  let m = Math.max(Math.abs(dataMin ?? 0), Math.abs(dataMax ?? 0));
  if (!Number.isFinite(m) || m === 0) m = 1;
  const pow = 10 ** Math.floor(Math.log10(m));
  const nice = Math.ceil((m * 1.08) / pow * 2) / 2 * pow;  // next half-decade step above m
  return [-nice, nice];
}

function withAlpha(hex, alpha) {
  const n = parseInt(hex.slice(1), 16);
  return `rgba(${(n >> 16) & 255}, ${(n >> 8) & 255}, ${n & 255}, ${alpha})`;
}

export function formatValue(v, digits = 3) {
  if (!Number.isFinite(v)) return '—';
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e4 || a < 1e-3) return v.toExponential(digits - 1);
  return v.toPrecision(digits);
}

export class TracePlot {
  /**
   * @param {HTMLElement} root  element holding the plot (gets a legend and the chart)
   * @param {import('./ring.js').WindowRing} ring  the data
   * @param {{title: string, yLabel: string, unit: string, xLabel?: boolean, traces: {key: string, label: string, color: string,
   *          scale?: number, width?: number}[]}} spec  traces in drawing order (first is behind)
   */
  constructor(root, ring, spec) {
    this.root = root;
    this.ring = ring;
    this.spec = spec;
    this.xMin = 0;
    this.xMax = 10;

    this.legend = document.createElement('div');
    this.legend.className = 'plot-legend';
    this.legendValues = {};
    const title = document.createElement('span');
    title.className = 'plot-title';
    title.textContent = spec.title;
    this.legend.append(title);
    for (const tr of spec.traces) {
      const item = document.createElement('span');
      item.className = 'legend-item';
      item.innerHTML =
        `<span class="swatch" style="background:${tr.color}"></span>` +
        `<span class="legend-label"></span> <span class="legend-value"></span>`;
      item.querySelector('.legend-label').textContent = tr.label;
      this.legendValues[tr.key] = item.querySelector('.legend-value');
      this.legend.append(item);
    }

    this.chartBox = document.createElement('div');
    this.chartBox.className = 'plot-chart';
    root.append(this.legend, this.chartBox);

    // Only the last values are uPlot series; the bands are painted under them by a hook.
    const series = [{ label: 't' }];
    for (const tr of spec.traces) {
      series.push({ label: tr.label, stroke: tr.color, width: tr.width ?? 1.5, spanGaps: false, points: { show: false } });
    }
    this.bands = spec.traces.map(() => ({ hi: [], lo: [] }));
    this.yRange = [-1, 1];

    const axisFont = '12px system-ui, -apple-system, "Segoe UI", Roboto, sans-serif';
    const labelFont = '600 12px system-ui, -apple-system, "Segoe UI", Roboto, sans-serif';
    const axisCommon = {
      stroke: '#4b5563',
      font: axisFont,
      labelFont,
      grid: { stroke: '#e5e7eb', width: 1 },
      ticks: { stroke: '#d1d5db', width: 1, size: 4 },
    };
    const { width, height } = this.#boxSize();
    this.plot = new uPlot(
      {
        width,
        height,
        legend: { show: false },
        cursor: { drag: { x: false, y: false }, points: { show: false }, sync: { key: 'amdtdc' } },
        scales: {
          x: { time: false, range: () => [this.xMin, this.xMax] },
          y: { range: () => this.yRange },
        },
        axes: [
          spec.xLabel
            ? { ...axisCommon, label: 'simulated time t (s)', labelSize: 16, size: 34 }
            : { ...axisCommon, size: 26 },
          { ...axisCommon, label: `${spec.yLabel} (${spec.unit})`, labelSize: 16, size: 62, space: 22 },
        ],
        series,
        hooks: { drawAxes: [(u) => this.#drawBands(u)] },
      },
      this.#emptyData(),
      this.chartBox,
    );
    new ResizeObserver(() => {
      const s = this.#boxSize();
      if (s.width !== this.plot.width || s.height !== this.plot.height) this.plot.setSize(s);
    }).observe(this.chartBox);
  }

  #boxSize() {
    return {
      width: Math.max(200, Math.floor(this.chartBox.clientWidth)),
      height: Math.max(120, Math.floor(this.chartBox.clientHeight)),
    };
  }

  #emptyData() {
    this.bands = this.spec.traces.map(() => ({ hi: [], lo: [] }));
    this.yRange = [-1, 1];
    return [[], ...this.spec.traces.map(() => [])];
  }

  /**
   * Paints each trace's min–max band below the lines: one rectangle per point, from the previous
   * point to it (the span its windows cover), and the band's edges as thin lines. Axis-aligned
   * rectangles are far cheaper to fill than the zigzag polygon of the same outline.
   */
  #drawBands(u) {
    const { ctx } = u;
    const x = u.data[0];
    const { left, top, width, height } = u.bbox;
    const px = (v) => u.valToPos(v, 'x', true);
    const py = (v) => u.valToPos(v, 'y', true);
    ctx.save();
    ctx.beginPath();
    ctx.rect(left, top, width, height);
    ctx.clip();
    this.spec.traces.forEach((tr, j) => {
      const { hi, lo } = this.bands[j];
      const edges = new Path2D();
      ctx.fillStyle = withAlpha(tr.color, 0.2);
      let prevX = null; // pixel x of the previous point of the current run
      for (let k = 0; k < x.length; k++) {
        if (hi[k] == null || lo[k] == null) {
          prevX = null;
          continue;
        }
        const xk = px(x[k]);
        const yHi = py(hi[k]);
        const yLo = py(lo[k]);
        const x0 = prevX ?? xk - 1;
        ctx.fillRect(x0, yHi, Math.max(1, xk - x0), yLo - yHi);
        if (prevX === null) {
          edges.moveTo(xk, yHi);
        } else {
          edges.lineTo(xk, yHi);
        }
        prevX = xk;
      }
      prevX = null;
      for (let k = 0; k < x.length; k++) {
        if (hi[k] == null || lo[k] == null) {
          prevX = null;
          continue;
        }
        const xk = px(x[k]);
        if (prevX === null) edges.moveTo(xk, py(lo[k]));
        else edges.lineTo(xk, py(lo[k]));
        prevX = xk;
      }
      // Hairline edges (1 device pixel): a one-sample spike stays a visible line at any zoom.
      ctx.strokeStyle = withAlpha(tr.color, 0.55);
      ctx.lineWidth = 1;
      ctx.stroke(edges);
    });
    ctx.restore();
  }

  /** Redraws the last `windowS` seconds of simulated time. */
  redraw(windowS) {
    const ring = this.ring;
    const tEnd = ring.latestT();
    if (!Number.isFinite(tEnd)) {
      this.xMin = 0;
      this.xMax = windowS;
      this.plot.setData(this.#emptyData());
      for (const tr of this.spec.traces) this.legendValues[tr.key].textContent = '—';
      return;
    }
    this.xMax = tEnd;
    this.xMin = tEnd - windowS;
    if (this.xMin < 0 && ring.t[ring.index(0)] >= 0) {
      // The run started less than a window ago: fill the window from t = 0, left to right.
      this.xMin = 0;
      this.xMax = windowS;
    }
    const first = ring.lowerBound(this.xMin);
    const n = ring.size - first;
    const maxPoints = Math.max(1, this.plot.width * POINTS_PER_PIXEL);
    const bucket = Math.max(1, Math.ceil(n / maxPoints));
    const points = Math.ceil(n / bucket);
    this.bucketed = bucket > 1;

    // A jump in time much longer than a point's usual span (windows dropped, a late join) breaks
    // the line and the band instead of bridging it.
    const typicalSpan = n > 1 ? (ring.t[ring.index(ring.size - 1)] - ring.t[ring.index(first)]) / (points - 1 || 1) : 0;
    const gapAfter = Math.max(5 * typicalSpan, 0.1);
    const x = [];
    const lines = this.spec.traces.map(() => []);
    this.bands = this.spec.traces.map(() => ({ hi: [], lo: [] }));
    const peaks = this.spec.traces.map(() => 0);
    for (let p = 0; p < points; p++) {
      const k0 = first + p * bucket;
      const k1 = Math.min(ring.size, k0 + bucket);
      const iLast = ring.index(k1 - 1);
      const t = ring.t[iLast];
      if (x.length > 0 && t - x[x.length - 1] > gapAfter) {
        x.push((t + x[x.length - 1]) / 2);
        this.spec.traces.forEach((_tr, j) => {
          lines[j].push(null);
          this.bands[j].hi.push(null);
          this.bands[j].lo.push(null);
        });
      }
      x.push(t);
      this.spec.traces.forEach((tr, j) => {
        const c = ring.cols[tr.key];
        const s = tr.scale ?? 1;
        let lo = Infinity;
        let hi = -Infinity;
        for (let k = k0; k < k1; k++) {
          const i = ring.index(k);
          if (c.min[i] < lo) lo = c.min[i];
          if (c.max[i] > hi) hi = c.max[i];
        }
        const last = c.last[iLast];
        lines[j].push(Number.isFinite(last) ? last * s : null);
        this.bands[j].hi.push(hi > -Infinity ? hi * s : null);
        this.bands[j].lo.push(lo < Infinity ? lo * s : null);
        const peak = Math.max(hi > -Infinity ? Math.abs(hi) : 0, lo < Infinity ? Math.abs(lo) : 0);
        if (peak > peaks[j]) peaks[j] = peak;
      });
    }
    // y: symmetric about zero, wide enough for every band (a spike is never clipped).
    const yMax = Math.max(...this.spec.traces.map((tr, j) => peaks[j] * Math.abs(tr.scale ?? 1)));
    this.yRange = symmetricRange(null, -yMax, yMax);
    // Dense (merged) data: hairlines, which the canvas strokes far faster than wider lines.
    this.spec.traces.forEach((tr, j) => {
      this.plot.series[j + 1].width = this.bucketed ? 1 : (tr.width ?? 1.5);
    });
    this.plot.setData([x, ...lines]);

    const iNewest = ring.index(ring.size - 1);
    this.spec.traces.forEach((tr, j) => {
      const s = tr.scale ?? 1;
      const last = ring.cols[tr.key].last[iNewest] * s;
      this.legendValues[tr.key].textContent =
        `${formatValue(last)} · peak ${formatValue(peaks[j] * s)} ${this.spec.unit}`;
    });
  }
}
