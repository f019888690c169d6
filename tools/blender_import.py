# Imports a glTF/GLB in Blender (headless) and lists its objects; exits 1 if the import failed
# or an object is not named kind.index.
# Usage: blender -b --factory-startup --python tools/blender_import.py -- model.glb
import re
import sys

import numpy as np

if not hasattr(np, "bool"):
    np.bool = bool  # Blender 3.4's glTF importer still uses np.bool (removed in numpy 1.24)

import bpy

path = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)
result = bpy.ops.import_scene.gltf(filepath=path)
objects = [o for o in bpy.data.objects if o.type == "MESH"]
names = sorted(o.name for o in objects)
print(f"blender import {result}: {len(objects)} mesh objects")
kinds = {}
bad = [n for n in names if not re.fullmatch(r"(stem|receptacle|pistil|stamen|petal|sepal|leaf|bract|other)\.\d+", n)]
for n in names:
    kinds[n.split(".")[0]] = kinds.get(n.split(".")[0], 0) + 1
print("objects by kind:", dict(sorted(kinds.items())))
print("materials:", len(bpy.data.materials), "images:", len(bpy.data.images))
if "FINISHED" not in result or not objects or bad:
    print("blender import check FAILED", bad[:5])
    sys.exit(1)
print("blender import check OK")
