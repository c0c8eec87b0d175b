// The paper's plots with uPlot: odometry x/y/z against ground truth (Fig. 4), desired vs actual
// foot x and z with the tracking error (Fig. 8), per-step footstep error, per-frame perception
// time by stage, and the suite's e_m distribution.
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';

const SYNC = uPlot.sync('polygmap-time');
const PALETTE = ['#222222', '#2ca02c', '#ff7f0e', '#9467bd', '#1f77b4', '#d62728', '#8c564b', '#e377c2', '#17becf', '#bcbd22'];

function widthOf(el) { return Math.max(320, (el.clientWidth || 900) - 8); }

/** A line plot: xs and series [{label, values, colour?, dash?}] in `host`, titled. */
export function linePlot(host, title, xs, series, { xLabel = 't (s)', yLabel = '', height = 220, bars = false, integerX = bars } = {}) {
  const el = document.createElement('div');
  el.className = 'plot';
  host.appendChild(el);
  const opts = {
    title,
    width: widthOf(host),
    height,
    cursor: { sync: { key: SYNC.key } },
    scales: bars
      ? { x: { time: false, range: (u, lo, hi) => [lo - 0.6, hi + 0.6] }, y: { range: (u, lo, hi) => [0, hi > 0 ? hi * 1.1 : 1] } }
      : { x: { time: false } },
    axes: [{ label: xLabel, incrs: integerX ? [1, 2, 5, 10, 20, 50, 100] : undefined }, { label: yLabel }],
    series: [{ label: xLabel }, ...series.map((s, i) => ({
      label: s.label,
      stroke: s.colour || PALETTE[i % PALETTE.length],
      width: s.width || 1.5,
      dash: s.dash,
      fill: s.fill || (bars && !s.line ? (s.colour || PALETTE[i % PALETTE.length]) + '99' : undefined),
      paths: bars && !s.line ? uPlot.paths.bars({ size: [0.6, 40] }) : undefined,
      points: { show: bars ? !!s.line : undefined, size: 7 },
    }))],
  };
  const u = new uPlot(opts, [xs, ...series.map((s) => s.values)], el);
  el.dataset.series = series.length;
  return u;
}

// The LIO columns where a LIO sample exists, null (a gap) elsewhere: from the has_lidar column
// (0/1) when trajectories.csv has it; older files have none, and there a LIO pose of exact zeros
// is "no LIO sample yet".
function lidarValues(traj, axis) {
  const v = traj.num(`odom_lidar_${axis}`);
  if (traj.has('has_lidar')) {
    const has = traj.num('has_lidar');
    return v.map((q, i) => (has[i] === 1 ? q : null));
  }
  const x = traj.num('odom_lidar_x'), y = traj.num('odom_lidar_y'), z = traj.num('odom_lidar_z');
  return v.map((q, i) => (x[i] === 0 && y[i] === 0 && z[i] === 0 ? null : q));
}

/** Fig. 4: base x, y, z of odom_base, odom_lidar, odom_fused and the ground truth over time. */
export function odometryPlots(host, traj) {
  const t = traj.num('t');
  const sources = [['true_base', 'ground truth', '#222222'], ['odom_base', 'odom_base (legs)', '#2ca02c'],
    ['odom_lidar', 'odom_lidar (LIO)', '#ff7f0e'], ['odom_fused', 'odom_fused', '#9467bd']];
  const plots = [];
  for (const axis of ['x', 'y', 'z']) {
    plots.push(linePlot(host, `base ${axis} (m)`, t,
      sources.filter(([p]) => traj.has(`${p}_${axis}`)).map(([p, label, colour]) => ({
        label, colour, values: p === 'odom_lidar' ? lidarValues(traj, axis) : traj.num(`${p}_${axis}`),
        dash: p === 'true_base' ? [6, 4] : undefined,
      })), { yLabel: `${axis} (m)` }));
  }
  return plots;
}

/** Fig. 8: desired (planned) vs actual (true) foot x and z and the tracking error, one side. */
export function footTrackingPlots(host, traj, side) {
  const t = traj.num('t');
  const plots = [];
  const err = {};
  for (const axis of ['x', 'z']) {
    const d = traj.num(`planned_${side}_${axis}`), a = traj.num(`true_${side}_${axis}`);
    err[axis] = a.map((v, i) => (v - d[i]) * 1000);
    plots.push(linePlot(host, `${side} foot ${axis}: desired vs actual (m)`, t, [
      { label: 'desired (plan)', values: d, colour: '#1f77b4', dash: [6, 4] },
      { label: 'actual', values: a, colour: '#d62728' },
    ], { yLabel: `${axis} (m)` }));
  }
  plots.push(linePlot(host, `${side} foot tracking error: actual − desired (mm)`, t, [
    { label: 'e_x (mm)', values: err.x, colour: '#ff7f0e' },
    { label: 'e_z (mm)', values: err.z, colour: '#17becf' },
  ], { yLabel: 'mm' }));
  return plots;
}

/** Per-step footstep error (xy, mm) and height error |planned z - true tread height| (mm). */
export function stepErrorPlot(host, steps) {
  const idx = steps.num('index');
  const e = steps.num('error_mm');
  const ph = steps.num('planned_height'), th = steps.num('true_height');
  return linePlot(host, 'footstep error per step (mm)', idx, [
    { label: 'footstep error |Δxy| (mm)', values: e, colour: '#1f77b4' },
    { label: 'height error |Δz| (mm)', values: ph.map((v, i) => Math.abs(v - th[i]) * 1000), colour: '#ff7f0e', line: true },
  ], { xLabel: 'step', yLabel: 'mm', bars: true });
}

/** Per-frame time by stage: the "<stage>_ms" columns of frames.csv up to map_ms against t
 * (perception's stages and total, then the map update; the rest of the cycle: cyclePlot). */
export function perceptionPlot(host, frames) {
  const last = frames.columns.indexOf('map_ms');
  const stages = frames.columns.slice(0, last >= 0 ? last + 1 : undefined).filter((c) => c.endsWith('_ms'));
  return linePlot(host, 'perception and map time per frame by stage (ms)', frames.num('t'),
    stages.map((c, i) => ({ label: c.replace(/_ms$/, ''), values: frames.num(c), colour: PALETTE[i % PALETTE.length],
      width: c === 'total_ms' ? 2.5 : 1.2 })), { yLabel: 'ms' });
}

/** The whole cycle per frame, stacked (frames.csv): estimation since the previous frame, the
 * self-filter, perception, the map update, footholds and planning (on the frames a plan
 * followed); each band's top is the sum up to it, the last one's the frame's cycle_ms. */
export function cyclePlot(host, frames) {
  const parts = [['estimation', 'estimation_ms'], ['self-filter', 'self_filter_ms'], ['perception', 'total_ms'],
    ['map', 'map_ms'], ['footholds', 'footholds_ms'], ['planning', 'planning_ms']].filter(([, c]) => frames.has(c));
  const n = frames.num('t').length;
  const sums = [];
  let acc = new Array(n).fill(0);
  for (const [, c] of parts) {
    const v = frames.num(c);
    acc = acc.map((a, i) => a + (Number.isFinite(v[i]) ? v[i] : 0));
    sums.push(acc);
  }
  // Drawn top band first, so each lower band's fill covers the one above it down to zero.
  const series = parts.map(([label], i) => {
    const colour = PALETTE[(i + 1) % PALETTE.length];
    return { label: i === 0 ? label : `+ ${label}`, values: sums[i], colour, fill: colour + '66', width: 1 };
  });
  return linePlot(host, 'the whole cycle per frame, stacked by stage (ms)', frames.num('t'), series.reverse(), { yLabel: 'ms' });
}

/** The physical robot (physics.csv): the ZMP reference against the measured centre of pressure
 * (x and y), the soles' normal forces, and the joints' torques (hip pitch, knee, ankle pitch). */
export function physicsPlots(host, ph) {
  const t = ph.num('t');
  const plots = [];
  for (const axis of ['x', 'y']) {
    plots.push(linePlot(host, `ZMP ${axis}: the controller's reference vs the measured centre of pressure (m)`, t, [
      { label: 'ZMP reference', values: ph.num(`zmp_ref_${axis}`), colour: '#1f77b4', dash: [6, 4] },
      { label: 'measured CoP', values: ph.num(`cop_${axis}`), colour: '#d62728' },
      { label: 'CoM', values: ph.num(`com_${axis}`), colour: '#222222', width: 1 },
    ], { yLabel: `${axis} (m)` }));
  }
  plots.push(linePlot(host, 'normal force per sole (N)', t, [
    { label: 'left', values: ph.num('force_left'), colour: '#2ca02c' },
    { label: 'right', values: ph.num('force_right'), colour: '#1f77b4' },
  ], { yLabel: 'N' }));
  const joints = ['l_hip_pitch', 'l_knee', 'l_ankle_pitch', 'r_hip_pitch', 'r_knee', 'r_ankle_pitch'];
  plots.push(linePlot(host, 'joint torques (N m)', t,
    joints.filter((j) => ph.has(`tau_${j}`)).map((j, i) => ({ label: j, values: ph.num(`tau_${j}`), colour: PALETTE[(i + 1) % PALETTE.length] })),
    { yLabel: 'N m' }));
  return plots;
}
