// The run's data as the page uses it: the embedded JSON and the run's CSV files parsed into
// columns. Every coordinate is metres in the world frame (z up); "planned" and "odom_*" values
// are in the odometry frame the plans were made in, "true_*" and "executed" in the true world.

/** Parses CSV text (header row; fields may be double-quoted) into named columns. */
export function parseCsv(text) {
  const lines = [];
  let field = '', row = [], quoted = false;
  for (let i = 0; i < text.length; ++i) {
    const c = text[i];
    if (quoted) {
      if (c === '"' && text[i + 1] === '"') { field += '"'; ++i; }
      else if (c === '"') quoted = false;
      else field += c;
    } else if (c === '"') quoted = true;
    else if (c === ',') { row.push(field); field = ''; }
    else if (c === '\n' || c === '\r') {
      if (c === '\r' && text[i + 1] === '\n') ++i;
      row.push(field); field = '';
      if (row.length > 1 || row[0] !== '') lines.push(row);
      row = [];
    } else field += c;
  }
  if (field !== '' || row.length) { row.push(field); lines.push(row); }
  if (!lines.length) return { columns: [], length: 0, num: () => [], str: () => [] };
  const columns = lines[0];
  const body = lines.slice(1);
  const index = new Map(columns.map((c, i) => [c, i]));
  const cache = new Map();
  return {
    columns,
    length: body.length,
    has: (name) => index.has(name),
    /** Numeric column (NaN where empty or not a number); [] when the column does not exist. */
    num(name) {
      if (!index.has(name)) return [];
      if (!cache.has(name)) {
        const k = index.get(name);
        cache.set(name, body.map((r) => (r[k] === undefined || r[k] === '' ? NaN : Number(r[k]))));
      }
      return cache.get(name);
    },
    str(name) {
      if (!index.has(name)) return [];
      const k = index.get(name);
      return body.map((r) => r[k] ?? '');
    },
  };
}

/** Reads the embedded JSON (the script element #polygmap-data). */
export function readEmbedded(doc = document) {
  const el = doc.getElementById('polygmap-data');
  if (!el) throw new Error('report: no #polygmap-data element');
  return JSON.parse(el.textContent);
}

/** The model of a single run: run.json plus the parsed files; missing parts are null. */
export function runModel(data) {
  const files = data.files || {};
  const csv = (name) => (typeof files[name] === 'string' ? parseCsv(files[name]) : null);
  const scene = data.scene || null;
  const foot = (scene && scene.foot) || { length: 0.26, width: 0.096, ankle_to_toe: 0.15 };
  return {
    run: data.run,
    steps: csv('steps.csv'),
    traj: csv('trajectories.csv'),
    frames: csv('frames.csv'),
    physics: csv('physics.csv'),
    map: data.map || null,
    scene,
    footholds: data.footholds || null,
    foot,
    missing: data.missing || [],
  };
}

/** Index of the last sample with t[i] <= t (0 when t is before the first). */
export function indexAt(ts, t) {
  let lo = 0, hi = ts.length - 1;
  if (hi < 0 || t < ts[0]) return 0;
  while (lo < hi) {
    const mid = (lo + hi + 1) >> 1;
    if (ts[mid] <= t) lo = mid; else hi = mid - 1;
  }
  return lo;
}

/** Formats a number with `d` decimals ("–" when not finite). */
export function fmt(v, d = 1) {
  return typeof v === 'number' && Number.isFinite(v) ? v.toFixed(d) : '–';
}
