# swimopt: the two commands a new user types are `make figures` and `make test`.
CARGO ?= cargo

.PHONY: all build test test-slurm test-browser bench figures quick report clean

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

## The HTML pages (the quick profile's figures/quick/index.html and a diff page) in a real
## headless Chromium (installs Debian's chromium as root when missing; fails on any console
## error or missing image; screenshots in target/browser-screenshots): tests/browser/run.sh.
test-browser:
	tests/browser/run.sh

## Benchmarks (criterion): model evaluation and optimiser overhead.
bench:
	$(CARGO) bench --locked

## Regenerate every figure of the paper (the `paper` profile: the whole study, about 13 min on
## 2 cores) into figures/, with figures/README.md and a provenance sidecar per figure.
figures:
	$(CARGO) run --release --locked -- run --profile paper

## The whole study shrunk to about a minute on 2 cores (the `quick` profile): every stage,
## every figure and the reproduction report, into figures/quick/ (figures/ holds the paper's).
quick:
	$(CARGO) run --release --locked -- run --profile quick

## The reproduction report for the `paper` profile: runs the study up to the `report` stage and
## writes figures/REPORT.md and figures/report.json (every claim of the paper, verdicts computed).
report:
	$(CARGO) run --release --locked -- run --profile paper --only report

clean:
	$(CARGO) clean
