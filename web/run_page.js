// One run's page (#/runs/N): header, progress and ETA, phi and arches against
// epsilon, the paper's values for the figures a reproduce run feeds
// (paper_panel.js), phi against tap and the final packing of a chosen point,
// downloads, point summaries. Live while the run is not final: it follows
// GET /v1/runs/N:watch (server-sent events; EventSource resumes with
// Last-Event-ID) and redraws at most every REDRAW_MS.
(function (T) {
  'use strict';

  const {
    FINAL_STATES, $, num, est, finite, modelOf,
    fmt, fmtPm, fmtTime, fmtDuration, fmtInt, fmtPercent,
    el, bar, stateBadge, request, getJson, showMessage,
    drawPlot, parseXyz, drawPacking, PaperPanels,
  } = T;

  const SAMPLE_PAGE_SIZE = 10000;
  const MAX_SAMPLE_PAGES = 50;
  const REDRAW_MS = 400;
  const COLORS = {
    phi: '#1f5fbf', phiHalf: '#d9822b', arches: '#7b3fb0', size: '#1e7b34',
  };

  class RunPage {
    constructor(id) {
      this.id = id;
      this.base = `/v1/runs/${id}`;
      this.run = null;
      this.summaries = new Map();  // point -> PointSummary
      this.tasks = new Map();      // task name -> TaskProgress
      this.point = null;           // the chosen point
      this.samples = new Map();    // tap -> Sample of the chosen point
      this.packingShown = false;
      this.lastSeq = 0;
      this.stopped = false;
      this.dirty = new Set();
      $('#run-view').hidden = false;
      $('#paper-card').hidden = true;
      for (const c of document.querySelectorAll('#run-view .plot')) c.dataset.points = '0';
      $('#point-select').onchange = (e) => this.choosePoint(Number(e.target.value));
      this.start();
    }

    stop() {
      this.stopped = true;
      if (this.events) this.events.close();
      clearInterval(this.ticker);
      clearTimeout(this.redrawTimer);
      $('#run-view').hidden = true;
    }

    async start() {
      try {
        const res = await getJson(`${this.base}/points`);
        if (this.stopped) return;
        showMessage('');
        this.run = res.run;
        for (const s of res.summaries || []) this.summaries.set(num(s.point), s);
      } catch (e) {
        if (this.stopped) return;
        showMessage(`Run ${this.id}: ${e.message}`);
        $('#run-header').textContent = '';
        document.body.dataset.ready = '1';
        return;
      }
      this.renderAll();
      // The paper's values for the figures this run feeds (paper_panel.js).
      const paper = new PaperPanels(this.run).render();
      await Promise.all([this.choosePoint(this.defaultPoint()), paper]);
      if (this.stopped) return;  // left the page meanwhile
      if (!FINAL_STATES.has(this.run.state)) this.watch();
      this.ticker = setInterval(() => { if (!this.isFinal()) this.renderProgress(); }, 1000);
      document.body.dataset.ready = '1';
    }

    isFinal() { return this.run && FINAL_STATES.has(this.run.state); }
    spec() { return (this.run && this.run.spec) || {}; }
    intensities() { return (this.spec().intensities || []).map(num); }

    // The finished point with the most arches (the most to see in its
    // packing), else the first finished one, else the one being tapped.
    defaultPoint() {
      const done = this.sortedSummaries();
      if (done.length) {
        let best = done[0];
        for (const s of done) if (est(s.arches).mean > est(best.arches).mean) best = s;
        return num(best.point);
      }
      for (const t of this.tasks.values()) if (t.state === 'LEASED') return num(t.currentPoint);
      return 0;
    }

    // ---- live: the :watch event stream (server-sent events) ----

    watch() {
      const es = new EventSource(`${this.base}:watch?includeSamples=true`);
      this.events = es;
      const handle = (msg) => {
        let ev;
        try { ev = JSON.parse(msg.data); } catch (_) { return; }
        this.onEvent(ev);
      };
      for (const name of ['snapshot', 'progress', 'samples', 'summary', 'run', 'message']) {
        es.addEventListener(name, handle);
      }
      es.onopen = () => { this.streamNote = ''; this.schedule('progress'); };
      // A lost connection, or the server's own "event: error" (it is shutting
      // down: EventSource reconnects with Last-Event-ID; a 4xx will not mend).
      es.onerror = (msg) => {
        if (this.stopped || this.isFinal()) return;
        let error = null;
        try { error = msg && msg.data ? JSON.parse(msg.data).error : null; } catch (_) { /* none */ }
        if (error && error.code >= 400 && error.code < 500) {
          es.close();
          showMessage(`Live updates: ${error.message}`);
        }
        this.streamNote = es.readyState === EventSource.CLOSED ?
          'live updates stopped (reload the page)' : 'reconnecting to the live stream…';
        this.schedule('progress');
      };
    }

    onEvent(ev) {
      const seq = num(ev.seq);
      if (ev.snapshot) {
        const snap = ev.snapshot;
        this.run = snap.run || this.run;
        this.tasks = new Map((snap.tasks || []).map((t) => [t.task, t]));
        for (const s of snap.summaries || []) this.summaries.set(num(s.point), s);
        this.lastSeq = seq;
        this.markFinishedTasks();
        ['header', 'progress', 'results', 'points'].forEach((k) => this.dirty.add(k));
      } else if (seq < this.lastSeq) {
        return;  // older than what we have (a resumed stream repeats nothing else)
      }
      this.lastSeq = Math.max(this.lastSeq, seq);
      if (ev.progress) {
        this.tasks.set(ev.progress.task, ev.progress);
        this.dirty.add('progress');
      }
      if (ev.samples) {
        for (const s of ev.samples.samples || []) {
          if (num(s.point) === this.point) this.samples.set(num(s.tap), s);
        }
        this.dirty.add('tap');
      }
      if (ev.summary) {
        this.summaries.set(num(ev.summary.point), ev.summary);
        this.markFinishedTasks();
        ['results', 'points', 'tap'].forEach((k) => this.dirty.add(k));
        if (num(ev.summary.point) === this.point && !this.packingShown) this.loadPacking(this.point);
      }
      if (ev.run) {
        this.run = ev.run;
        ['header', 'progress'].forEach((k) => this.dirty.add(k));
      }
      if (this.isFinal() && this.events) {
        this.events.close();
        this.events = null;
        this.streamNote = '';
        this.refreshFinal();
      }
      this.schedule();
    }

    // A task all of whose points have summaries has finished, even before
    // its last progress event arrives (so it no longer counts in the ETA).
    markFinishedTasks() {
      for (const t of this.tasks.values()) {
        const pts = (t.points || []).map(num);
        if (t.state === 'LEASED' && pts.length && pts.every((k) => this.summaries.has(k))) {
          t.state = 'SUCCEEDED';
          t.tapsDone = t.tapsTotal;
          this.dirty.add('progress');
        }
      }
    }

    // The stream ended with the run: one last read of every summary.
    async refreshFinal() {
      try {
        const res = await getJson(`${this.base}/points`);
        this.run = res.run;
        for (const s of res.summaries || []) this.summaries.set(num(s.point), s);
        ['header', 'progress', 'results', 'points'].forEach((k) => this.dirty.add(k));
        this.schedule();
        if (!this.packingShown && this.point !== null) this.loadPacking(this.point);
      } catch (_) { /* the page keeps what it has */ }
    }

    // Coalesces redraws: at most one every REDRAW_MS.
    schedule(what) {
      if (what) this.dirty.add(what);
      if (this.redrawTimer) return;
      this.redrawTimer = setTimeout(() => {
        this.redrawTimer = null;
        if (this.stopped) return;
        const d = this.dirty;
        this.dirty = new Set();
        if (d.has('header')) this.renderHeader();
        if (d.has('progress')) this.renderProgress();
        if (d.has('results')) { this.renderPhi(); this.renderArches(); this.renderSizes(); this.renderDownloads(); }
        if (d.has('points')) { this.renderPointsTable(); this.renderPointSelect(); }
        if (d.has('tap')) this.renderTap();
      }, REDRAW_MS);
    }

    renderAll() {
      this.renderHeader();
      this.renderProgress();
      this.renderPhi();
      this.renderArches();
      this.renderSizes();
      this.renderPointsTable();
      this.renderPointSelect();
      this.renderDownloads();
    }

    // ---- header and progress ----

    renderHeader() {
      const run = this.run, spec = this.spec();
      const h = $('#run-header');
      h.textContent = '';
      document.title = `tapsim ${run.name}${run.label ? ` – ${run.label}` : ''}`;
      h.append(el('h1', {}, `${run.name} `, stateBadge(run.state), run.label ? `  ${run.label}` : ''));
      const ints = this.intensities();
      const kind = { EPSILON: 'epsilon', EXPANSION: 'A', GAMMA: 'Gamma' }[spec.intensityKind] || '';
      const bed = [`${num(spec.particles)} particles`, spec.dim ? `${spec.dim}D` : '',
        `width ${fmt(num(spec.width))} d`, num(spec.depth) ? `depth ${fmt(num(spec.depth))} d` : '',
        (spec.boundary || '').toLowerCase().replace('_', ' ')].filter(Boolean).join(', ');
      const params = Object.entries(spec.params || {}).map(([k, v]) => `${k}=${fmt(num(v))}`).join(' ');
      const fields = [
        ['Model', `${spec.model || '?'}${spec.preset ? ` (preset ${spec.preset})` : ''}`],
        ['Owner', run.owner || '–'],
        ['Bed', bed],
        ['Created', fmtTime(run.createTime)],
        ['Intensities', `${kind} ${ints.map((x) => fmt(x)).join(', ')}`],
        ['Started', fmtTime(run.startTime)],
        ['Taps', `${num(spec.equilibrate)} to equilibrate, ${num(spec.average)} averaged, every ${num(spec.every) || 1}`],
        ['Finished', fmtTime(run.finishTime)],
        ['Protocol', (spec.protocol || '').toLowerCase()],
        ['Seed', String(spec.seed || '0')],
        ['Parameters', params || 'defaults'],
        ['Tags', (run.tags || []).join(', ') || '–'],
        ['Code', run.codeVersion || '–'],
        ['Spec hash', (run.specHash || '').slice(0, 16)],
      ];
      const dl = el('dl');
      for (const [k, v] of fields) dl.append(el('dt', { text: k }), el('dd', { text: v }));
      h.append(dl);
      if (run.error) h.append(el('p', { class: 'error', text: `Error: ${run.error}` }));
      const actions = el('div', { class: 'actions' });
      if (!this.isFinal()) actions.append(this.actionButton('Cancel run', 'cancel'));
      if (run.state === 'FAILED' || run.state === 'CANCELLED') actions.append(this.actionButton('Retry', 'retry'));
      if (actions.childNodes.length) h.append(actions);
    }

    actionButton(text, verb) {
      const b = el('button', { type: 'button', text });
      b.onclick = async () => {
        if (!window.confirm(`${text}: ${this.run.name}?`)) return;
        try {
          this.run = JSON.parse(await request(`${this.base}:${verb}`, { method: 'POST', body: '{}',
            headers: { 'Content-Type': 'application/json' } }));
          this.renderHeader();
          this.renderProgress();
          if (verb === 'retry' && !this.events) this.watch();
        } catch (e) {
          showMessage(`${text} failed: ${e.message}`);
        }
      };
      return b;
    }

    renderProgress() {
      const run = this.run;
      const tasks = [...this.tasks.values()];
      let done = num(run.tapsDone), total = num(run.tapsTotal);
      if (tasks.length && !this.isFinal()) {
        done = tasks.reduce((a, t) => a + num(t.tapsDone), 0);
        total = tasks.reduce((a, t) => a + num(t.tapsTotal), 0) || total;
      }
      const rate = tasks.filter((t) => t.state === 'LEASED' && num(t.tapsDone) < num(t.tapsTotal))
        .reduce((a, t) => a + num(t.tapsPerSecond), 0);
      const box = $('#run-progress');
      box.textContent = '';
      box.dataset.tapsDone = String(done);
      box.dataset.tapsTotal = String(total);
      box.append(bar(done, total, 'big'));
      let line = `${fmtInt(done)} / ${fmtInt(total)} taps (${fmtPercent(done, total)})`;
      let eta = '';
      if (this.isFinal()) {
        const t0 = Date.parse(run.startTime || run.createTime), t1 = Date.parse(run.finishTime);
        if (finite(t0) && finite(t1)) eta = `${run.state.toLowerCase()} after ${fmtDuration((t1 - t0) / 1000)}`;
      } else if (rate > 0) {
        line += ` · ${fmt(rate, 3)} taps/s`;
        eta = `ETA ${fmtDuration((total - done) / rate)}`;
      } else {
        eta = run.state === 'QUEUED' ? 'waiting for a worker' : 'ETA unknown (no throughput yet)';
      }
      box.append(el('div', {}, line, el('span', { class: 'eta', id: 'eta', text: eta })));
      if (this.streamNote) box.append(el('div', { class: 'note', text: this.streamNote }));
      this.renderTasks(tasks);
    }

    renderTasks(tasks) {
      const table = $('#tasks-table');
      table.hidden = tasks.length === 0;
      const body = table.tBodies[0];
      body.textContent = '';
      const now = Date.now();
      tasks.sort((a, b) => a.task.localeCompare(b.task, 'en', { numeric: true }));
      for (const t of tasks) {
        const hb = Date.parse(t.lastHeartbeatTime);
        const pts = (t.points || []).map(num);
        body.append(el('tr', { 'data-task': t.task },
          el('td', { text: t.task.replace(/^runs\/\d+\//, '') }),
          el('td', { text: pts.length > 4 ? `${pts[0]}…${pts[pts.length - 1]} (at ${num(t.currentPoint)})` : pts.join(', ') }),
          el('td', {}, stateBadge(t.state)),
          el('td', {}, bar(num(t.tapsDone), num(t.tapsTotal)), `${fmtInt(num(t.tapsDone))} / ${fmtInt(num(t.tapsTotal))}`),
          el('td', { class: 'num', text: t.state === 'LEASED' ? fmt(num(t.tapsPerSecond), 3) : '' }),
          el('td', { text: t.worker || '' }),
          el('td', { text: finite(hb) && t.state === 'LEASED' ? `${fmtDuration((now - hb) / 1000)} ago` : '' }),
          el('td', { class: 'num', text: String(num(t.attempt)) }),
          el('td', { class: 'wrap', text: t.error || '' })));
      }
    }

    // ---- results: phi and arches against epsilon ----

    sortedSummaries() {
      return [...this.summaries.values()].sort((a, b) => num(a.point) - num(b.point));
    }

    renderPhi() {
      const ss = this.sortedSummaries();
      const eps = ss.map((s) => est(s.epsilon));
      const phi = ss.map((s) => est(s.phi)), half = ss.map((s) => est(s.phiHalf));
      const measured = eps.some((e) => e.err > 0);
      drawPlot($('#phi-plot'), {
        x: { label: measured ? 'epsilon (measured)' : 'epsilon', values: eps.map((e) => e.mean), err: eps.map((e) => e.err) },
        series: [
          { label: 'phi', color: COLORS.phi, values: phi.map((e) => e.mean), err: phi.map((e) => e.err) },
          { label: 'phi (half window)', color: COLORS.phiHalf, values: half.map((e) => e.mean), err: half.map((e) => e.err), pointSize: 5 },
        ],
        axes: { y: 'packing fraction phi' },
        empty: 'No point has finished yet.',
      });
      const total = this.intensities().length;
      $('#phi-note').textContent = `${ss.length} of ${total} points finished; bars: standard error of the mean (blocking)` +
        (measured ? '; x: epsilon measured from the rise of the bed, with its error' : '') + '.';
    }

    renderArches() {
      const ss = this.sortedSummaries().filter((s) => finite(est(s.arches).mean));
      const card = $('#arches-card');
      const container = $('#arches-plot');
      if (ss.length === 0) {
        drawPlot(container, { x: { values: [] }, series: [], axes: {},
          empty: modelOf(this.run) === 'C' ? 'Model C detects no arches.' : 'No point with arches has finished yet.' });
        $('#arches-note').textContent = '';
        card.dataset.hasArches = '0';
        return;
      }
      card.dataset.hasArches = '1';
      const eps = ss.map((s) => est(s.epsilon));
      const arches = ss.map((s) => est(s.arches)), size = ss.map((s) => est(s.meanArchSize));
      const measured = eps.some((e) => e.err > 0);
      drawPlot(container, {
        x: { label: measured ? 'epsilon (measured)' : 'epsilon', values: eps.map((e) => e.mean), err: eps.map((e) => e.err) },
        series: [
          { label: 'arches per tap', color: COLORS.arches, values: arches.map((e) => e.mean), err: arches.map((e) => e.err) },
          { label: 'mean arch size', color: COLORS.size, values: size.map((e) => e.mean), err: size.map((e) => e.err), scale: 'size' },
        ],
        axes: { y: 'arches per tap', size: 'mean arch size (particles)' },
      });
      $('#arches-note').textContent = 'Left axis: number of arches per tap; right axis: mean arch size sum s² n(s) / sum s n(s).';
    }

    renderPointsTable() {
      const body = $('#points-table tbody');
      body.textContent = '';
      for (const s of this.sortedSummaries()) {
        const k = num(s.point);
        const tr = el('tr', { 'data-point': String(k) },
          el('td', {}, el('a', { href: '#', text: String(k) })),
          el('td', { class: 'num', text: fmtPm(est(s.epsilon)) }),
          el('td', { class: 'num', text: fmt(num(s.expansion)) }),
          el('td', { class: 'num', text: fmt(num(s.gamma)) }),
          el('td', { class: 'num', text: fmtPm(est(s.phi), 5) }),
          el('td', { class: 'num', text: fmtPm(est(s.phiHalf), 5) }),
          el('td', { class: 'num', text: fmtPm(est(s.arches)) }),
          el('td', { class: 'num', text: fmtPm(est(s.meanArchSize)) }),
          el('td', { class: 'num', text: fmtPm(est(s.inArches)) }),
          el('td', { class: 'num', text: String(num(s.samples)) }));
        tr.querySelector('a').onclick = (e) => { e.preventDefault(); this.choosePoint(k); };
        body.append(tr);
      }
    }

    renderPointSelect() {
      const sel = $('#point-select');
      const ints = this.intensities();
      const kind = { EPSILON: 'ε', EXPANSION: 'A', GAMMA: 'Γ' }[this.spec().intensityKind] || '';
      sel.textContent = '';
      ints.forEach((v, k) => {
        const done = this.summaries.has(k) ? '' : ' (not finished)';
        sel.append(el('option', { value: String(k), text: `${k}: ${kind} = ${fmt(v)}${done}` }));
      });
      if (this.point !== null) sel.value = String(this.point);
    }

    renderDownloads() {
      const ul = $('#downloads');
      ul.textContent = '';
      const id = this.id, b = this.base;
      const link = (href, text, file) => ul.append(el('li', {}, el('a', { href, download: file, text })));
      link(`${b}/points?format=csv`, 'Point summaries (CSV)', `run-${id}-points.csv`);
      link(`${b}/samples?format=csv`, 'Every measured tap (CSV)', `run-${id}-samples.csv`);
      link(`${b}/points`, 'Run and summaries (JSON)', `run-${id}.json`);
      link(`${b}/plot.svg`, 'phi(epsilon) plot (SVG)', `run-${id}.svg`);
      link(`${b}/plot.png`, 'phi(epsilon) plot (PNG)', `run-${id}.png`);
      if (this.point !== null) {
        const k = this.point;
        link(`${b}/samples?point=${k}&format=csv`, `Taps of point ${k} (CSV)`, `run-${id}-point-${k}-samples.csv`);
        if (this.summaries.has(k)) link(`${b}/packings/${k}`, `Final packing of point ${k} (XYZ)`, `run-${id}-point-${k}.xyz`);
      }
    }

    // ---- one point: phi against tap, final packing ----

    async choosePoint(k) {
      if (!finite(k)) return;
      this.point = k;
      this.samples = new Map();
      this.packingShown = false;
      $('#point-select').value = String(k);
      this.renderDownloads();
      this.renderSizes();
      await Promise.all([this.loadSamples(k), this.loadPacking(k)]);
    }

    async loadSamples(k) {
      let token = '';
      try {
        for (let page = 0; page < MAX_SAMPLE_PAGES; page++) {
          const q = new URLSearchParams({ point: String(k), pageSize: String(SAMPLE_PAGE_SIZE) });
          if (token) q.set('pageToken', token);
          const res = await getJson(`${this.base}/samples?${q}`);
          if (this.stopped || this.point !== k) return;
          for (const s of res.samples || []) this.samples.set(num(s.tap), s);
          token = res.nextPageToken || '';
          if (!token) break;
        }
      } catch (e) {
        $('#tap-note').textContent = `Samples: ${e.message}`;
      }
      this.renderTap();
    }

    renderTap() {
      const k = this.point;
      if (k === null) return;
      const taps = [...this.samples.keys()].sort((a, b) => a - b);
      const ss = taps.map((t) => this.samples.get(t));
      const summary = this.summaries.get(k);
      const bands = [];
      if (summary) {
        const p = est(summary.phi);
        bands.push({ scale: 'y', mean: p.mean, err: p.err, fill: 'rgba(31,95,191,0.10)', stroke: 'rgba(31,95,191,0.6)' });
      }
      drawPlot($('#tap-plot'), {
        x: { label: 'tap', values: taps },
        series: [
          { label: 'phi', color: COLORS.phi, values: ss.map((s) => num(s.phi)), pointSize: 4 },
          { label: 'phi (half window)', color: COLORS.phiHalf, values: ss.map((s) => num(s.phiHalf)), pointSize: 3 },
        ],
        axes: { y: 'phi' },
        bands,
        height: 300,
        empty: 'No measured tap yet at this point.',
      });
      const spec = this.spec();
      $('#tap-note').textContent = taps.length ?
        `${taps.length} measured taps (the averaging window starts after tap ${num(spec.equilibrate)})` +
        (summary ? '; dashed: the point\'s mean, shaded: ± its error.' : '; the point is still running.') : '';
    }

    // The chosen point's arch size distribution n(s), per measured tap: the
    // summary's counts over all its measured taps divided by their number.
    renderSizes() {
      const k = this.point;
      const summary = k === null ? undefined : this.summaries.get(k);
      const dist = (summary && summary.archSizeDistribution) || {};
      const sizes = Object.keys(dist).map(Number).filter(finite).sort((a, b) => a - b);
      const taps = summary ? num(summary.samples) : 0;
      drawPlot($('#sizes-plot'), {
        x: { label: 'arch size s (particles)', values: sizes, integer: true },
        series: [{ label: 'n(s) per tap', color: COLORS.arches, values: sizes.map((s) => num(dist[s]) / (taps || 1)) }],
        axes: { y: 'arches of size s per tap' },
        logY: true,
        height: 260,
        empty: !summary ? 'The point has not finished yet.' :
          modelOf(this.run) === 'C' ? 'Model C detects no arches.' : 'No arch at this point.',
      });
      $('#sizes-note').textContent = sizes.length ?
        `Point ${k}: arches of s particles per measured tap, over its ${taps} measured taps (log scale).` : '';
    }

    async loadPacking(k) {
      const box = $('#packing');
      const note = $('#packing-note');
      const none = (text) => {
        const c = box.querySelector('canvas');
        c.width = 0; c.height = 0; c.style.width = '0px'; c.style.height = '0px';
        box.dataset.particles = '0';
        box.dataset.arches = '0';
        note.textContent = text;
      };
      if (!this.summaries.has(k)) {
        none('No packing yet: the point has not finished.');
        return;
      }
      try {
        const text = await request(`${this.base}/packings/${k}`, { headers: { Accept: 'text/plain' } });
        if (this.stopped || this.point !== k) return;
        const bed = parseXyz(text);
        const n = drawPacking(box, bed);
        this.packingShown = true;
        const inArches = bed.particles.filter((q) => q.arch >= 0).length;
        box.querySelector('canvas').setAttribute('aria-label', `final packing of point ${k}`);
        note.textContent = `${bed.particles.length} ${bed.threeD ? 'spheres (projected on x-z)' : 'disks'} after tap ${bed.meta.taps || '?'}; ` +
          (bed.hasArches ? `${n} arches, ${inArches} particles in them (coloured by arch; lines: supports within an arch).` : 'this model records no supports, so no arches.');
        this.renderDownloads();
      } catch (e) {
        if (this.stopped || this.point !== k) return;
        none(e.status === 404 ? 'No packing for this point.' : `Packing: ${e.message}`);
      }
    }
  }

  Object.assign(T, { RunPage });
})(window.tapsim = window.tapsim || {});
