# Tractor Crab: `make run` shows what crab does, `make test` is the whole suite
# (the same command CI runs). Both first install what is missing on
# Debian/Ubuntu: OpenCV and the clang the opencv crate binds with.

SHELL := /bin/bash
.SHELLFLAGS := -eo pipefail -c
CARGO ?= cargo
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
CRAB := target/release/crab

.PHONY: all deps testdeps pydeps toolchain run test bench clean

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
# calibration window on an X server of its own.
testdeps:
	@if ! command -v Xvfb >/dev/null || ! command -v xdotool >/dev/null; then \
		echo "==> installing xvfb xdotool (the calibration window's test)"; \
		$(SUDO) apt-get update; \
		$(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y xvfb xdotool; \
	fi

# Python's OpenCV at Debian's version (4.6), for the test that checks our
# camera calibration against OpenCV's own; the test skips without it.
pydeps:
	@python3 -c 'import cv2' 2>/dev/null || python3 -m pip install -q "opencv-python-headless==4.6.0.66" "numpy<2" \
		|| echo "(no Python cv2: the calibration cross-check will be skipped)"

# rustfmt and clippy, when the toolchain came without them.
toolchain:
	@if ! $(CARGO) fmt --version >/dev/null 2>&1 || ! $(CARGO) clippy --version >/dev/null 2>&1; then \
		rustup component add rustfmt clippy; \
	fi

# Until the simulator exists, the most complete thing crab does is the radio
# codec and the firmware model: encode a planner-sized packet, decode it back,
# show what the robot compiles it to, reject a corrupted copy, send it to a
# stand-in robot on a pseudo-terminal and show what the robot did, and run the
# control loop with a few operator commands piped in.
run: deps
	$(CARGO) build --release
	@echo "==> crab packet encode --to 1 --from c 'GRABBER_OPEN; STRAIT -200; SPIN 90deg; KICK 100'"
	@line=$$($(CRAB) packet encode --to 1 --from c 'GRABBER_OPEN; STRAIT -200; SPIN 90deg; KICK 100'); \
	echo "$$line"; \
	echo "==> crab packet decode $$line"; \
	$(CRAB) packet decode "$$line"; \
	echo "==> crab packet decode --json $$line"; \
	$(CRAB) packet decode --json "$$line"; \
	echo "==> crab packet explain $$line   (what the robot's firmware runs)"; \
	$(CRAB) packet explain "$$line"; \
	bad="$${line:0:5}X$${line:6}"; \
	echo "==> crab packet decode $$bad   (one character corrupted)"; \
	$(CRAB) packet decode "$$bad" || echo "(exit status $$?: rejected, as it should be)"; \
	echo "==> crab robot --pty, sent that packet through the pseudo-terminal it prints"; \
	rm -f target/robot.path; \
	$(CRAB) robot --pty > target/robot.path 2> target/robot.log & pid=$$!; \
	for _ in 1 2 3 4 5 6 7 8 9 10; do [ -s target/robot.path ] && break; sleep 0.2; done; \
	printf '%s\r\n' "$$line" > "$$(head -n 1 target/robot.path)"; \
	sleep 4; kill $$pid; wait $$pid 2>/dev/null || true; \
	cat target/robot.log
	@echo "==> crab --plan game --color blue --goal left --pitch 0, with operator commands on its standard input"
	@printf 'kickoff us\nswitch\nplay\nquit\n' | $(CRAB) --plan game --color blue --goal left --pitch 0

test: deps testdeps toolchain pydeps
	$(CARGO) fmt --check
	$(CARGO) clippy --all-targets -- -D warnings
	@mkdir -p target
	$(CARGO) test --doc 2>&1 | tee target/test-doc.log
	$(CARGO) test --all-targets 2>&1 | tee target/test-all.log
	@awk '/^test result:/ { p += $$4; f += $$6 } END { printf "tests: %d passed, %d failed\n", p, f }' \
		target/test-doc.log target/test-all.log

# Criterion benchmarks (figures go in closing notes, never in tests).
bench: deps
	$(CARGO) bench --bench protocol --bench radio --bench world --bench plan --bench vision

clean:
	$(CARGO) clean
