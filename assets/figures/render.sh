#!/usr/bin/env bash
# Re-renders the README's pictures with kinema itself (headless; lavapipe is enough).
# Usage: bash assets/figures/render.sh   (from the repository root)
# KINEMA and MONTAGE override the commands (CI runs the debug builds); FIGURES writes the
# pictures into another folder instead of assets/figures.
set -euo pipefail
cd "$(dirname "$0")/../.."
K="${KINEMA:-cargo run --release --quiet --}"
M="${MONTAGE:-cargo run --release --quiet --example material_montage --}"
F="${FIGURES:-assets/figures}"
mkdir -p "$F"
$K plot assets/data/seed_open.csv -o "$F/seed_open.svg"
$K plot assets/data/loop.csv --closed -o "$F/loop_closed.svg"
$K render assets/scenes/default.ron -o "$F/default.gif" --from 0 --to 11.9 --fps 10 --size 480x270
$K render assets/scenes/default.ron -o "$F/default.png" --time 4 --size 960x540 --overlays curve,keys,frames,grid
$K render assets/scenes/coaster.ron -o "$F/coaster.png" --time 5.2 --size 960x540 --overlays curve,grid
$K render assets/scenes/timing.ron -o "$F/timing.png" --time 2.2 --size 960x540 --overlays speed,keys,grid
$K render assets/scenes/swarm.ron -o "$F/swarm.png" --time 14 --size 960x540 --overlays grid
$K render assets/scenes/seed_open.ron -o "$F/seed_scene.png" --time 2.5 --size 960x540 --overlays curve,keys,control,grid
$K render assets/scenes/fox.ron -o "$F/fox.gif" --from 0 --to 8.3 --fps 12 --size 360x200 --overlays curve,grid
$K render assets/models/khronos/CesiumMan/glTF-Binary/CesiumMan.glb -o "$F/cesium_man.png" --time 0.6 --size 480x270 --overlays grid
$M "$F/materials.png"
