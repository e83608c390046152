# A hexagonal log section shipped as a mesh (meshes/hex_log.obj): 0.22 m across flats, 0.5 m
# long, pine. Its faces and edges are numbered (facet0.., edge0..) from the mesh.
smplan_object: 1
name: hex_log
description: hexagonal log section (mesh), 0.22 m across flats, 0.5 m long
shape: mesh
file: meshes/hex_log.obj
density: 500
