# SPDX-License-Identifier: Apache-2.0
# basisgen: the offline basis generator behind `avatarbox basis` (host tool): decodes the neutral face
# from the pinned npm packages (config/npm), solves the AOI-constrained Laplacian per target, writes
# the fixed-point blob, a glTF .glb and preview PNGs. Build products go under build/ (never committed).
MODULES += basisgen
basisgen_SRCS := $(wildcard src/host/basisgen/*.c)
basisgen_DEPS := blend core
basisgen_LDLIBS :=

# build/blendtool: the same `basis` and `preview` commands as build/avatarbox (module blendcmd),
# linked only with the modules they need, so the build products below do not wait for every stage
# to compile.
PROGS += blendtool
blendtool_SRCS := src/host/basisgen/tool/main.c
blendtool_DEPS := blendcmd

NPM_DIR    := $(B)/npm
NPM_STAMP  := $(NPM_DIR)/.stamp
BASIS_DIR  := $(B)/basis
BASIS_BLOB := $(BASIS_DIR)/face.avbs
BASIS_GLB  := $(BASIS_DIR)/face.glb

# npm ci of the pinned inputs; quick no-op when the stamp matches the lock file.
$(NPM_STAMP): config/npm/package.json config/npm/package-lock.json src/tools/ensure-npm.sh
	@src/tools/ensure-npm.sh $(NPM_DIR)

# Decoded mesh (build/mesh), basis blob + .glb + per-target PNGs (build/basis).
$(BASIS_BLOB) $(BASIS_GLB) &: $(B)/blendtool $(NPM_STAMP)
	@$(B)/blendtool basis --npm $(NPM_DIR)/node_modules --out $(BASIS_DIR) --mesh-out $(B)/mesh

EXTRA_ALL  += $(BASIS_BLOB)
EXTRA_TEST += $(NPM_STAMP) $(BASIS_GLB)
