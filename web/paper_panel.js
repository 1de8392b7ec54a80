// The paper beside our runs (issue 20). Runs made by `tapsim reproduce` carry
// the tags `report:NAME` (the report that used them) and `figN` (each figure
// of the paper they feed). From those:
//
//   reportOf(run)         NAME, when the run names a valid report
//   reportLinks(name)     the report's page (/reports/NAME/index.html) and the
//                         runs table filtered on its tag, for the runs table
//   PaperPanels           on a run page, one panel per figure: the paper's
//                         caption and what it says, and every number it quotes
//                         for that figure, with ours from the report's
//                         report.json (error and verdict) when this server
//                         serves the report (tapsim-server --reports-dir), the
//                         paper's alone when it does not; and the other runs
//                         behind the same figure in that report
//
// The paper's values come from /static/paper_values.json, the embedded copy of
// report/paper_values.json (the one source of them; none are written here).
//
// Test hooks: #paper-card data-figures ("fig2,fig4"), each panel
// section[data-figure] with data-report ("shown", "missing", "none", "error"),
// each quoted row tr[data-quoted] with data-paper and data-ours, and each other
// run [data-other-run] (a link unless this server has no run of that name) with
// data-here ("same", "other", "absent", "unknown": see checkRuns).
(function (T) {
  'use strict';

  const { $, el, request, getJson, ApiError } = T;

  // A report name: what tapsim-server serves (server/http/report_files.h).
  const REPORT_NAME = /^[A-Za-z0-9._-]{1,48}$/;
  const validReport = (name) => REPORT_NAME.test(name) && /[^.]/.test(name);
  const FIGURE_TAG = /^fig([1-7])$/;
  const RUN_NAME = /^runs\/(\d+)$/;
  // The report's other runs looked up on this server at most (GET /v1/runs/N).
  const MAX_CHECKED_RUNS = 50;
  // Spec hashes agree when one is a prefix of the other (a report may shorten
  // them); a missing one agrees with anything.
  const sameHash = (a, b) => !a || !b || a.startsWith(b) || b.startsWith(a);

  function reportOf(run) {
    for (const tag of (run && run.tags) || []) {
      if (tag.startsWith('report:') && validReport(tag.slice(7))) return tag.slice(7);
    }
    return '';
  }
  function figuresOf(run) {
    return ((run && run.tags) || []).filter((t) => FIGURE_TAG.test(t))
      .sort((a, b) => Number(a.slice(3)) - Number(b.slice(3)))
      .filter((t, i, all) => all.indexOf(t) === i);
  }
  const reportUrl = (name, file) => `/reports/${encodeURIComponent(name)}/${file}`;

  // The runs table's cell: the report's page, and its runs.
  function reportLinks(name) {
    const tag = `report:${name}`;
    return el('span', { class: 'report-links' },
      el('a', { href: reportUrl(name, 'index.html'), class: 'report-link', 'data-report': name,
        title: `the report of tapsim reproduce that used this run`, text: name }),
      ' ',
      el('a', { href: `#/?${new URLSearchParams({ tag })}`, class: 'muted', title: `runs tagged ${tag}`, text: '(runs)' }));
  }

  // What the paper says of a quoted number: its value, text or range, with
  // the tolerance that decides agreement.
  function paperValue(q) {
    if (q.paper !== undefined) return String(q.paper);
    if (q.paper_text !== undefined) return String(q.paper_text);
    if (q.paper_low !== undefined) return `${q.paper_low} to ${q.paper_high}`;
    return '–';
  }
  function tolerance(q) {
    if (q.tolerance !== undefined) return `± ${q.tolerance}${q.tolerance_kind === 'relative' ? ' (relative)' : ''}`;
    if (q.tolerance_points !== undefined) return `± ${q.tolerance_points} point${q.tolerance_points === 1 ? '' : 's'}`;
    return '';
  }

  let paperValues = null;  // the parsed paper_values.json, loaded once
  async function loadPaperValues() {
    if (!paperValues) paperValues = await getJson('/static/paper_values.json');
    return paperValues;
  }

  class PaperPanels {
    // Draws into #paper-card for `run`; hidden when the run feeds no figure.
    constructor(run) {
      this.run = run;
      this.card = $('#paper-card');
      this.box = $('#paper-panels');
      this.figures = figuresOf(run);
      this.report = reportOf(run);
      this.card.hidden = this.figures.length === 0;
      this.card.dataset.figures = this.figures.join(',');
      this.box.textContent = '';
      $('#paper-note').textContent = '';
    }

    // Resolves once everything is drawn (never rejects: errors are shown).
    async render() {
      if (this.figures.length === 0) return;
      let values;
      try {
        values = await loadPaperValues();
      } catch (e) {
        $('#paper-note').textContent = `The paper's values (/static/paper_values.json): ${e.message}`;
        return;
      }
      const { report, state, note } = await this.loadReport();
      this.here = report ? await this.checkRuns(report) : new Map();
      $('#paper-note').textContent = note + (report ? this.mineNote(report) : '');
      $('#paper-note').append(...this.noteLinks(state));
      for (const fig of this.figures) {
        const figure = (values.figures || []).find((f) => f.id === fig);
        const quoted = (values.quoted || []).filter((q) => q.figure === fig);
        this.box.append(this.panel(fig, figure, quoted, report, state, values.source));
      }
    }

    // The report's other runs behind this run's figures, as this server
    // knows them: run name -> "same" (its spec hash is the report's), "other"
    // (this server's run of that name is another sweep: the report was made
    // on another server), "absent" or "unknown".
    async checkRuns(report) {
      const names = new Set();
      for (const r of report.runs || []) {
        if (!r || r.run === this.run.name || !RUN_NAME.test(String(r.run))) continue;
        if ((r.figures || []).some((f) => this.figures.includes(f))) names.add(String(r.run));
      }
      const hashes = new Map((report.runs || []).filter(Boolean).map((r) => [String(r.run), String(r.spec_hash || '')]));
      const here = new Map();
      await Promise.all([...names].slice(0, MAX_CHECKED_RUNS).map(async (name) => {
        try {
          const run = await getJson(`/v1/${name}`);
          here.set(name, sameHash(run.specHash, hashes.get(name)) ? 'same' : 'other');
        } catch (e) {
          here.set(name, e instanceof ApiError && e.status === 404 ? 'absent' : 'unknown');
        }
      }));
      return here;
    }

    // Whether this run is one of the report's (by name and spec hash).
    mineNote(report) {
      const mine = (report.runs || []).find((r) => r && r.run === this.run.name);
      if (!mine) return `This run is not among the report's runs (it lists ${(report.runs || []).length}). `;
      if (!sameHash(this.run.specHash, String(mine.spec_hash || ''))) {
        return `The report's ${mine.run} has another spec hash than this run: the report was made on another server. `;
      }
      return '';
    }

    // The report's report.json: {report, state, note}.
    async loadReport() {
      const name = this.report;
      if (!name) {
        return { report: null, state: 'none', note: 'This run names no report (a run of tapsim reproduce carries the tag report:NAME): the paper\'s values alone.' };
      }
      try {
        const report = JSON.parse(await request(reportUrl(name, 'report.json'), { headers: { Accept: 'application/json' } }));
        return { report, state: 'shown', note: `Ours: from the report ${name}${report.scale ? ` (scale ${report.scale})` : ''}. ` };
      } catch (e) {
        if (e instanceof ApiError && e.status === 404) {
          return { report: null, state: 'missing', note: `The report ${name} is not on this server (it serves reports with tapsim-server --reports-dir), so only the paper's values are shown.` };
        }
        return { report: null, state: 'error', note: `The report ${name}: ${e.message}; the paper's values alone.` };
      }
    }

    noteLinks(state) {
      if (state !== 'shown') return [];
      return [el('a', { href: reportUrl(this.report, 'index.html'), text: 'Open the report' }), '.'];
    }

    panel(fig, figure, quoted, report, state, source) {
      const n = fig.slice(3);
      const section = el('section', { class: 'paper-panel', 'data-figure': fig, 'data-report': state });
      section.append(el('h3', { text: `Fig. ${n} of the paper` }));
      if (figure) {
        section.append(el('p', { class: 'caption', text: figure.caption || '' }));
        const says = el('ul', { class: 'paper-says' });
        for (const s of figure.paper_says || []) says.append(el('li', { text: s }));
        section.append(says);
      } else {
        section.append(el('p', { class: 'note', text: `paper_values.json has no ${fig}.` }));
      }
      section.append(this.quotedTable(fig, quoted, report));
      if (report) {
        section.append(this.otherRuns(fig, report));
        section.append(el('p', { class: 'note' },
          el('a', { href: reportUrl(this.report, `fig${n}.png`), text: `The report's Fig. ${n} (PNG)` }),
          ', ', el('a', { href: reportUrl(this.report, `fig${n}.svg`), text: 'SVG' }),
          source ? `; paper: ${source}.` : '.'));
      } else if (source) {
        section.append(el('p', { class: 'note', text: `Paper: ${source}.` }));
      }
      return section;
    }

    // Every number the paper quotes for `fig`, and ours beside it from the
    // report's rows (rows of the report with no quoted entry come last).
    quotedTable(fig, quoted, report) {
      const rows = report ? (report.rows || []).filter((r) => r && r.figure === fig) : [];
      const byId = new Map(rows.map((r) => [r.id, r]));
      const table = el('table', { class: 'quoted' });
      const head = ['What', 'Paper', 'Tolerance'];
      if (report) head.push('Ours', 'Error', 'Verdict', 'Why');
      table.append(el('thead', {}, el('tr', {}, ...head.map((h) => el('th', { text: h })))));
      const body = el('tbody');
      const add = (id, what, paper, tol, row) => {
        const tr = el('tr', { 'data-quoted': id, 'data-paper': paper, 'data-ours': row ? String(row.ours || '') : '' },
          el('td', { class: 'wrap', text: what }),
          el('td', { class: 'num', text: paper }),
          el('td', { class: 'num', text: tol }));
        if (report) {
          const verdict = row ? String(row.verdict || '') : '';
          tr.append(el('td', { class: 'num', text: row ? String(row.ours || '–') : 'not in the report' }),
            el('td', { class: 'num', text: row ? String(row.error || '') : '' }),
            el('td', {}, el('span', { class: `verdict verdict-${verdict.replace(/[^a-z]/g, '')}`, text: verdict })),
            el('td', { class: 'wrap', text: row ? String(row.why || '') : '' }));
        }
        body.append(tr);
      };
      for (const q of quoted) add(q.id, q.what || q.id, paperValue(q), tolerance(q), byId.get(q.id));
      const known = new Set(quoted.map((q) => q.id));
      for (const r of rows) if (!known.has(r.id)) add(String(r.id), String(r.what || r.id), String(r.paper || '–'), '', r);
      if (!body.rows.length) body.append(el('tr', {}, el('td', { colspan: String(head.length), class: 'muted', text: 'The paper quotes no number for this figure.' })));
      table.append(body);
      return table;
    }

    // The report's other runs behind `fig`, linked to their pages.
    otherRuns(fig, report) {
      const runs = (report.runs || []).filter((r) => r && (r.figures || []).includes(fig) && r.run !== this.run.name);
      const p = el('p', { class: 'other-runs' }, `Other runs behind Fig. ${fig.slice(3)} in this report: `);
      if (!runs.length) p.append('none.');
      runs.forEach((r, i) => {
        const m = RUN_NAME.exec(String(r.run));
        const what = [r.model && `model ${r.model}`, r.preset].filter(Boolean).join(', ');
        const here = this.here.get(String(r.run)) || 'unknown';
        if (i) p.append(', ');
        p.append(m && here !== 'absent' ?
          el('a', { href: `#/runs/${m[1]}`, 'data-other-run': r.run, 'data-here': here, text: r.run }) :
          el('span', { 'data-other-run': r.run, 'data-here': here, text: String(r.run) }));
        if (what) p.append(` (${what})`);
        if (here === 'absent') p.append(' – not on this server');
        if (here === 'other') p.append(' – on this server, another sweep of that name');
      });
      return p;
    }
  }

  Object.assign(T, { reportOf, figuresOf, reportLinks, PaperPanels });
})(window.tapsim = window.tapsim || {});
