#!/usr/bin/env bash
# The main job on the embedded default data: what the corpora hold, and
# top-down renders of real rooms. Writes into out/.
set -euo pipefail
cd "$(dirname "$0")/.."
F=.venv/bin/furnish
mkdir -p out
echo "== furnish data status"
$F data status
echo "== furnish corpus stats (JSON in out/corpus-stats.json)"
$F corpus stats --json > out/corpus-stats.json.part && mv out/corpus-stats.json.part out/corpus-stats.json
$F corpus stats --no-mesh-check --source sh3d-homes --source ithor
echo "== furnish render-room"
$F render-room "2BedroomApartment/" --out out/sh3d-2BedroomApartment-bedroom.png 2>/dev/null \
  || $F render-room "2BedroomApartment" --out out/sh3d-2BedroomApartment-bedroom.png
$F render-room "FloorPlan301" --corpus ithor --out out/ithor-bedroom-301.png 2>/dev/null \
  || $F render-room "bedroom" --corpus ithor --out out/ithor-bedroom.png
echo "demo done: see out/"
