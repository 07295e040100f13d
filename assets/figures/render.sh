#!/usr/bin/env bash
# Re-renders the README's pictures with kinema itself (headless; lavapipe is enough).
# Usage: bash assets/figures/render.sh   (from the repository root)
set -euo pipefail
K="${KINEMA:-cargo run --release --quiet --}"
$K plot assets/data/seed_open.csv -o assets/figures/seed_open.svg
$K plot assets/data/loop.csv --closed -o assets/figures/loop_closed.svg
$K render assets/scenes/default.ron -o assets/figures/default.gif --from 0 --to 11.9 --fps 10 --size 480x270
$K render assets/scenes/default.ron -o assets/figures/default.png --time 4 --size 960x540 --overlays curve,keys,frames,grid
$K render assets/scenes/coaster.ron -o assets/figures/coaster.png --time 5.2 --size 960x540 --overlays curve,grid
$K render assets/scenes/timing.ron -o assets/figures/timing.png --time 2.2 --size 960x540 --overlays speed,keys,grid
$K render assets/scenes/swarm.ron -o assets/figures/swarm.png --time 14 --size 960x540 --overlays grid
$K render assets/scenes/seed_open.ron -o assets/figures/seed_scene.png --time 2.5 --size 960x540 --overlays curve,keys,control,grid
$K render assets/scenes/fox.ron -o assets/figures/fox.gif --from 0 --to 8.3 --fps 12 --size 360x200 --overlays curve,grid
$K render ../shared/testdata/gltf-samples/CesiumMan/glTF-Binary/CesiumMan.glb -o assets/figures/cesium_man.png --time 0.6 --size 480x270 --overlays grid
${MONTAGE:-cargo run --release --quiet --example material_montage --} assets/figures/materials.png
