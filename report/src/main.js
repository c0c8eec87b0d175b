// polygmap run report: builds the page from the embedded data (see data.js). Every number that
// comes from run.json / suite.json is rendered in an element with data-key="<dotted path>" so the
// browser test can check it against the file.
import './style.css';
import { readEmbedded, runModel, fmt } from './data.js';
import { createView } from './view3d.js';
import { odometryPlots, footTrackingPlots, stepErrorPlot, perceptionPlot, cyclePlot, physicsPlots, linePlot } from './plots.js';

const h = (tag, attrs = {}, ...children) => {
  const el = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') el.className = v;
    else if (k.startsWith('data-')) el.setAttribute(k, v);
    else el[k] = v;
  }
  for (const c of children) if (c !== null && c !== undefined) el.append(c);
  return el;
};

function get(obj, path) {
  return path.split('.').reduce((o, k) => (o === null || o === undefined ? undefined : o[k]), obj);
}

/** A table cell showing root[path] with `d` decimals (booleans and strings as they are). */
function cell(root, path, d = 1) {
  const v = get(root, path);
  const text = typeof v === 'number' ? fmt(v, d) : v === undefined ? '–' : String(v);
  return h('td', { 'data-key': path, class: typeof v === 'string' ? 't' : '' }, text);
}

function table(headers, rows, cls = '') {
  return h('table', { class: cls },
    h('thead', {}, h('tr', {}, ...headers.map((x) => h('th', {}, x)))),
    h('tbody', {}, ...rows.map((r) => h('tr', {}, ...r.map((c) => (c instanceof HTMLElement ? c
      : h('td', { class: Number.isNaN(Number(c)) ? 't' : '' }, String(c))))))));
}

function section(title, ...children) {
  return h('section', {}, h('h2', {}, title), ...children);
}

function note(text) { return h('p', { class: 'note' }, text); }

// --- single run ----------------------------------------------------------------------------
function renderRun(app, data) {
  const m = runModel(data);
  const r = m.run;
  document.title = `polygmap report: ${r.scenario} ${r.gait}`;
  app.append(h('header', {},
    h('h1', {}, 'polygmap climb: ', h('span', { 'data-key': 'scenario' }, r.scenario), ' · gait ',
      h('span', { 'data-key': 'gait' }, r.gait), ' · ', h('span', { 'data-key': 'robot' }, r.robot || 'kinematic'), ' robot',
      r.map_from_truth ? ' · planned on the true treads' : ''),
    h('p', { class: r.success ? 'ok' : 'fail' },
      h('strong', {}, r.success ? 'SUCCESS' : r.safe_stop ? 'FAILURE (safe stop)' : 'FAILURE'), ' — ',
      h('span', { 'data-key': 'reason' }, r.reason))));

  app.append(section('Table I (this run)',
    table(['scenario', 'gait', 'success', 'T (s)', 'steps', 'perception FPS', 'e_m (mm)'], [[
      r.scenario, r.gait, cell(r, 'success'), cell(r, 'table1.T_s', 1), cell(r, 'table1.steps', 0), cell(r, 'table1.perception_fps', 1),
      cell(r, 'table1.e_m_mm', 1)]], 'table1'),
    h('details', {}, h('summary', {}, 'all metrics'),
      table(['metric', 'value'], Object.keys(r.metrics || {}).map((k) => {
        const v = r.metrics[k];
        return [k, cell(r, `metrics.${k}`, Number.isInteger(v) ? 0 : 3)];
      }), 'metrics'))));

  // 3D view
  const canvasHost = h('div', { class: 'view3d', id: 'view3d' });
  const layersHost = h('div', { class: 'layers' });
  const slider = h('input', { type: 'range', id: 'time-slider', min: 0, max: 1, step: 0.01, value: 0 });
  const tLabel = h('span', { class: 'tlabel', id: 'time-label' }, 't = 0.00 s');
  const play = h('button', { id: 'play' }, '▶ play');
  const miss = m.missing.length ? note(`Not in this run folder: ${m.missing.join(', ')}.`) : null;
  app.append(section('3D view', h('div', { class: 'controls' }, play, slider, tLabel), layersHost, canvasHost,
    note('Drag to orbit, wheel to zoom, right-drag to pan. Stairs, executed steps and true foot/base paths are in the true world; ' +
      'map polygons, footholds, planned steps and odom_fused in the odometry frame the robot planned in.'), miss));
  const view = createView(canvasHost, layersHost, m);
  const legend = h('div', { class: 'legend' });
  for (const item of view.legend) {
    legend.append(h('span', {}, h('i', { style: `background:${item.colour}` }), ' ' + item.label));
  }
  canvasHost.after(legend);
  const [t0, t1] = view.tRange;
  slider.min = t0; slider.max = t1; slider.value = t1;
  const setT = (t) => { tLabel.textContent = `t = ${t.toFixed(2)} s`; view.setTime(t); };
  slider.addEventListener('input', () => setT(Number(slider.value)));
  let playing = null;
  play.addEventListener('click', () => {
    if (playing) { cancelAnimationFrame(playing); playing = null; play.textContent = '▶ play'; return; }
    let t = Number(slider.value) >= t1 ? t0 : Number(slider.value), last = performance.now();
    play.textContent = '❚❚ pause';
    const tick = (now) => {
      t = Math.min(t1, t + (now - last) / 1000 * 2);  // 2x real time
      last = now;
      slider.value = t;
      setT(t);
      if (t < t1) playing = requestAnimationFrame(tick); else { playing = null; play.textContent = '▶ play'; }
    };
    playing = requestAnimationFrame(tick);
  });
  setT(t1);

  // plots
  const plots = h('div', { class: 'plots' });
  app.append(section('Odometry against ground truth (paper Fig. 4)', plots));
  if (m.traj && m.traj.length) odometryPlots(plots, m.traj); else plots.append(note('trajectories.csv missing'));

  const fig8 = h('div', { class: 'plots' });
  const sideSel = h('select', { id: 'fig8-side' }, h('option', { value: 'left' }, 'left foot'), h('option', { value: 'right' }, 'right foot'));
  app.append(section('Foot tracking: desired vs actual (paper Fig. 8)', h('div', { class: 'controls' }, sideSel), fig8));
  let fig8Plots = [];
  const drawFig8 = () => {
    fig8Plots.forEach((p) => p.destroy());
    fig8.replaceChildren();
    fig8Plots = m.traj && m.traj.length ? footTrackingPlots(fig8, m.traj, sideSel.value) : [];
  };
  sideSel.addEventListener('change', drawFig8);
  drawFig8();

  const stepHost = h('div', { class: 'plots' });
  app.append(section('Footstep error per step', stepHost));
  if (m.steps && m.steps.length) stepErrorPlot(stepHost, m.steps); else stepHost.append(note('no executed steps'));

  if (r.robot === 'physics') {
    const ph = r.physics || {};
    const physHost = h('div', { class: 'plots', id: 'physics-plots' });
    app.append(section('Physical robot: balance, forces and torques',
      table(['largest torque / limit', 'demanded / limit', 'at joint', 'sole sinkage (mm)', 'edge-contact ticks', 'steps with edge contacts', 'touchdowns (early, late)', 'longest touchdown wait (ms)'], [[
        cell(r, 'physics.max_torque_ratio', 2), cell(r, 'physics.max_demand_ratio', 2), cell(r, 'physics.max_torque_joint'),
        cell(r, 'physics.max_sole_penetration_mm', 2), cell(r, 'physics.edge_contact_ticks', 0), cell(r, 'metrics.edge_contact_steps', 0),
        `${ph.touchdowns ?? '–'} (${ph.early_touchdowns ?? '–'}, ${ph.late_touchdowns ?? '–'})`, cell(r, 'physics.max_touchdown_delay_ms', 0)]], 'physics'),
      physHost));
    if (m.physics && m.physics.length) physicsPlots(physHost, m.physics); else physHost.append(note('physics.csv missing'));
  }

  const percHost = h('div', { class: 'plots', id: 'perception-plots' });
  app.append(section('Perception time per frame, by stage', percHost));
  const mean = r.metrics && r.metrics.perception_fps_wall > 0 ? 1000 / r.metrics.perception_fps_wall : NaN;
  if (m.frames && m.frames.length) {
    perceptionPlot(percHost, m.frames);
    if (m.frames.has('cycle_ms')) cyclePlot(percHost, m.frames);
  }
  else percHost.append(note(`Per-frame stage times are not in this run (no frames.csv). Mean perception time per frame: ${fmt(mean, 2)} ms (from metrics.perception_fps_wall).`));

  // steps table
  if (m.steps && m.steps.length) {
    const s = m.steps;
    const cols = ['index', 'plan', 'side', 't_touchdown', 'error_mm', 'support', 'surface_id', 'planned_height', 'true_height', 'edge_contacts', 'failure']
      .filter((c) => s.has(c));
    const rows = [];
    for (let i = 0; i < s.length; ++i) {
      rows.push(cols.map((c) => {
        const v = s.str(c)[i];
        const td = h('td', {}, v);
        if (c === 'failure' && v) td.className = 'fail';
        return td;
      }));
    }
    app.append(section('Steps', h('details', {}, h('summary', {}, `${s.length} executed steps (steps.csv)`), table(cols, rows, 'steps'))));
  }
}

// --- suite ------------------------------------------------------------------------------------
function renderSuite(app, data) {
  const s = data.suite;
  document.title = `polygmap suite report: ${s.n} runs, seed ${s.seed}`;
  app.append(h('header', {}, h('h1', {}, 'polygmap suite: ', h('span', { 'data-key': 'n' }, String(s.n)), ' randomised staircases, seed ',
    h('span', { 'data-key': 'seed' }, String(s.seed)))));
  app.append(section('Summary',
    table(['runs', 'succeeded', 'success rate (%)', 'e_m p50 (mm)', 'e_m p90 (mm)', 'e_m p99 (mm)', 'e_m max (mm)', 'perception p50 (Hz)', 'perception min (Hz)'], [[
      cell(s, 'n', 0), cell(s, 'succeeded', 0), cell(s, 'success_rate_pct', 1), cell(s, 'e_m_mm.p50', 1), cell(s, 'e_m_mm.p90', 1),
      cell(s, 'e_m_mm.p99', 1), cell(s, 'e_m_mm.max', 1), cell(s, 'perception_hz.p50', 1), cell(s, 'perception_hz.min', 1)]], 'table1')));
  const cases = s.cases || [];
  const plotHost = h('div', { class: 'plots' });
  app.append(section('e_m per case', plotHost));
  if (cases.length) {
    linePlot(plotHost, 'max footstep error e_m per case (mm)', cases.map((c) => c.index), [
      { label: 'e_m (mm), success', values: cases.map((c) => (c.success ? c.e_m_mm ?? null : null)), colour: '#2ca02c' },
      { label: 'e_m (mm), failure', values: cases.map((c) => (!c.success ? c.e_m_mm ?? null : null)), colour: '#d62728' },
    ], { xLabel: 'case', yLabel: 'mm', bars: true });
  }
  const failures = cases.map((c, i) => [c, i]).filter(([c]) => !c.success);
  app.append(section(`Failures (${failures.length})`, failures.length
    ? table(['case', 'seed', 'gait', 'staircase', 'reason', 'rerun'], failures.map(([c, i]) => [
      cell(s, `cases.${i}.index`, 0), cell(s, `cases.${i}.seed`, 0), c.gait, c.desc, cell(s, `cases.${i}.reason`), c.scenario || '']), 'failures')
    : note('none')));
  app.append(section('All cases', h('details', {}, h('summary', {}, `${cases.length} cases`),
    table(['case', 'seed', 'gait', 'success', 'T (s)', 'steps', 'perception (Hz)', 'e_m (mm)', 'staircase'], cases.map((c, i) => [
      cell(s, `cases.${i}.index`, 0), cell(s, `cases.${i}.seed`, 0), c.gait, cell(s, `cases.${i}.success`), cell(s, `cases.${i}.T_s`, 1),
      cell(s, `cases.${i}.steps`, 0), cell(s, `cases.${i}.perception_hz`, 1), cell(s, `cases.${i}.e_m_mm`, 1), c.desc]), 'cases'))));
}

function main() {
  const app = document.getElementById('app');
  app.replaceChildren();
  const data = readEmbedded();
  if (data.kind === 'suite') renderSuite(app, data); else renderRun(app, data);
  app.append(h('footer', {}, `generated by polygmap report from ${data.source || 'a run folder'}`));
  document.body.dataset.ready = '1';
}

try {
  main();
} catch (e) {
  document.body.dataset.ready = 'error';
  const p = document.createElement('pre');
  p.className = 'fail';
  p.textContent = `report error: ${e && e.stack ? e.stack : e}`;
  document.body.prepend(p);
  throw e;
}
