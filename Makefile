# partgrasp developer entry points. Each target is self-contained on a fresh Debian machine:
# it installs what is missing (apt packages, the virtual environment, the package) and does
# nothing again when nothing changed.
#
#   make demo    set up, then run experiment 1 on the embedded default (partgrasp-experiment1/)
#   make test    set up, then run every test: the C++ suite (ctest) and the Python suite (pytest)
#   make stubs   regenerate python/partgrasp/_core/*.pyi after changing a binding
#   make bench   run the benchmarks (JSON on stdout)

PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
BUILD_DIR := build/venv
# Warnings as errors for developers who ask (make STRICT=ON test); off by default so that a newer
# compiler's new warning (GCC 14 on Debian 13) cannot fail a user's install.
STRICT ?= OFF
DEPS_STAMP := $(VENV)/.deps-stamp
INSTALL_STAMP := $(VENV)/.install-stamp
# ccache, when the developer has it, makes fresh build trees (git worktrees, clean clones) cheap;
# the base directory is the checkout's parent so sibling worktrees share hits.
CCACHE := $(shell command -v ccache 2>/dev/null)
ifneq ($(CCACHE),)
LAUNCHER := -Ccmake.define.CMAKE_CXX_COMPILER_LAUNCHER=$(CCACHE)
export CCACHE_BASEDIR ?= $(abspath $(CURDIR)/..)
export CCACHE_NOHASHDIR ?= 1
endif
SOURCES := $(shell find cpp cmake python tests/cpp -type f -not -name '*.pyc' 2>/dev/null) CMakeLists.txt pyproject.toml

.PHONY: all deps venv install demo test test-cpp test-python stubs bench clean

all: install

deps:
	@tools/install-apt-deps.sh

$(PY):
	@tools/install-apt-deps.sh
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

# Build requirements come from pyproject.toml's [build-system] (one list), pinned by constraints.txt.
$(DEPS_STAMP): $(PY) pyproject.toml constraints.txt
	$(PY) -m pip install --quiet -c constraints.txt ninja \
	  $$($(PY) -c "import tomllib; print(' '.join(tomllib.load(open('pyproject.toml', 'rb'))['build-system']['requires']))")
	@touch $@

# No build isolation, and a fixed build directory: CMake and ninja then rebuild only what changed.
# The C++ tests are built in the same tree, so ctest needs no second compile of the core.
$(INSTALL_STAMP): $(DEPS_STAMP) $(SOURCES)
	@tools/install-apt-deps.sh
	$(PY) -m pip install --quiet --no-build-isolation -c constraints.txt \
	  -Cbuild-dir=$(BUILD_DIR) -Ccmake.define.PARTGRASP_BUILD_TESTS=ON -Ccmake.define.PARTGRASP_STRICT=$(STRICT) $(LAUNCHER) \
	  ".[test]"
	@touch $@

venv: $(PY)
install: $(INSTALL_STAMP)

demo: install
	$(VENV)/bin/partgrasp run experiment1 --out partgrasp-experiment1

test-cpp: install
	ctest --test-dir $(BUILD_DIR) --output-on-failure --no-tests=error -j2

# pytest exits with 5 when it collects nothing; make treats that, like any failure, as an error.
test-python: install
	$(PY) -m pytest

test: test-cpp test-python

stubs: install
	$(PY) tools/generate_stubs.py

bench: install
	$(PY) benchmarks/bench_decimation.py

clean:
	rm -rf build $(VENV) partgrasp-demo partgrasp-experiment1
