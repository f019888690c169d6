#!/usr/bin/env bash
# Runs the Khronos glTF validator on flowers the CLI writes (GLB and text glTF).
# Usage: gltf_validator_test.sh ANTHESIS NODE VALIDATE_SCRIPT WORK_DIR. Exit 77 (skip) when the
# validator is not installed.
set -u
anthesis=$1 node=$2 script=$3 work=$4
rm -rf "$work" && mkdir -p "$work"
"$anthesis" generate -o "$work/flower.glb" -o "$work/flower.gltf" --seed 5 || exit 1
for f in flower.glb flower.gltf; do
  "$node" "$script" "$work/$f"
  rc=$?
  [ $rc -eq 77 ] && { echo "gltf-validator is not installed (scripts/install-deps installs it); skipping"; exit 77; }
  [ $rc -ne 0 ] && { echo "$f: the glTF validator reports errors"; exit 1; }
done
exit 0
