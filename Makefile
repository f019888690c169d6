# Anthesis: `make demo` and `make test` install what is missing, configure, build and run.
BUILD ?= build
ASAN_BUILD ?= build-asan
JOBS ?= $(shell nproc)
ANTHESIS := $(BUILD)/bin/anthesis

.PHONY: all deps build build-asan test test-long test-asan fuzz demo bench bench-studio clean

all: build

deps:
	@scripts/install-deps

# The benchmarks are built by `make bench` only (CI's half minute).
$(BUILD)/build.ninja: | deps
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DANTHESIS_BUILD_BENCH=OFF

build: deps $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS)

# Every test but those labelled long (every preset's solid, 80 more random solids, every
# sketch's solid): `make test-long` runs those, before a change to solids.
test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS) -LE long

test-long: build
	ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS) -L long

# The tests built with Clang's AddressSanitizer and UndefinedBehaviorSanitizer, and the
# libFuzzer targets with them (run by CI too). -O1 with line tables: half the build time of
# -O2 -g, and every report still names file and line.
$(ASAN_BUILD)/build.ninja: | deps
	CC=clang CXX=clang++ cmake -S . -B $(ASAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only -DNDEBUG" "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only -DNDEBUG" \
	  -DANTHESIS_SANITIZE=ON -DANTHESIS_FUZZ=ON -DANTHESIS_BUILD_BENCH=OFF

build-asan: deps $(ASAN_BUILD)/build.ninja
	cmake --build $(ASAN_BUILD) -j $(JOBS)

# Allocation stacks of 5 frames (30 by default) and a 64 MB quarantine of freed memory (256 MB):
# the sanitized tests ran about a tenth faster, and a report still gives the faulting access's
# whole stack.
test-asan: build-asan
	ASAN_OPTIONS=detect_leaks=1:malloc_context_size=5:quarantine_size_mb=64 LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp UBSAN_OPTIONS=print_stacktrace=1 ctest --test-dir $(ASAN_BUILD) --output-on-failure -j $(JOBS) -LE long

# Each libFuzzer target for FUZZ_SECONDS (default 60) from its seeds and regression corpus.
FUZZ_SECONDS ?= 60
fuzz: build-asan
	scripts/fuzz --bin $(ASAN_BUILD)/bin --work $(ASAN_BUILD)/fuzz --seconds $(FUZZ_SECONDS)

demo: build
	@mkdir -p out/gallery
	$(ANTHESIS) generate -o out/flower.glb -o out/flower.obj -o out/flower.stl
	$(ANTHESIS) render out/flower.glb -o out/flower.png --elevation 20
	$(ANTHESIS) render out/flower.glb -o out/flower_head.png --frame-flowers --elevation 35
	$(ANTHESIS) traits out/flower.glb -o out/flower_traits.csv
	@for p in $$($(ANTHESIS) presets | awk '{print $$1}'); do \
	  $(ANTHESIS) generate --preset $$p -o out/gallery/$$p.glb && \
	  $(ANTHESIS) render out/gallery/$$p.glb -o out/gallery/$$p.png --frame-flowers --elevation 40 \
	    --width 480 --height 480 --background "#cfd6cf" || exit 1; \
	done
	$(ANTHESIS) bloom --preset rose -o out/bloom.glb
	$(ANTHESIS) garden --count 120 -o out/garden.glb
	$(ANTHESIS) render out/garden.glb -o out/garden.png --elevation 35 --width 960 --height 600 --background "#cfd6cf"
	$(ANTHESIS) solid out/flower.glb -o out/flower_solid.3mf
	$(ANTHESIS) solid out/flower.glb -o out/flower_solid.stl
	$(ANTHESIS) render out/flower_solid.stl -o out/flower_solid.png --elevation 30
	@mkdir -p out/sketch
	$(ANTHESIS) sketch --example lily --write-strokes out/sketch/lily_strokes.json -o out/sketch/lily.glb
	$(ANTHESIS) render out/sketch/lily.glb -o out/sketch/lily.png --frame-flowers --elevation 35
	$(ANTHESIS) solid out/sketch/lily_strokes.json -o out/sketch/lily_solid.3mf
	$(ANTHESIS) diagram --preset panicle -o out/sketch/panicle_diagram.json -o out/sketch/panicle_diagram.png
	$(ANTHESIS) sketch --example lily-panicle --write-strokes out/sketch/lily_panicle_strokes.json -o out/sketch/lily_panicle.glb
	$(ANTHESIS) render out/sketch/lily_panicle.glb -o out/sketch/lily_panicle.png --elevation 10
	$(ANTHESIS) solid out/sketch/lily_panicle_strokes.json -o out/sketch/lily_panicle_solid.3mf
	$(ANTHESIS) render out/sketch/lily_panicle_solid.3mf -o out/sketch/lily_panicle_solid.png --elevation 10
	@mkdir -p out/synth
	$(ANTHESIS) synth ct --preset tulip --contact -o out/synth/ct_tulip
	$(ANTHESIS) volume slice out/synth/ct_tulip/ct.nrrd --axis x -o out/synth/ct_tulip/slice_x.png
	$(ANTHESIS) ct fit --session out/synth/ct_tulip/session.json -o out/synth/ct_tulip/fit.glb --report out/synth/ct_tulip/fit.json
	$(ANTHESIS) render out/synth/ct_tulip/fit.glb -o out/synth/ct_tulip/fit.png --frame-flowers --elevation 30
	$(ANTHESIS) ct auto out/synth/ct_tulip/ct.nrrd --write-session out/synth/ct_tulip/auto_session.json -o out/synth/ct_tulip/auto.glb --report out/synth/ct_tulip/auto.json
	$(ANTHESIS) render out/synth/ct_tulip/auto.glb -o out/synth/ct_tulip/auto.png --frame-flowers --elevation 30
	$(ANTHESIS) synth photo --preset rose --elevation 60 --clutter -o out/synth/photo_rose
	$(ANTHESIS) synth scan --preset lily -o out/synth/scan_lily
	@echo "demo: wrote out/flower.{glb,obj,stl,png}, out/gallery/*.{glb,png}, out/bloom.glb, out/garden.{glb,png},"
	@echo "      out/flower_solid.{3mf,stl,png} (one watertight solid, millimetres, life size),"
	@echo "      out/sketch/: a flower sketched from strokes, a compound inflorescence (panicle) and their solids,"
	@echo "      out/synth/ct_tulip/: a simulated CT of a tulip with petals pressed together, its labels and session,"
	@echo "      and fit.{glb,png,json}: its receptacle, pistil and stamens fitted back from the session (ct fit),"
	@echo "      out/synth/photo_rose/: a simulated photo of a rose on clutter, a mask a petal, occlusion truth,"
	@echo "      out/synth/scan_lily/: a lily's reference scan and its parts cut, bent and scanned from one side"

bench: build
	cmake -S . -B $(BUILD) -DANTHESIS_BUILD_BENCH=ON
	cmake --build $(BUILD) -j $(JOBS) --target anthesis_bench
	$(BUILD)/bin/anthesis_bench

# The studio's live-preview latency (50 slider moves in headless Chromium), on its own: run it on
# an otherwise idle machine; the figures are in out/bench-studio/results.json.
bench-studio: build
	@mkdir -p out/bench-studio
	node web/test/browser.test.mjs --studio $(BUILD)/bin/anthesis-studio --cli $(ANTHESIS) --out out/bench-studio
	@node -e 'const r=require("./out/bench-studio/results.json").latency;console.log("studio latency: median "+r.median_ms.toFixed(1)+" ms, p90 "+r.p90_ms.toFixed(1)+" ms, max "+r.max_ms.toFixed(1)+" ms")'

clean:
	rm -rf $(BUILD) $(ASAN_BUILD)
