# Tractor Crab: `make run` shows what crab does, `make test` is the whole suite
# (the same command CI runs). Both first install what is missing on
# Debian/Ubuntu: OpenCV and the clang the opencv crate binds with.

SHELL := /bin/bash
.SHELLFLAGS := -eo pipefail -c
CARGO ?= cargo
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
CRAB := target/release/crab

.PHONY: all deps testdeps pydeps toolchain nostd run test bench fuzz clean

all: test

# System packages, only when OpenCV's pkg-config entry or a C++ compiler is missing.
deps:
	@if ! pkg-config --exists opencv4 2>/dev/null || ! command -v c++ >/dev/null; then \
		echo "==> installing libopencv-dev clang libclang-dev (needed by the opencv crate)"; \
		$(SUDO) apt-get update; \
		$(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y \
			libopencv-dev clang libclang-dev pkg-config g++; \
	fi

# Xvfb and xdotool, for the test that clicks colour samples in the
# calibration window on an X server of its own; Chromium and chromedriver,
# for the test that drives the operator console in a real browser.
testdeps:
	@if ! command -v Xvfb >/dev/null || ! command -v xdotool >/dev/null \
		|| ! command -v chromium >/dev/null || ! command -v chromedriver >/dev/null; then \
		echo "==> installing xvfb xdotool chromium chromium-driver (the window and browser tests)"; \
		$(SUDO) apt-get update; \
		$(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y \
			xvfb xdotool chromium chromium-driver; \
	fi

# Python's OpenCV at Debian's version (4.6), for the test that checks our
# camera calibration against OpenCV's own; the test fails without it.
pydeps:
	@python3 -c 'import cv2' 2>/dev/null || python3 -m pip install -q "opencv-python-headless==4.6.0.66" "numpy<2"
	@# An MCAP reader independent of ours, for tests/record.rs.
	@python3 -c 'import mcap' 2>/dev/null || python3 -m pip install -q "mcap==1.6.0"

# rustfmt and clippy, when the toolchain came without them.
toolchain:
	@if ! $(CARGO) fmt --version >/dev/null 2>&1 || ! $(CARGO) clippy --version >/dev/null 2>&1; then \
		rustup component add rustfmt clippy; \
	fi

# A simulated match with the whole pipeline: simulated camera, radio and
# robots (the firmware model on rapier bodies), our plans/game.ron against
# plans/opponents/basic.ron, two minutes at ten times real time; then eight
# such matches headless on every core, with their table.
run: deps
	$(CARGO) build --release
	@echo "==> crab --plan plans/game.ron --sim --speed 10 --minutes 2"
	@$(CRAB) -l warning,error --plan plans/game.ron --sim --speed 10 --minutes 2
	@echo "==> crab sim --plan game --matches 8 --minutes 2"
	@$(CRAB) sim --plan game --matches 8 --minutes 2

# The robot-side crates (crates/protocol, crates/firmware) linked into a
# no_std static library with its own panic handler: it fails to build if
# anything in them or under them needs std or a heap.
nostd:
	$(CARGO) build --release --manifest-path crates/nostd-check/Cargo.toml --target-dir target/nostd

test: deps testdeps toolchain pydeps nostd
	$(CARGO) fmt --all --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings
	@mkdir -p target
	$(CARGO) test --workspace --doc 2>&1 | tee target/test-doc.log
	$(CARGO) test --workspace --all-targets 2>&1 | tee target/test-all.log
	@awk '/^test result:/ { p += $$4; f += $$6 } END { printf "tests: %d passed, %d failed\n", p, f }' \
		target/test-doc.log target/test-all.log

# Criterion benchmarks and the latency benchmark (figures go in closing
# notes and docs/performance.md, never in tests), then the side-by-side
# table of ours, the 2016 steps' and the targets.
bench: deps
	$(CARGO) bench --bench protocol --bench radio --bench world --bench plan --bench vision --bench sim --bench latency
	@$(CARGO) bench --bench table 2>/dev/null

# The fuzz campaign: every target of crates/fuzz for FUZZ_SECONDS each,
# with cargo-fuzz and libFuzzer (make test runs the same properties on the
# committed corpus, on stable). cargo-fuzz passes nightly-only flags to
# rustc; this machine's one toolchain is stable, so RUSTC_BOOTSTRAP=1 lets
# them through. No sanitizer: the code under test forbids unsafe, and
# AddressSanitizer would also have to cover OpenCV's C++. New inputs go to
# target/fuzz/corpus/TARGET; a failing input is saved in
# crates/fuzz/artifacts/TARGET/ and stops the campaign.
FUZZ_SECONDS ?= 60
FUZZ_TARGETS := packet_line text_syntax firmware_receive plan_loader scene_loader pitch_loader console_json
fuzz: deps
	@command -v cargo-fuzz >/dev/null || $(CARGO) install cargo-fuzz --locked
	@for t in $(FUZZ_TARGETS); do \
		mkdir -p target/fuzz/corpus/$$t; \
		echo "==> fuzz $$t for $(FUZZ_SECONDS) s"; \
		RUSTC_BOOTSTRAP=1 CARGO_TARGET_DIR=target/fuzz $(CARGO) fuzz run --fuzz-dir crates/fuzz -s none \
			$$t target/fuzz/corpus/$$t crates/fuzz/corpus/$$t -- \
			-max_total_time=$(FUZZ_SECONDS) -rss_limit_mb=4096 -print_final_stats=1 2>&1 \
			| grep -E "^(Done|stat::number_of_executed_units|==|.*panicked)" ; \
	done

clean:
	$(CARGO) clean
