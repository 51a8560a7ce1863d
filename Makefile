# The two commands of the README: `make demo` and `make test`.
# Each sets everything up first (scripts/bootstrap.sh is idempotent).
.PHONY: setup demo test bench clean-venv

setup:
	@bash scripts/bootstrap.sh

demo: setup
	@bash scripts/demo.sh

test: setup
	@.venv/bin/python -m pytest -q

bench: setup
	@for b in benchmarks/*.py; do case $$b in */_*) ;; *) .venv/bin/python $$b || exit 1;; esac; done

clean-venv:
	rm -rf .venv
