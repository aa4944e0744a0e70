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

## Regenerate every figure of the paper (the `paper` profile).
figures:
	@echo "make figures: the pipeline and the figure stages are not built yet (issues 4-6)." >&2
	@echo "Nothing was generated." >&2
	@exit 1

quick:
	@echo "make quick: the pipeline is not built yet (issue 4)." >&2
	@exit 1

clean:
	$(CARGO) clean
