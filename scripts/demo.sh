#!/usr/bin/env bash
# The main job on the embedded default data: what the corpora hold, top-down
# renders of real rooms, the shape index, a similar-model lookup, a borrowed template and an arranged room.
# Everything it writes goes into out/.
set -euo pipefail
cd "$(dirname "$0")/.."
F=.venv/bin/furnish
mkdir -p out
echo "== furnish data status"
$F data status
echo "== furnish corpus stats (full JSON in out/corpus-stats.json)"
$F corpus stats --json > out/.corpus-stats.json.part && mv out/.corpus-stats.json.part out/corpus-stats.json
$F corpus stats --source sh3d-homes --source ithor
echo "== furnish render-room"
$F render-room "2BedroomApartment/0-bedroom" --out out/sh3d-2BedroomApartment-bedroom.png
$F render-room "1BedroomApartmentWithRoundWall/1-living" --out out/sh3d-1Bedroom-living-room.png
$F render-room "ithor/bedrooms/01" --corpus ithor --out out/ithor-bedroom-01.png
echo "== furnish learn (layout priors from the real rooms)"
$F learn
$F priors show "dining table" chair --priors ithor --out out/template-ithor-dining-table-chair.png
$F priors show bed "side table" --priors ithor --out out/template-ithor-bed-side-table.png
$F priors graph --priors ithor --out out/priors-graph-ithor.png
echo "== furnish index build (shape index of the catalogue models; quick when already built)"
$F index build
$F similar "Scopia#bed1" -k 8 --image out/similar-Scopia-bed1.png
echo "== furnish priors unseen (a model the homes never use borrows the template of similar known ones)"
$F priors unseen "Blend Swap CC-BY#bedsideTable" "eTeks#workLamp"
echo "== furnish arrange (the online stage: a real bedroom, emptied, furnished with catalogue models by the default priors, learned from iTHOR and the example homes)"
$F arrange "2BedroomApartment/0-bedroom" eTeks#bed eTeks#bedsideTable "Blend Swap CC-BY#bedsideTable" eTeks#workLamp eTeks#workLamp \
    eTeks#wardrobe eTeks#squareTable eTeks#chair --seed 1 \
    --out out/arranged-bedroom.json --image out/arranged-bedroom.png --glb out/arranged-bedroom.glb \
    --sh3d out/arranged-bedroom.sh3d --html out/arranged-bedroom.html
echo "== furnish arrange --keep (that bedroom kept as it stands; a floor lamp and a plant arranged around it)"
$F arrange out/arranged-bedroom.json --keep "floor lamp" plant \
    --out out/arranged-bedroom-kept.json --image out/arranged-bedroom-kept.png
echo "demo done: see out/"
