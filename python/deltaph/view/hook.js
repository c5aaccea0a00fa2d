/* deltaph view: every script error of the page is recorded before any other script runs, shown in a
   red banner and counted in <html data-deltaph-errors="N"> (read by the tests through the DOM). */
(function () {
  "use strict";
  var errors = [];
  window.__deltaphErrors = errors;
  function record(text) {
    errors.push(String(text));
    var root = document.documentElement;
    root.setAttribute("data-deltaph-errors", String(errors.length));
    var show = function () {
      var el = document.getElementById("deltaph-errors");
      if (el) {
        el.textContent = "The viewer failed:\n" + errors.join("\n");
        el.hidden = false;
      }
    };
    if (document.getElementById("deltaph-errors")) show();
    else document.addEventListener("DOMContentLoaded", show);
  }
  window.__deltaphRecord = record;
  document.documentElement.setAttribute("data-deltaph-errors", "0");
  window.addEventListener(
    "error",
    function (e) {
      var where = e.filename ? " (" + e.filename.split("/").pop() + ":" + e.lineno + ")" : "";
      record("Uncaught " + (e.message || e.error || "error") + where);
    },
    true
  );
  window.addEventListener("unhandledrejection", function (e) {
    record("Uncaught (in promise) " + (e.reason && e.reason.message ? e.reason.message : e.reason));
  });
  var consoleError = console.error;
  console.error = function () {
    record("console.error: " + Array.prototype.join.call(arguments, " "));
    return consoleError.apply(console, arguments);
  };
})();
