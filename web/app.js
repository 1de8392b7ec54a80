// The tapsim dashboard: plain JavaScript over the server's REST face.
//
//   #/                 the runs table, with filters mapped to ListRuns' filter
//                      language (server/run_filter.h); refreshed every few seconds
//   #/runs/N           one run: header, progress and ETA, phi(epsilon) with error
//                      bars, arches against epsilon, phi against tap and the final
//                      packing of a chosen point, downloads; live over :watch
//
// The JSON is protobuf's proto3 JSON mapping of proto/tapsim/v1/ (lowerCamelCase
// names, int64 as strings, doubles maybe "NaN", default values omitted), so every
// number is read through num(). Plots are uPlot (vendored, web/package.json); the
// error bars and the packing picture are drawn here, on uPlot's canvas and on a
// <canvas>.
//
// Files, loaded in this order (they share the namespace window.tapsim):
// common.js (JSON, formatting, DOM, HTTP), plot.js (uPlot + error bars),
// packing.js (the XYZ picture), runs_page.js, run_page.js, and this one, the
// router.
//
// Sign-in: a call that answers 401 shows the token form (#signin); its token
// goes once to POST /v1/session, which answers with an HttpOnly, SameSite=
// Strict cookie that every later call carries, and the page reloads.
//
// Test hooks (tests/browser/dashboard_test.py): each plot's container carries
// data-points (points plotted), the packing data-particles and data-arches, each
// runs-table row data-run="runs/N", and body data-ready="1" once the page has
// drawn everything it has data for.
(function (T) {
  'use strict';

  const {
    $, showMessage, checkHealth, signIn, signOut, RunsPage, RunPage,
  } = T;

  const HEALTH_REFRESH_MS = 15000;

  let page = null;
  function route() {
    if (page) page.stop();
    showMessage('');
    document.body.dataset.ready = '0';
    const hash = location.hash || '#/';
    const m = hash.match(/^#\/runs\/(\d+)\/?$/);
    if (m) {
      page = new RunPage(m[1]);
    } else {
      const i = hash.indexOf('?');
      page = new RunsPage(new URLSearchParams(i >= 0 ? hash.slice(i + 1) : ''));
      document.title = 'tapsim runs';
    }
  }
  T.route = route;

  // The token prompt (common.js shows it on a 401): post it, then reload.
  const signinForm = $('#signin');
  signinForm.onsubmit = async (e) => {
    e.preventDefault();
    const input = signinForm.elements.token;
    try {
      await signIn(input.value.trim());
      input.value = '';
      signinForm.hidden = true;
      $('#signout').hidden = false;
      route();
    } catch (err) {
      $('#signin-error').textContent = err.message;
    }
  };
  $('#signout').onclick = async () => {
    try { await signOut(); } catch (_) { /* the cookie is gone either way */ }
    $('#signout').hidden = true;
    route();
  };

  window.addEventListener('hashchange', route);
  checkHealth();
  setInterval(checkHealth, HEALTH_REFRESH_MS);
  route();
})(window.tapsim = window.tapsim || {});
