#!/bin/sh
# Writes a BVH and CSV with `deixis retarget` and has Blender import the BVH
# (blender_bvh_import.py), for both --bvh-axes. Skipped (exit 77) when Blender
# is not installed: it is not among the build's dependencies.
#   blender_bvh_import.sh DEIXIS_CLI SCRIPT SESSION WORKDIR
set -u
cli=$1 script=$2 session=$3 work=$4
if ! command -v blender >/dev/null 2>&1; then
  echo "blender not found: skipped (apt-get install blender to run this test)"
  exit 77
fi
for axes in model right-handed; do
  "$cli" retarget --bvh "$work/blender-$axes.bvh" --bvh-axes "$axes" --out "$work/blender-$axes.csv" "$session" || exit 1
  out=$(blender -b --factory-startup --python "$script" -- "$work/blender-$axes.bvh" "$work/blender-$axes.csv" "$axes" 17 2>&1)
  rc=$?
  line=$(printf '%s\n' "$out" | grep '^blender_bvh_import:')
  echo "$axes: $line"
  if [ $rc -ne 0 ] || ! printf '%s' "$line" | grep -q 'worst joint deviation'; then
    printf '%s\n' "$out"
    exit 1
  fi
done
