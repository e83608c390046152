// Loads the modules the page carries inline (three.js and the app) without fetching anything:
// each source becomes a blob: URL, an import map names them, and the app is imported. Works
// from a file opened off disk as well as from `smplan view`'s server.
(function () {
  "use strict";
  const status = document.getElementById("status");
  try {
    const src = JSON.parse(document.getElementById("smplan-modules").textContent);
    const url = (code) => URL.createObjectURL(new Blob([code], { type: "text/javascript" }));
    const core = url(src["three.core.min.js"]);
    // three.module.min.js imports its core by a relative path, which a blob: URL cannot
    // resolve: point it at the core's blob instead.
    const three = url(src["three.module.min.js"].split('"./three.core.min.js"').join(JSON.stringify(core)));
    const map = document.createElement("script");
    map.type = "importmap";
    map.textContent = JSON.stringify({ imports: {
      "three": three,
      "three/addons/controls/OrbitControls.js": url(src["OrbitControls.js"]),
    } });
    document.head.appendChild(map);
    import(url(src["app.js"])).catch(function (err) {
      status.textContent = "smplan view failed: " + err;
      window.smplanScene = { ready: false, error: String(err) };
    });
  } catch (err) {
    status.textContent = "smplan view failed: " + err;
    window.smplanScene = { ready: false, error: String(err) };
  }
})();
