// The dashboard's shared helpers: reading proto3 JSON (protobuf's JSON mapping
// of proto/tapsim/v1/: int64 as strings, doubles maybe "NaN", default values
// omitted, so every number goes through num()), formatting, DOM building and
// HTTP calls with the server's JSON errors. Loaded first; every file of the
// dashboard shares the namespace window.tapsim.
(function (T) {
  'use strict';

  const FINAL_STATES = new Set(['SUCCEEDED', 'FAILED', 'CANCELLED']);
  const $ = (sel, root = document) => root.querySelector(sel);

  // ---- Reading proto3 JSON ------------------------------------------------

  // A double, int32 or int64 field: absent is 0; "NaN", "Infinity" and int64
  // strings become numbers.
  function num(v) {
    if (v === undefined || v === null) return 0;
    return typeof v === 'number' ? v : Number(v);
  }
  function est(e) {
    e = e || {};
    return { mean: num(e.mean), err: num(e.err), n: num(e.n) };
  }
  const finite = Number.isFinite;
  const runId = (name) => String(name || '').replace(/^runs\//, '');
  const modelOf = (run) => (run.spec && run.spec.model) || '?';

  // ---- Formatting ---------------------------------------------------------

  function fmt(x, digits = 4) {
    if (x === null || x === undefined || !finite(x)) return '–';
    return Number(x.toPrecision(digits)).toString();
  }
  function fmtPm(e, digits = 4) {
    if (!finite(e.mean)) return '–';
    return e.err > 0 ? `${fmt(e.mean, digits)} ± ${fmt(e.err, 2)}` : fmt(e.mean, digits);
  }
  const pad2 = (n) => String(n).padStart(2, '0');
  // The browser's zone as "UTC" or "UTC+01:00": a time without it is ambiguous.
  function fmtZone(d) {
    const off = -d.getTimezoneOffset();
    if (off === 0) return 'UTC';
    const a = Math.abs(off);
    return `UTC${off > 0 ? '+' : '-'}${pad2(Math.floor(a / 60))}:${pad2(a % 60)}`;
  }
  function fmtTime(ts) {
    if (!ts) return '–';
    const d = new Date(ts);
    if (isNaN(d)) return ts;
    return `${d.getFullYear()}-${pad2(d.getMonth() + 1)}-${pad2(d.getDate())} ` +
      `${pad2(d.getHours())}:${pad2(d.getMinutes())}:${pad2(d.getSeconds())} ${fmtZone(d)}`;
  }
  function fmtDuration(s) {
    if (!finite(s) || s < 0) return '–';
    s = Math.round(s);
    if (s < 60) return `${s} s`;
    if (s < 3600) return `${Math.floor(s / 60)} min ${s % 60} s`;
    if (s < 86400) return `${Math.floor(s / 3600)} h ${Math.floor((s % 3600) / 60)} min`;
    return `${Math.floor(s / 86400)} d ${Math.floor((s % 86400) / 3600)} h`;
  }
  const fmtInt = (n) => Math.round(n).toLocaleString('en-US');
  function fmtPercent(done, total) {
    return total > 0 ? `${(100 * done / total).toFixed(1)} %` : '–';
  }

  function el(tag, attrs, ...children) {
    const e = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (v === undefined || v === null || v === false) continue;
      if (k === 'class') e.className = v;
      else if (k === 'text') e.textContent = v;
      else if (k.startsWith('data-')) e.setAttribute(k, v);
      else if (k in e && typeof v !== 'string') e[k] = v;
      else e.setAttribute(k, v);
    }
    for (const c of children) {
      if (c === null || c === undefined) continue;
      e.append(c instanceof Node ? c : document.createTextNode(String(c)));
    }
    return e;
  }
  function bar(done, total, cls = '') {
    const f = total > 0 ? Math.min(1, done / total) : 0;
    const b = el('span', { class: `bar ${cls} ${f >= 1 ? 'done' : ''}` }, el('span'));
    b.firstChild.style.width = `${(100 * f).toFixed(1)}%`;
    return b;
  }
  const stateBadge = (state) => el('span', { class: `state state-${state || ''}`, text: state || '–' });

  // ---- HTTP ---------------------------------------------------------------

  class ApiError extends Error {
    constructor(status, message) {
      super(message);
      this.status = status;
    }
  }
  async function request(url, options) {
    const r = await fetch(url, options);
    const text = await r.text();
    if (!r.ok) {
      let message = `${r.status} ${r.statusText}`;
      try {
        const body = JSON.parse(text);
        if (body && body.error && body.error.message) message = body.error.message;
      } catch (_) { /* not JSON: keep the status line */ }
      if (r.status === 401) askForToken();
      throw new ApiError(r.status, message);
    }
    return text;
  }

  // ---- Sign-in ------------------------------------------------------------
  // A call answered 401: the form asks for a token once; signIn() posts it
  // to /v1/session, whose HttpOnly cookie then goes with every call (the page
  // never keeps the token), and the page reloads its data.

  function askForToken() {
    const form = $('#signin');
    if (!form || !form.hidden) return;
    form.hidden = false;
    $('#signin-error').textContent = '';
    form.elements.token.focus();
  }
  async function signIn(token) {
    await request('/v1/session', {
      method: 'POST', body: JSON.stringify({ token }),
      headers: { 'Content-Type': 'application/json', Accept: 'application/json' },
    });
  }
  async function signOut() {
    await request('/v1/session', { method: 'DELETE' });
  }
  async function getJson(url) {
    return JSON.parse(await request(url, { headers: { Accept: 'application/json' } }));
  }

  function showMessage(text) {
    const m = $('#message');
    m.textContent = text;
    m.hidden = !text;
  }

  async function checkHealth() {
    const h = $('#health');
    try {
      const body = await getJson('/healthz');
      h.textContent = (body && body.status) || 'SERVING';
      h.className = 'health ok';
    } catch (e) {
      h.textContent = e instanceof ApiError ? 'NOT SERVING' : 'server unreachable';
      h.className = 'health bad';
    }
  }

  Object.assign(T, { FINAL_STATES, $, num, est, finite, runId, modelOf, fmt, fmtPm, fmtTime, fmtZone, fmtDuration, fmtInt, fmtPercent, el, bar, stateBadge, ApiError, request, getJson, showMessage, checkHealth, askForToken, signIn, signOut });
})(window.tapsim = window.tapsim || {});
