# swimopt: the two commands a new user types are `make figures` and `make test`.
CARGO ?= cargo

.PHONY: all build test bench figures quick report clean

all: build

build:
	$(CARGO) build --release --locked

## Run the whole test suite (what CI runs).
test:
	$(CARGO) test --release --locked

## Benchmarks (criterion): model evaluation and optimiser overhead.
bench:
	$(CARGO) bench --locked

## Regenerate every figure of the paper (the `paper` profile: the whole study, hours on a
## workstation) into figures/, with figures/README.md and a provenance sidecar per figure.
figures:
	$(CARGO) run --release --locked -- run --profile paper

## The whole study shrunk to about a minute on 2 cores (the `quick` profile): every stage and
## every figure.
quick:
	$(CARGO) run --release --locked -- run --profile quick

clean:
	$(CARGO) clean
