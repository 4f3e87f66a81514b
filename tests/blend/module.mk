# SPDX-License-Identifier: Apache-2.0
# Blendshape tests: basis generation (decode, Laplacian, symmetry, quantisation, .glb), the blob
# loader, fixed-point evaluation, the schedule, the preview rasteriser/framebuffer, the glTF
# validator (npm gltf-validator, pinned in config/npm) and the preview command.
tests_blend_CFLAGS += -Itests
TESTS += test_basisgen test_blend_basis test_blend_eval test_blend_sched test_preview
test_basisgen_SRCS := tests/blend/test_basisgen.c
test_basisgen_DEPS := basisgen
test_blend_basis_SRCS := tests/blend/test_blend_basis.c
test_blend_basis_DEPS := basisgen
test_blend_eval_SRCS := tests/blend/test_blend_eval.c
test_blend_eval_DEPS := basisgen
test_blend_sched_SRCS := tests/blend/test_blend_sched.c
test_blend_sched_DEPS := basisgen
test_preview_SRCS := tests/blend/test_preview.c
test_preview_DEPS := preview basisgen
# Our PNG writer against OpenCV's PNG decoder.
TESTS += test_pv_png
test_pv_png_SRCS := tests/blend/test_pv_png.cpp
test_pv_png_DEPS := preview
test_pv_png_LDLIBS := -lopencv_imgcodecs -lopencv_core
tests_blend_CXXFLAGS += $(patsubst -I%,-isystem %,$(shell pkg-config --cflags opencv4 2>/dev/null))
SCRIPT_TESTS += tests/blend/test_glb_validator.sh tests/blend/test_preview_cmd.sh
BENCHES += bench_blend
bench_blend_SRCS := tests/blend/bench_blend.c
bench_blend_DEPS := basisgen
