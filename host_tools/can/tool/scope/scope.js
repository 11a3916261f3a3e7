// comanip-can scope's page: polls /api/poll for the board's state and the telemetry rows it has
// not seen, plots them with dygraphs (a window of the last few seconds: bounded however long the
// page stays open), and sends the controls to /api/<action>, which the tool runs as the CLI
// commands (docs/can-tool.md, "Live scope"). window.scope holds counters a test reads.
'use strict';

const POLL_MS = 200;          // 5 polls a second
const MAX_ROWS = 30000;       // per panel, whatever the window: 60 s at 500 Hz
const MAX_LOG = 100;          // events kept in the list
const JOINTS = 4;
// Row layout of /api/poll (scope_history.hpp): t, beta, law_status, lost_before, then per joint
// tau_s, tau_e, tau_d, eps.
const COL_T = 0, COL_BETA = 1, COL_JOINT0 = 4;

const scope = {
  polls: 0,         // replies received
  points: 0,        // telemetry rows received and plotted
  skipped: 0,       // rows the ring had dropped before the page asked (a hidden tab)
  next: 0,          // the last row number received
  session: null,    // the tool's run: a new one restarts the plots
  state: null,      // the latest state object
  lastResult: null, // the latest command's reply
  commands: 0,      // replies to commands
  graphs: [],
  errors: 0,
  beta: null,       // β of the latest row (the board's telemetry)
};
window.scope = scope;

const $ = (id) => document.getElementById(id);
let betaRows = [];
let jointRows = [[], [], [], []];
let events = [];  // {t, label}
let lastT = 0;

function logEvent(label, t) {
  const time = (t === undefined ? lastT : t);
  events.push({t: time, label});
  while (events.length > MAX_LOG) events.shift();
  const li = document.createElement('li');
  li.textContent = `${time.toFixed(2)} s  ${label}`;
  const log = $('log');
  log.insertBefore(li, log.firstChild);
  while (log.children.length > MAX_LOG) log.removeChild(log.lastChild);
}

function showError(text) {
  const e = $('error');
  e.hidden = !text;
  e.textContent = text || '';
}

// Dashed vertical lines at the events, in every panel.
function underlay(ctx, area, g) {
  const [x0, x1] = g.xAxisRange();
  ctx.save();
  ctx.strokeStyle = '#888';
  ctx.setLineDash([4, 4]);
  for (const e of events) {
    if (e.t < x0 || e.t > x1) continue;
    const x = g.toDomXCoord(e.t);
    ctx.beginPath();
    ctx.moveTo(x, area.y);
    ctx.lineTo(x, area.y + area.h);
    ctx.stroke();
  }
  ctx.restore();
}

function makeGraphs() {
  if (typeof Dygraph !== 'function') {
    showError('dygraphs did not load (/dygraphs/dygraph.min.js): install Debian\'s libjs-dygraphs, or give ' +
              'comanip-can scope --dygraphs DIR');
    return;
  }
  const common = {xlabel: 't (s)', legend: 'always', underlayCallback: underlay, animatedZooms: false,
                  connectSeparatedPoints: false, labelsSeparateLines: false};
  scope.graphs.push(new Dygraph($('plot-beta'), [[0, null]], Object.assign({}, common, {
    labels: ['t', 'β'], ylabel: 'β', valueRange: [0, 1.05], colors: ['#333']})));
  for (let j = 0; j < JOINTS; ++j) {
    const unit = j === JOINTS - 1 ? 'N' : 'N·m';
    scope.graphs.push(new Dygraph($(`plot-joint${j + 1}`), [[0, null, null, null, null]], Object.assign({}, common, {
      labels: ['t', `τ_s${j + 1}`, `τ_e${j + 1}`, `τ_d${j + 1}`, `ε_τ${j + 1}`],
      ylabel: unit, y2label: `ε_τ (${unit})`,
      colors: ['#1f77b4', '#d62728', '#2ca02c', '#9467bd'],
      series: {[`τ_d${j + 1}`]: {strokePattern: [6, 3]}, [`ε_τ${j + 1}`]: {axis: 'y2'}},
      axes: {y2: {independentTicks: true}},
    })));
  }
}

function trim(rows, windowS) {
  const from = lastT - windowS;
  let k = 0;
  while (k < rows.length && rows[k][0] < from) ++k;
  k = Math.max(k, rows.length - MAX_ROWS);
  if (k > 0) rows.splice(0, k);
}

function redraw() {
  if (scope.graphs.length === 0 || $('pause').checked) return;
  if (betaRows.length === 0) return;
  scope.graphs[0].updateOptions({file: betaRows});
  for (let j = 0; j < JOINTS; ++j) scope.graphs[j + 1].updateOptions({file: jointRows[j]});
}

function addRows(rows) {
  const windowS = Number($('window').value);
  for (const r of rows) {
    const t = r[COL_T];
    betaRows.push([t, r[COL_BETA]]);
    for (let j = 0; j < JOINTS; ++j) {
      const c = COL_JOINT0 + 4 * j;
      jointRows[j].push([t, r[c], r[c + 1], r[c + 2], r[c + 3]]);
    }
    lastT = t;
  }
  trim(betaRows, windowS);
  for (const rowsJ of jointRows) trim(rowsJ, windowS);
  if (scope.graphs.length > 0) scope.points += rows.length;
}

let previous = {};
function showState(s) {
  if (s.session !== scope.session) {
    if (scope.session !== null) logEvent('the tool restarted: plots cleared');
    scope.session = s.session;
    betaRows = []; jointRows = [[], [], [], []]; events = [];
    scope.next = 0;
  }
  scope.state = s;
  $('where').textContent = s.where;
  $('firmware').textContent = 'firmware ' + s.firmware;
  const state = s.state || 'no heartbeat yet';
  $('state').textContent = state;
  $('state').className = 'state ' + (s.state || '');
  $('present').textContent = s.present ? '' : '(LOST: no heartbeat for 350 ms)';
  $('faults').textContent = s.faults || '?';
  $('flags').textContent = s.flags || '?';
  $('law').textContent = s.samples > 0 ? s.law_status : '?';
  $('uptime').textContent = s.uptime_s === undefined ? '?' : s.uptime_s.toFixed(1);
  $('rate').textContent = s.rate_Hz;
  $('rate-note').textContent = s.rate_note ? `(${s.rate_note})` : '';
  $('samples').textContent = s.samples;
  $('lost').textContent = s.lost;
  $('points').textContent = scope.points;
  if (s.state !== previous.state) logEvent(`state ${previous.state || '-'} → ${state}`);
  if (s.faults !== previous.faults && s.faults !== undefined) logEvent(`faults: ${s.faults}`);
  if (s.ending) showError('the scope has ended (comanip-can scope stopped): the page no longer updates');
  previous = s;
}

let lastBeta = null;
async function poll() {
  try {
    const r = await fetch(`/api/poll?after=${scope.next}`, {cache: 'no-store'});
    if (!r.ok) throw new Error(`HTTP ${r.status}`);
    const d = await r.json();
    showState(d.state);
    if (d.next >= scope.next) {
      addRows(d.rows);
      scope.next = d.next;
    }
    scope.skipped += d.skipped;
    if (d.rows.length > 0) {
      const beta = d.rows[d.rows.length - 1][COL_BETA];
      scope.beta = beta;
      $('beta').textContent = beta.toFixed(4);
      if (lastBeta !== null && Math.abs(beta - lastBeta) > 0.02) logEvent(`β ${lastBeta.toFixed(3)} → ${beta.toFixed(3)}`);
      if (lastBeta === null || Math.abs(beta - lastBeta) > 0.02) lastBeta = beta;
    }
    scope.polls += 1;
    redraw();
    if (d.state.ending) return;
    if (!d.state.ending && $('error').textContent.startsWith('the tool')) showError('');
  } catch (e) {
    scope.errors += 1;
    showError(`the tool does not answer (${e.message}): is comanip-can scope still running?`);
  }
  setTimeout(poll, POLL_MS);
}

const buttons = ['arm', 'disarm', 'clear', 'beta-set', 'ramp'];
async function command(action, params) {
  for (const b of buttons) $(b).disabled = true;
  const res = $('result');
  res.className = 'result';
  res.textContent = `${action}…`;
  try {
    const r = await fetch(`/api/${action}`, {
      method: 'POST',
      headers: {'X-Comanip-Scope': '1', 'Content-Type': 'application/x-www-form-urlencoded'},
      body: new URLSearchParams(params || {}),
    });
    const d = await r.json();
    scope.lastResult = d;
    scope.commands += 1;
    // The CLI's own output: its success line, or its refusal with the board's reason.
    res.className = 'result ' + (d.ok ? 'ok' : 'refused');
    res.textContent = d.ok ? d.out : `exit ${d.exit}: ${d.err}`;
    logEvent(`${d.command || action}: ${d.ok ? 'done' : 'exit ' + d.exit}`);
  } catch (e) {
    scope.lastResult = {ok: false, exit: -1, err: e.message};
    res.className = 'result refused';
    res.textContent = `no answer: ${e.message}`;
  } finally {
    for (const b of buttons) $(b).disabled = false;
  }
}

$('arm').onclick = () => command('arm');
$('disarm').onclick = () => command('disarm');
$('clear').onclick = () => command('clear');
$('beta-set').onclick = () => command('beta', {value: $('beta-value').value});
$('ramp').onclick = () => command('ramp', {value: $('ramp-value').value, over: $('ramp-over').value});
$('window').onchange = () => {
  const w = Number($('window').value);
  trim(betaRows, w);
  for (const rowsJ of jointRows) trim(rowsJ, w);
  redraw();
};

makeGraphs();
poll();
