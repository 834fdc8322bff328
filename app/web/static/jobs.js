/* fmax job page: live progress, then reload to show the report. Served from 'self': the service's
   Content-Security-Policy (script-src 'self') blocks inline scripts, so this cannot live in the page. */
(function () {
  "use strict";
  var el = document.getElementById("job");
  if (!el || el.dataset.active !== "true") { return; }
  var url = "/api/v1/jobs/" + encodeURIComponent(el.dataset.id);
  // With API keys on, the page's session cookie (HttpOnly, SameSite=Strict) authenticates these
  // same-origin calls; a DELETE also carries the session's CSRF token (data-csrf) as X-CSRF-Token.
  var csrf = el.dataset.csrf || "";
  function tick() {
    fetch(url, {headers: {"Accept": "application/json"}, credentials: "same-origin"}).then(function (r) { return r.json(); }).then(function (j) {
      var p = j.progress || 0;
      document.getElementById("job-progress").value = p;
      document.getElementById("job-percent").textContent = (100 * p).toFixed(1) + " %";
      document.getElementById("job-status").textContent = j.status;
      if (j.status === "queued" || j.status === "running") { setTimeout(tick, 700); } else { window.location.reload(); }
    }).catch(function () { setTimeout(tick, 2000); });
  }
  var cancel = document.getElementById("job-cancel");
  if (cancel) {
    cancel.hidden = false;
    cancel.addEventListener("click", function () {
      cancel.disabled = true;
      fetch(url, {method: "DELETE", credentials: "same-origin", headers: csrf ? {"X-CSRF-Token": csrf} : {}}).then(function () { window.location.reload(); });
    });
  }
  setTimeout(tick, 500);
})();
