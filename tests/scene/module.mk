# SPDX-License-Identifier: Apache-2.0
# Synthetic expression scenes (tests/scene): avb-mkscene --script against its own ground truth and
# our landmark model; the AU evaluator on hand-made tables.
tests_scene_CFLAGS += -DSCENE_BUILD_DIR='"$(B)"'
TESTS += test_scene
test_scene_SRCS := tests/scene/test_scene.c
test_scene_DEPS := blend core
SCRIPT_TESTS += tests/scene/test_au_eval.sh
SCRIPT_TESTS += tests/scene/test_au_plot.sh
BENCH_SCRIPTS += tests/scene/bench_au_video.sh
