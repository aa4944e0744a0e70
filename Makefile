# swimopt: the two commands a new user types are `make figures` and `make test`.
CARGO ?= cargo

.PHONY: all build test test-slurm bench figures quick report clean

all: build

build:
	$(CARGO) build --release --locked

## Run the whole test suite (what CI runs).
test:
	$(CARGO) test --release --locked

## The Slurm executor against a real single-node Slurm (root; installs slurm-wlm and munge,
## starts the daemons in a temporary directory, stops them): tests/slurm/run-real.sh.
test-slurm: build
	tests/slurm/run-real.sh

## Benchmarks (criterion): model evaluation and optimiser overhead.
bench:
	$(CARGO) bench --locked

## Regenerate every figure of the paper (the `paper` profile).
## (Will be `swimopt run --profile paper` once the stages and figures exist.)
figures:
	@echo "make figures: the pipeline engine is built (swimopt run/status/dag), but the study's" >&2
	@echo "stages (issue 5) and figures (issue 6) are not: nothing was generated." >&2
	@exit 1

## The `quick` profile, restricted to the stages implemented so far (sweep, merge, front,
## allometry, similarity, alternatives, nsga2, report); becomes `swimopt run --profile quick` once every stage and figure exists.
quick:
	$(CARGO) run --release --locked -- run --profile quick --only allometry similarity alternatives nsga2 report

## The reproduction report for the `paper` profile: runs the study up to the `report` stage and
## writes figures/REPORT.md and figures/report.json (every claim of the paper, verdicts computed).
report:
	$(CARGO) run --release --locked -- run --profile paper --only report

clean:
	$(CARGO) clean
