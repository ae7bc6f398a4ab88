# The two commands of the README: `make run` and `make test`. Both install what is missing first (`make run`
# only what running needs: scripts/install-deps.sh run build; `make test` everything).
# Builds use the CMake presets of CMakePresets.json: `release` by default; `make test PRESET=ci` is the same with
# -Werror (.ci/run); the sanitizer preset `dev` (its own folder build-dev) is `make sanitize`.
PRESET ?= release
BUILD_DIR ?= build
JOBS ?= 2
TAVA := $(BUILD_DIR)/apps/tava/tava
# `make run`: the experiment server on an example study (override: make run STUDY=exp1 PORT=8090 DB=out/pilot.db).
STUDY ?= exp2
PORT ?= 8080
DB ?= out/tava.db

.PHONY: run test deps deps-run deps-all build compile sanitize format format-check bench clean

run: deps-run compile
	@mkdir -p $(dir $(DB))
	@echo "make run: starting the experiment server; open the participant link below in a browser (admin: the one-time login link it prints, or an account: tava accounts --help; the admin token for scripts in $(dir $(DB))admin-token)"
	$(TAVA) serve --study $(STUDY) --db $(DB) --port $(PORT) --web web --admin-token-file $(dir $(DB))admin-token

test: deps-all compile
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

deps: deps-all
deps-all:
	scripts/install-deps.sh all
deps-run:
	scripts/install-deps.sh run build

build: deps-run compile

# Configure (preset $(PRESET), folder $(BUILD_DIR)) and build; no package installation.
compile:
	cmake --preset $(PRESET) -B $(BUILD_DIR)
	cmake --build $(BUILD_DIR) -j $(JOBS)

# The unit tests under ASan + UBSan (preset dev, folder build-dev); a finding fails the run.
sanitize: deps-all
	cmake --preset dev
	cmake --build --preset dev -j $(JOBS)
	ctest --preset dev -j $(JOBS)

format:
	scripts/format.sh
format-check:
	scripts/format.sh --check

bench: build
	$(BUILD_DIR)/bench/tava_bench

clean:
	rm -rf $(BUILD_DIR) build-dev
