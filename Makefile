# The two commands of the README: `make demo` and `make test`.
# Each sets everything up first (scripts/bootstrap.sh is idempotent).
.PHONY: setup demo test bench clean-venv

setup:
	@bash scripts/bootstrap.sh

demo: setup
	@bash scripts/demo.sh

test: setup
	@.venv/bin/python -m pytest -q

# every benchmark script in benchmarks/ (docs/benchmarks.md); make_labels.py is the labelling tool of the
# retrieval set, not a benchmark. About an hour on 2 cores (priors_speed.py is most of it)
BENCHMARKS = benchmarks/retrieval.py benchmarks/pose_recovery.py benchmarks/unit_recovery.py benchmarks/index_speed.py benchmarks/priors.py benchmarks/priors_speed.py benchmarks/arrangement.py benchmarks/stress.py benchmarks/dining.py benchmarks/unseen.py benchmarks/unseen_libraries.py benchmarks/keep.py benchmarks/room_shapes.py benchmarks/wall_labels.py benchmarks/plausibility.py benchmarks/cli_latency.py benchmarks/speed.py benchmarks/huge_mesh.py benchmarks/strength.py benchmarks/html_page.py benchmarks/glb_export.py benchmarks/batch_throughput.py

bench: setup
	@for b in $(BENCHMARKS); do .venv/bin/python $$b || exit 1; done
	@.venv/bin/python benchmarks/stress.py --priors sh3d --out benchmarks/results/stress_sh3d.json
	@.venv/bin/python benchmarks/stress.py --drop-unfit
	@.venv/bin/python benchmarks/arrangement.py --home-sizes --variants mesh --out benchmarks/results/arrangement_home_sizes.json
	@.venv/bin/python benchmarks/plausibility.py --home-sizes --out benchmarks/results/plausibility_home_sizes.json
	@.venv/bin/python benchmarks/plausibility.py --priors ithor --pictures out/plausibility-ithor --out benchmarks/results/plausibility_ithor.json

clean-venv:
	rm -rf .venv
