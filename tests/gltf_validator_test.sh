#!/usr/bin/env bash
# Runs the Khronos glTF validator on what the CLI writes: every preset (GLB), the default flower
# as text glTF, a bloom animation, a garden (instanced, with a node a flower, and at levels of
# detail with impostors under a triangle budget), a level of detail and a game-ready asset (MSFT_lod
# levels ending in an impostor, wind).
# Usage: gltf_validator_test.sh ANTHESIS NODE VALIDATE_SCRIPT WORK_DIR. Exit 77 (skip) when the
# validator is not installed.
set -u
anthesis=$1 node=$2 script=$3 work=$4
rm -rf "$work" && mkdir -p "$work"
"$anthesis" generate -o "$work/flower.gltf" --seed 5 --lod 2 -o "$work/flower.glb" || exit 1
for p in $("$anthesis" presets | awk '{print $1}'); do
  "$anthesis" generate --preset "$p" -o "$work/$p.glb" 2>/dev/null || { echo "generate $p failed"; exit 1; }
done
"$anthesis" bloom --preset rose -o "$work/bloom.glb" 2>/dev/null || exit 1
"$anthesis" generate --preset daisy --lod-chain --impostor --wind -o "$work/asset.glb" 2>/dev/null || exit 1
"$anthesis" garden --count 50 -o "$work/garden.glb" 2>/dev/null || exit 1
"$anthesis" garden --count 50 --plain-nodes -o "$work/garden_plain.glb" 2>/dev/null || exit 1
"$anthesis" garden --count 200 --budget-triangles 400000 -o "$work/garden_levels.glb" 2>/dev/null || exit 1
"$node" "$script" "$work"/*.glb "$work"/*.gltf
rc=$?
[ $rc -eq 77 ] && { echo "gltf-validator is not installed (scripts/install-deps installs it); skipping"; exit 77; }
[ $rc -ne 0 ] && { echo "the glTF validator reports errors"; exit 1; }
exit 0
