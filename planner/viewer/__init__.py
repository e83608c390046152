"""A design in 3-D: the scene description built from a plan's numbers (``scene``), its
glTF export (``glb``), the self-contained page that draws it with three.js (``page``) and the
local server behind ``smplan view`` (``server``). See docs/viewer.md."""
