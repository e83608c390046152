"""The viewer as one self-contained HTML page: the scene description, the app and three.js
(vendored from the npm package ``three``, see ``static/three/VERSION``) inline, so the page
opens from disk with no network; ``smplan view`` serves the same bytes.

JSON is embedded in ``<script type="application/json">`` elements with every ``<`` written
``\\u003c``, so no text inside can close the element early.
"""
from __future__ import annotations

import html
import json
import re
from importlib import resources
from pathlib import Path

STATIC = resources.files(__package__) / "static"
# The modules the page carries, by the names loader.js reads them under.
MODULES = {"three.core.min.js": "three/three.core.min.js",
           "three.module.min.js": "three/three.module.min.js",
           "OrbitControls.js": "three/OrbitControls.js",
           "app.js": "app.js"}
# loader.js points this import of three.module.min.js at the core's blob: URL.
CORE_IMPORT = '"./three.core.min.js"'


def _json(value) -> str:
    return json.dumps(value, separators=(",", ":"), allow_nan=False).replace("<", "\\u003c")


def three_version() -> str:
    return (STATIC / "three" / "VERSION").read_text().split()[1]


def page_html(desc: dict) -> str:
    """The page for a scene description (``scene.describe``)."""
    modules = {name: (STATIC / path).read_text(encoding="utf-8") for name, path in MODULES.items()}
    if CORE_IMPORT not in modules["three.module.min.js"]:
        raise RuntimeError("vendored three.module.min.js no longer imports "
                           f"{CORE_IMPORT}: update static/loader.js with three.js")
    fields = {"TITLE": html.escape(desc["name"]), "THREE_VERSION": three_version(),
              "THREE_LICENSE": (STATIC / "three" / "LICENSE").read_text(encoding="utf-8").strip(),
              "SCENE": _json(desc), "MODULES": _json(modules),
              "LOADER": (STATIC / "loader.js").read_text(encoding="utf-8")}
    template = (STATIC / "page.html").read_text(encoding="utf-8")
    # One pass, so that nothing substituted is itself read as a placeholder.
    return re.sub(r"\{\{([A-Z_]+)\}\}", lambda m: fields[m.group(1)], template)


def write_html(desc: dict, out: Path) -> Path:
    out = Path(out)
    out.write_text(page_html(desc), encoding="utf-8")
    return out
