#!/usr/bin/env bash
# Imports what the CLI writes for game engines into Blender (its own glTF importer, headless):
# a game-ready asset (MSFT_lod levels ending in an impostor, with its wind clip), a bloom, and
# gardens (instanced, with a node a flower, and at levels of detail under a triangle budget). Each must import without
# a Python error and give mesh objects; what Blender made of each is printed.
# Usage: blender_import_test.sh ANTHESIS WORK_DIR. Exit 77 (skip) when Blender is not installed.
set -u
anthesis=$1 work=$2
command -v blender >/dev/null || { echo "blender is not installed (scripts/install-deps installs it); skipping"; exit 77; }
rm -rf "$work" && mkdir -p "$work"
"$anthesis" generate --preset daisy --lod-chain --impostor --wind -o "$work/asset.glb" 2>/dev/null || exit 1
"$anthesis" bloom --preset tulip --frames 8 -o "$work/bloom.glb" 2>/dev/null || exit 1
"$anthesis" garden --count 60 --variants 2 -o "$work/garden.glb" 2>/dev/null || exit 1
"$anthesis" garden --count 60 --variants 2 --plain-nodes -o "$work/garden_plain.glb" 2>/dev/null || exit 1
"$anthesis" garden --count 300 --variants 2 --budget-triangles 300000 -o "$work/garden_levels.glb" 2>/dev/null || exit 1
cat > "$work/import.py" <<'PY'
import sys
import numpy as np
np.bool = bool  # Blender 3.4's glTF importer still uses the alias numpy 1.24 removed
import bpy
path = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=path)
meshes = [o for o in bpy.data.objects if o.type == "MESH"]
triangles = 0
for o in meshes:
    o.data.calc_loop_triangles()
    triangles += len(o.data.loop_triangles)
print("IMPORTED %s objects=%d meshes=%d triangles=%d actions=%d" % (path.rsplit("/", 1)[-1], len(bpy.data.objects), len(meshes), triangles, len(bpy.data.actions)))
PY
status=0
for f in asset bloom garden garden_plain garden_levels; do
  out=$(blender -b --factory-startup --python "$work/import.py" -- "$work/$f.glb" 2>&1)
  line=$(echo "$out" | grep "^IMPORTED ")
  if [ -z "$line" ] || echo "$out" | grep -q "Traceback"; then
    echo "Blender did not import $f.glb:"; echo "$out" | tail -20; status=1; continue
  fi
  echo "$line"
  meshes=$(echo "$line" | sed -E 's/.* meshes=([0-9]+).*/\1/')
  [ "$meshes" -gt 0 ] || { echo "$f.glb: no mesh objects in Blender"; status=1; }
  # Blender 3.4 reads no EXT_mesh_gpu_instancing (each distinct flower once, as the extension's
  # fallback allows) and no MSFT_lod (every level, each an object named as it); the plain
  # garden is every flower and the ground.
  if [ "$f" = garden_plain ] && [ "$meshes" -ne 61 ]; then echo "garden_plain.glb: $meshes mesh objects, not 61"; status=1; fi
  if [ "$f" = asset ] && ! echo "$out" | grep -q "actions=[1-9]"; then echo "asset.glb: no animation in Blender"; status=1; fi
done
exit $status
