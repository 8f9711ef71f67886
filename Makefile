# kuupvo — the one build entry. See README.md for the targets.
#
# Layout conventions the rules below rely on (so that new code needs no edit here):
#   common/ vo/ capture/ ipc/ daemon/   every .cpp below each becomes part of build/lib/libkuupvo_<layer>.a,
#                                       except daemon/main.cpp, which is the kuupvod binary
#   tools/<name>/main.cpp               the binary build/bin/kuupvo-<name>; the other .cpp files in tools/<name>/
#                                       form build/lib/libkuupvo_tool_<name>.a (so tests can link them)
#   test/**/*.cpp                       one doctest binary, build/bin/kuupvo-tests

BUILD    ?= build
PREFIX   ?= /usr/local
DESTDIR  ?=
SANITIZE ?=
V        ?=
Q        := $(if $(V),,@)

CXX      ?= g++
CXXSTD   := -std=c++20
OPT      := -O2 -g
WARN     := -Wall -Wextra -Wpedantic -Werror
# No fused multiply-adds where the source has none: GCC contracts a*b+c by default where the CPU has FMA (aarch64's
# baseline, not x86-64's), so that the same code would round differently on the rover (docs/decisions.md).
FP       := -ffp-contract=off
ifneq ($(SANITIZE),)
# -O1 -g1 (line tables only) is what sanitizer reports need; full -g under ASan and UBSan takes 2.5 times as long
# to compile, which was most of CI's time.
OPT      := -O1 -g1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
LDSAN    := -fsanitize=address,undefined
endif

LAYERS   := common vo capture ipc daemon
TOOLS    := $(patsubst tools/%/main.cpp,%,$(wildcard tools/*/main.cpp))

# Dependency flags and optional features are probed once into $(BUILD)/config.mk; make rebuilds it (and so first
# installs missing Debian packages) whenever it is absent, then restarts with its values.
NO_CONFIG_GOALS := deps clean help cross-arm64 cross-test
ifeq ($(filter-out $(NO_CONFIG_GOALS),$(or $(MAKECMDGOALS),all)),)
else
include $(BUILD)/config.mk
endif

$(BUILD)/config.mk: tools/build/probe-config.sh tools/build/install-deps.sh
	@tools/build/install-deps.sh --if-missing
	@mkdir -p $(BUILD)/generated/kuupvo
	@tools/build/probe-config.sh $(BUILD) > $@.tmp && mv $@.tmp $@

CPPFLAGS := -I. -I$(BUILD)/generated -MMD -MP
CXXFLAGS := $(CXXSTD) $(OPT) $(WARN) $(FP) $(DEP_CFLAGS)
LDLIBS   := $(DEP_LIBS) -lpthread
LDFLAGS  := $(LDSAN)

sources_of = $(shell find $(1) -name '*.cpp' 2>/dev/null | sort)
obj_of     = $(patsubst %.cpp,$(BUILD)/obj/%.o,$(1))

LAYER_SRCS = $(filter-out daemon/main.cpp,$(call sources_of,$(1)))
define layer_rule
$(BUILD)/lib/libkuupvo_$(1).a: $(call obj_of,$(call LAYER_SRCS,$(1)))
	@mkdir -p $$(@D)
	@rm -f $$@
	$(Q)$$(AR) rcs $$@ $$^
endef
$(foreach l,$(LAYERS),$(eval $(call layer_rule,$(l))))

TOOL_LIB_SRCS = $(filter-out tools/$(1)/main.cpp,$(call sources_of,tools/$(1)))
define tool_rule
$(BUILD)/lib/libkuupvo_tool_$(1).a: $(call obj_of,$(call TOOL_LIB_SRCS,$(1)))
	@mkdir -p $$(@D)
	@rm -f $$@
	$(Q)$$(AR) rcs $$@ $$^
$(BUILD)/bin/kuupvo-$(1): $(BUILD)/obj/tools/$(1)/main.o $(BUILD)/lib/libkuupvo_tool_$(1).a $(LAYER_LIBS)
	@mkdir -p $$(@D)
	@echo "  LINK $$@"
	$(Q)$$(CXX) $$(LDFLAGS) -o $$@ $$< $(BUILD)/lib/libkuupvo_tool_$(1).a $(LAYER_LINK) $$(LDLIBS)
TOOL_BINS += $(BUILD)/bin/kuupvo-$(1)
endef

# Link order: higher layers first, as static archives resolve left to right.
LAYER_LIBS := $(foreach l,daemon capture ipc vo common,$(BUILD)/lib/libkuupvo_$(l).a)
LAYER_LINK := $(LAYER_LIBS)
TOOL_LIBS  := $(foreach t,$(TOOLS),$(BUILD)/lib/libkuupvo_tool_$(t).a)
TOOL_BINS  :=
$(foreach t,$(TOOLS),$(eval $(call tool_rule,$(t))))

KUUPVOD    := $(BUILD)/bin/kuupvod
TEST_BIN   := $(BUILD)/bin/kuupvo-tests
TEST_SRCS   = $(filter-out test/fuzz/%,$(call sources_of,test))
BINS        = $(KUUPVOD) $(TOOL_BINS)

$(KUUPVOD): $(BUILD)/obj/daemon/main.o $(LAYER_LIBS)
	@mkdir -p $(@D)
	@echo "  LINK $@"
	$(Q)$(CXX) $(LDFLAGS) -o $@ $< $(LAYER_LINK) $(LDLIBS)

$(TEST_BIN): $(call obj_of,$(TEST_SRCS)) $(TOOL_LIBS) $(LAYER_LIBS)
	@mkdir -p $(@D)
	@echo "  LINK $@"
	$(Q)$(CXX) $(LDFLAGS) -o $@ $(call obj_of,$(TEST_SRCS)) $(TOOL_LIBS) $(LAYER_LINK) $(LDLIBS)

# LCM message types (ipc/lcm/*.lcm, package kuupvo): C++ headers for the code, a jar for lcm-spy (kuupvo-spy),
# Python modules for scripts. Generated here, never committed.
# ipc/lcm/bot_core/ holds libbot's bot_core types, redeclared for the compatibility channel (package bot_core).
LCM_KUUPVO_TYPES   := $(wildcard ipc/lcm/*.lcm)
LCM_BOT_CORE_TYPES := $(wildcard ipc/lcm/bot_core/*.lcm)
LCM_TYPES   := $(LCM_KUUPVO_TYPES) $(LCM_BOT_CORE_TYPES)
LCM_HEADERS := $(patsubst ipc/lcm/%.lcm,$(BUILD)/generated/kuupvo/%.hpp,$(LCM_KUUPVO_TYPES)) \
               $(patsubst ipc/lcm/bot_core/%.lcm,$(BUILD)/generated/bot_core/%.hpp,$(LCM_BOT_CORE_TYPES))
LCM_JAR     := $(BUILD)/share/java/kuupvo-lcmtypes.jar
LCM_PYTHON  := $(BUILD)/share/python/kuupvo/__init__.py

# lcm-gen's C++ decoders check a string's length from the wire against the bytes left, but not against 0: a length of
# 0 or below made std::string::assign throw (out of LCM's C callback: the process ends), and INT32_MIN overflowed
# into a 2 GiB read (found by make fuzz). LCM_STRING_CHECK adds the missing bound to every decoder generated.
LCM_STRING_CHECK := sed -i 's/if(\(__[A-Za-z0-9_]*_len__\) > maxlen - pos) return -1;/if(\1 <= 0 || \1 > maxlen - pos) return -1;/'

$(BUILD)/generated/kuupvo/%.hpp: ipc/lcm/%.lcm $(BUILD)/config.mk
	@echo "  LCM  $<"
	$(Q)lcm-gen --cpp --cpp-hpath $(BUILD)/generated $< && $(LCM_STRING_CHECK) $@

$(BUILD)/generated/bot_core/%.hpp: ipc/lcm/bot_core/%.lcm $(BUILD)/config.mk
	@echo "  LCM  $<"
	$(Q)lcm-gen --cpp --cpp-hpath $(BUILD)/generated $< && $(LCM_STRING_CHECK) $@

.SECONDARY: $(LCM_HEADERS)

$(LCM_JAR): $(LCM_TYPES) $(BUILD)/config.mk
	@echo "  JAR  $@"
	$(Q)rm -rf $(BUILD)/java && mkdir -p $(BUILD)/java/src $(BUILD)/java/classes $(@D)
	$(Q)lcm-gen --java --jpath $(BUILD)/java/src $(LCM_TYPES)
	$(Q)javac -nowarn -cp $(LCM_CLASSPATH) -d $(BUILD)/java/classes $$(find $(BUILD)/java/src -name '*.java')
	$(Q)jar cf $@ -C $(BUILD)/java/classes .

$(LCM_PYTHON): $(LCM_TYPES) $(BUILD)/config.mk
	@echo "  PY   $(@D)"
	$(Q)rm -rf $(@D) && mkdir -p $(BUILD)/share/python
	$(Q)lcm-gen --python --ppath $(BUILD)/share/python $(LCM_TYPES)

ifeq ($(SANITIZE),)
# vo/ is the per-frame pipeline: -O3 vectorises its small fixed-size products (the bundle adjustment's normal
# equations, PnP's refinement) without changing a trajectory: no reassociation without -ffast-math, and x86-64's
# baseline has no FMA to contract into (docs/decisions.md).
$(BUILD)/obj/vo/%.o: CXXFLAGS += -O3
endif

# kuupvo-dashboard's HTTP server (tools/dashboard/) and its tests: cpp-httplib, linked to those alone.
$(BUILD)/obj/tools/dashboard/%.o $(BUILD)/obj/test/tools/dashboard/%.o: CXXFLAGS += $(HTTPLIB_CFLAGS)
$(BUILD)/bin/kuupvo-dashboard $(TEST_BIN): LDLIBS += $(HTTPLIB_LIBS)

# Third-party headers are system includes, so -Werror applies to project code only; test/ also sees doctest.
$(BUILD)/obj/%.o: %.cpp $(BUILD)/config.mk | $(LCM_HEADERS)
	@mkdir -p $(@D)
	@$(if $(V),,echo "  CXX  $<")
	$(Q)$(CXX) $(CPPFLAGS) $(CXXFLAGS) -c -o $@ $<

.PHONY: all test sanitize-test system-test deb package-test demo demo-dashboard accuracy bench config-reference deps install clean help fuzz
.DEFAULT_GOAL := all

all: $(LCM_HEADERS) $(BINS) $(TEST_BIN) $(LCM_JAR) $(LCM_PYTHON)

# The tests find ../shared/data (or $$KUUPVO_DATA) and the built tools themselves.
test: all
	KUUPVO_SOURCE_DIR=$(CURDIR) KUUPVO_BUILD=$(BUILD) tools/build/run-tests.sh $(TEST_BIN) $(TEST_ARGS)

# The main job on the built-in default (README): a synthetic drive rendered once, replayed, measured, plotted. It
# builds only the four programs it runs, not the tests, so that a newcomer's first result comes quickly.
DEMO_BINS := $(KUUPVOD) $(BUILD)/bin/kuupvo-synth $(BUILD)/bin/kuupvo-listen $(BUILD)/bin/kuupvo-eval
demo: $(LCM_HEADERS) $(DEMO_BINS)
	tools/demo/run-demo.sh $(BUILD)

# The demo's drive live in kuupvo-dashboard (http://127.0.0.1:8090/), replayed at realtime pace until Ctrl-C.
demo-dashboard: $(LCM_HEADERS) $(DEMO_BINS) $(BUILD)/bin/kuupvo-dashboard
	tools/demo/run-demo-dashboard.sh $(BUILD)

# The full accuracy runs (synthetic drives, 2000 frames each, and the real data; PARTS="vo scale sensitivity": the VO
# with Sim(3) alignment, the metric scale with SE(3), KITTI ORB over nearby settings): a report, not a test.
accuracy: all
	FRAMES=$(FRAMES) WIDTH=$(WIDTH) HEIGHT=$(HEIGHT) SEEDS="$(SEEDS)" PARTS="$(PARTS)" \
		tools/accuracy/run-accuracy.sh $(BUILD)

# The performance study (issue 8): every front-end, image scale and threading mode on KITTI and a synthetic drive,
# speed beside accuracy, into bench/results.md and bench/speed_accuracy.png. REPEAT, FRONT_ENDS, SCALES, SEQUENCES,
# FRAMES and THREADS override the defaults (tools/bench/run-bench.sh).
bench: all
	tools/bench/run-bench.sh $(BUILD)

sanitize-test:
	$(MAKE) BUILD=$(BUILD)/sanitize SANITIZE=1 test

# config/README.md: its template with the key tables rendered from the describe() functions (a test checks it).
config-reference: $(BUILD)/bin/kuupvo-config-reference
	$(BUILD)/bin/kuupvo-config-reference config/README.md.in config/README.md

# kuupvod installed into a Debian 12 VM (image built once and cached) with systemd and a v4l2loopback camera,
# checked there (test/system/run-system-test.sh). Needs root; installs qemu, mmdebstrap and the kernel headers when
# missing.
SYSTEM_TEST_INSTALL := $(BUILD)/system-test/install
system-test: all
	@tools/build/install-deps.sh --system-test
	rm -rf $(SYSTEM_TEST_INSTALL)
	$(MAKE) --no-print-directory install DESTDIR=$(CURDIR)/$(SYSTEM_TEST_INSTALL) PREFIX=/usr/local
	test/system/run-system-test.sh $(BUILD) $(SYSTEM_TEST_INSTALL)

# Debian packages (debian/: kuupvo, kuupvo-tools, kuupvo-lcmtypes) into $(BUILD)/deb, from this build tree: after
# `make test` nothing is compiled again. The version is debian/changelog's. lintian must find no error or warning
# (those it cannot fix are explained in debian/). Another ARCH= than this machine's is refused for now (README).
# `make package-test` installs, upgrades and purges them in a fresh Debian 12 chroot (test/system/package-test.sh).
DEB_DIR   := $(BUILD)/deb
DEB_ARCH  := $(shell dpkg --print-architecture 2>/dev/null)
# Only ARCH= on the command line counts: kernel and cross build environments export ARCH with other meanings.
DEB_TARGET_ARCH := $(if $(filter command line,$(origin ARCH)),$(ARCH),$(DEB_ARCH))
deb:
	@tools/build/install-deps.sh --package
	@[ "$(DEB_TARGET_ARCH)" = "$(DEB_ARCH)" ] || { echo "deb: ARCH=$(DEB_TARGET_ARCH): cross-built packages are not made yet (debian/README.source says what they need)" >&2; exit 1; }
	dpkg-checkbuilddeps
	rm -rf $(DEB_DIR) && mkdir -p $(DEB_DIR)
	$(MAKE) --no-print-directory -f debian/rules clean
	+DEB_BUILD_OPTIONS="nocheck $(DEB_BUILD_OPTIONS)" $(MAKE) --no-print-directory -f debian/rules BUILD_TREE=$(BUILD) \
		DEB_DESTDIR=$(CURDIR)/$(DEB_DIR) binary
	lintian --fail-on error,warning $(DEB_DIR)/*.deb

package-test: deb
	test/system/package-test.sh $(BUILD) $(DEB_DIR)

# libFuzzer targets (test/fuzz/TARGET.cpp; seed inputs in test/fuzz/corpus/TARGET/), with ASan and UBSan. libFuzzer
# needs clang: each target is compiled by it together with the few library sources it exercises (FUZZ_LIB_TARGET,
# for coverage), and links the rest from the gcc-built archives. `make fuzz` runs each for FUZZ_SECONDS; a crash
# fails it and leaves the input in $(BUILD)/fuzz/ (tools/build/run-fuzz.sh).
FUZZ_CXX     ?= clang++-14
FUZZ_SECONDS ?= 30
FUZZ_SAN     := -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
FUZZ_TARGETS := $(patsubst test/fuzz/%.cpp,%,$(wildcard test/fuzz/*.cpp))
FUZZ_LIB_config           := daemon/kuupvod_config.cpp common/config/json_visitors.cpp
FUZZ_LIB_replay_datasets  := common/config/json_visitors.cpp $(filter-out capture/replay/video_layout.cpp \
                             capture/replay/image_folder_layout.cpp,$(wildcard capture/replay/*.cpp))
FUZZ_LIB_trajectory_files := $(wildcard common/trajectory/*.cpp)
FUZZ_LIB_lcm_messages     := ipc/lcm_subscriber/wheel_odometry_subscriber.cpp
FUZZ_LIB_frame_ring       := ipc/frame_ring/frame_ring.cpp
fuzz_obj_of = $(patsubst %.cpp,$(BUILD)/fuzz/obj/%.o,$(1))

$(BUILD)/fuzz/obj/%.o: %.cpp $(BUILD)/config.mk | $(LCM_HEADERS)
	@mkdir -p $(@D)
	@echo "  FUZZ $<"
	$(Q)$(FUZZ_CXX) $(CPPFLAGS) $(CXXSTD) -O1 -g1 $(WARN) $(DEP_CFLAGS) $(FUZZ_SAN) -fsanitize=fuzzer-no-link -c -o $@ $<

define fuzz_rule
$(BUILD)/fuzz/bin/$(1): $(call fuzz_obj_of,test/fuzz/$(1).cpp $(FUZZ_LIB_$(1))) $(LAYER_LIBS)
	@mkdir -p $$(@D)
	@echo "  LINK $$@"
	$(Q)$(FUZZ_CXX) $(FUZZ_SAN) -fsanitize=fuzzer -o $$@ $$(filter %.o,$$^) $(LAYER_LINK) $(LDLIBS)
endef
$(foreach t,$(FUZZ_TARGETS),$(eval $(call fuzz_rule,$(t))))

fuzz:
	@tools/build/install-deps.sh --fuzz
	$(MAKE) --no-print-directory $(foreach t,$(FUZZ_TARGETS),$(BUILD)/fuzz/bin/$(t))
	tools/build/run-fuzz.sh $(BUILD) $(FUZZ_SECONDS) $(FUZZ_TARGETS)

deps:
	@tools/build/install-deps.sh

# The rover's arm64 (tools/build/cross-arm64.sh): every program and the test binary cross-compiled into
# $(BUILD)/arm64 against an arm64 Debian sysroot cached under $(BUILD)/cross/, and the tests run under user-mode
# emulation (CROSS_TEST_ARGS: doctest arguments; by default the subset that fits CI). `binaries` is what the cross
# build makes: all of `all` but the jar and the Python modules, which are not the architecture's; cross-test also
# needs x86-64's, to compare the trajectories with.
.PHONY: binaries cross-arm64 cross-test
binaries: $(LCM_HEADERS) $(BINS) $(TEST_BIN)
cross-arm64:
	@tools/build/install-deps.sh --cross
	+tools/build/cross-arm64.sh build $(BUILD) binaries
cross-test: cross-arm64
	+$(MAKE) --no-print-directory binaries
	tools/build/cross-arm64.sh test $(BUILD) $(CROSS_TEST_ARGS)

install: all
	install -d $(DESTDIR)$(PREFIX)/bin $(DESTDIR)/etc/kuupvo $(DESTDIR)$(PREFIX)/share/kuupvo
	install -m 0755 $(BINS) $(DESTDIR)$(PREFIX)/bin/
	install -m 0644 config/*.json $(DESTDIR)/etc/kuupvo/
	install -m 0755 tools/eval/plot_trajectory.py $(DESTDIR)$(PREFIX)/share/kuupvo/
	install -m 0644 $(LCM_JAR) $(DESTDIR)$(PREFIX)/share/kuupvo/
	install -m 0755 tools/spy/kuupvo-spy $(DESTDIR)$(PREFIX)/bin/
	install -d $(DESTDIR)$(PREFIX)/share/kuupvo/dashboard
	install -m 0644 tools/dashboard/page/* $(DESTDIR)$(PREFIX)/share/kuupvo/dashboard/
	install -m 0755 tools/spy/print_poses.py $(DESTDIR)$(PREFIX)/share/kuupvo/
	rm -rf $(DESTDIR)$(PREFIX)/share/kuupvo/python && cp -r $(BUILD)/share/python $(DESTDIR)$(PREFIX)/share/kuupvo/python
	[ -e $(DESTDIR)/etc/kuupvo/kuupvod.json ] || install -m 0644 config/default.json $(DESTDIR)/etc/kuupvo/kuupvod.json
	install -d $(DESTDIR)$(PREFIX)/lib/systemd/system $(DESTDIR)$(PREFIX)/lib/sysusers.d \
		$(DESTDIR)$(PREFIX)/lib/modules-load.d
	sed 's|@bindir@|$(PREFIX)/bin|g' systemd/kuupvod.service.in > $(DESTDIR)$(PREFIX)/lib/systemd/system/kuupvod.service
	sed 's|@bindir@|$(PREFIX)/bin|g' systemd/kuupvo-record.service.in > \
		$(DESTDIR)$(PREFIX)/lib/systemd/system/kuupvo-record.service
	install -m 0644 systemd/kuupvod.sysusers.conf $(DESTDIR)$(PREFIX)/lib/sysusers.d/kuupvod.conf
	install -m 0644 systemd/kuupvod.modules-load.conf $(DESTDIR)$(PREFIX)/lib/modules-load.d/kuupvod.conf

clean:
	rm -rf $(BUILD)

help:
	@echo "make [all] | test | sanitize-test | system-test | deb [ARCH=] | package-test | demo | demo-dashboard | accuracy [FRAMES= WIDTH= HEIGHT= SEEDS= PARTS=vo|scale|sensitivity] | bench [REPEAT=] | config-reference | fuzz [FUZZ_SECONDS=30] | deps | install PREFIX=/usr/local DESTDIR= | cross-arm64 | cross-test [CROSS_TEST_ARGS=] | clean   (V=1: show commands)"

-include $(shell find $(BUILD)/obj $(BUILD)/fuzz/obj -name '*.d' 2>/dev/null)
