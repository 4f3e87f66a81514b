# SPDX-License-Identifier: Apache-2.0
# AU engine tests (tests/au): synthetic expressive faces (au_synth.c: the canonical face displaced
# per AU channel, posed, projected, PnP), the double reference (ref_au.c), the CSV writer, the
# no-allocation contract; the benchmark times au_frame for 4 faces.
TESTS += test_au
test_au_SRCS := tests/au/test_au.c tests/au/au_synth.c tests/au/ref_au.c tests/support/alloc_count.c
test_au_DEPS := au

BENCHES += bench_au
bench_au_SRCS := tests/au/bench_au.c tests/au/au_synth.c
bench_au_DEPS := au
SCRIPT_TESTS += tests/au/test_au_scene.sh
BENCH_SCRIPTS += tests/au/bench_au_identities.sh
