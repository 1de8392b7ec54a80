// The runs table (#/ and #/?state=...&model=...): one row per run, filters
// turned into ListRuns' filter language, refreshed every few seconds. A run
// tagged report:NAME (tapsim reproduce) links to that report and to the runs
// of its tag (paper_panel.js).
(function (T) {
  'use strict';

  const {
    $, num, runId, modelOf, fmtTime, fmtPercent,
    el, bar, stateBadge, getJson, showMessage, reportOf, reportLinks,
  } = T;

  const RUNS_PAGE_SIZE = 100;
  const RUNS_REFRESH_MS = 5000;

  // ListRuns' filter (server/run_filter.h): KEY=VALUE terms, ANDed; free text
  // is quoted with \" and \\ escaped.
  const quote = (s) => `"${s.replace(/[\\"]/g, '\\$&')}"`;
  function buildFilter(f) {
    const terms = [];
    if (f.state) terms.push(`state=${f.state}`);
    if (f.model) terms.push(`model=${f.model}`);
    if (f.owner) terms.push(`owner=${quote(f.owner)}`);
    if (f.label) terms.push(`label=${quote(f.label)}`);
    if (f.tag) terms.push(`tag=${quote(f.tag)}`);
    return terms.join(' ');
  }
  const FILTER_KEYS = ['state', 'model', 'owner', 'label', 'tag'];

  class RunsPage {
    constructor(query) {
      this.form = $('#run-filters');
      this.filters = {};
      for (const k of FILTER_KEYS) {
        this.filters[k] = query.get(k) || '';
        this.form.elements[k].value = this.filters[k];
      }
      this.rows = 0;
      this.stopped = false;
      this.form.onsubmit = (e) => { e.preventDefault(); this.apply(); };
      $('#filters-clear').onclick = () => { this.form.reset(); this.apply(); };
      $('#runs-more').onclick = () => this.load(this.nextToken, true);
      $('#runs-view').hidden = false;
      this.load('', false).then(() => { document.body.dataset.ready = '1'; });
      this.timer = setInterval(() => this.refresh(), RUNS_REFRESH_MS);
    }

    stop() {
      this.stopped = true;
      clearInterval(this.timer);
      $('#runs-view').hidden = true;
    }

    apply() {
      const q = new URLSearchParams();
      for (const k of FILTER_KEYS) {
        const v = this.form.elements[k].value.trim();
        if (v) q.set(k, v);
      }
      const hash = q.toString() ? `#/?${q}` : '#/';
      if (location.hash !== hash) location.hash = hash; else T.route();
    }

    // Reloads what is shown (all loaded pages at once, up to the maximum page).
    refresh() {
      if (document.hidden || this.stopped) return;
      this.load('', false, Math.min(1000, Math.max(RUNS_PAGE_SIZE, this.rows)));
    }

    async load(token, append, pageSize = RUNS_PAGE_SIZE) {
      const filter = buildFilter(this.filters);
      $('#filter-text').textContent = filter ? `filter: ${filter}` : '';
      const q = new URLSearchParams({ pageSize: String(pageSize) });
      if (filter) q.set('filter', filter);
      if (token) q.set('pageToken', token);
      try {
        const res = await getJson(`/v1/runs?${q}`);
        if (this.stopped) return;
        showMessage('');
        this.render(res.runs || [], append);
        this.nextToken = res.nextPageToken || '';
        $('#runs-more').hidden = !this.nextToken;
      } catch (e) {
        if (!this.stopped) showMessage(`Listing runs failed: ${e.message}`);
      }
    }

    render(runs, append) {
      const body = $('#runs-table tbody');
      if (!append) body.textContent = '';
      for (const run of runs) body.append(this.row(run));
      this.rows = body.rows.length;
      $('#runs-empty').hidden = this.rows > 0;
    }

    row(run) {
      const id = runId(run.name);
      const spec = run.spec || {};
      const done = num(run.tapsDone), total = num(run.tapsTotal);
      const dims = spec.dim ? ` ${spec.dim}D` : '';
      const report = reportOf(run);
      const tr = el('tr', { 'data-run': run.name, 'data-state': run.state || '' },
        el('td', {}, el('a', { href: `#/runs/${id}`, text: run.name })),
        el('td', { text: `${modelOf(run)}${dims}`, title: `${num(spec.particles)} particles` }),
        el('td', { class: 'wrap', text: run.label || '' }),
        el('td', {}, report ? reportLinks(report) : ''),
        el('td', {}, stateBadge(run.state)),
        el('td', {}, bar(done, total), fmtPercent(done, total)),
        el('td', { text: fmtTime(run.createTime), title: run.createTime || '' }),
        el('td', { text: run.owner || '' }));
      tr.onclick = (e) => { if (e.target.tagName !== 'A') location.hash = `#/runs/${id}`; };
      return tr;
    }
  }

  Object.assign(T, { RunsPage, buildFilter });
})(window.tapsim = window.tapsim || {});
