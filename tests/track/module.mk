# SPDX-License-Identifier: Apache-2.0
# Track tests (tests/track): one-euro filter against a double reference, step onset and noise
# figures, box rule, id stability with 2-4 simulated faces (crossing, occlusion, leave/enter),
# budget logic, loss rules and the no-allocation contract.
TESTS += test_track
test_track_SRCS := tests/track/test_track.c tests/track/sim_faces.c tests/pose/synth.c tests/support/alloc_count.c
test_track_DEPS := track posecanon core

# The real clip: decoded once by an OpenCV test tool (never in the loop), then detector + ERT +
# tracker over it.
TRK_VIDEO_DECODE := $(B)/tools/trk_video_decode
EXTRA_TEST += $(TRK_VIDEO_DECODE)
$(TRK_VIDEO_DECODE): tests/track/trk_video_decode.cpp
	@mkdir -p $(@D)
	$(CXX) -std=c++17 $(OPT) -Wall -Wextra -Werror $$(pkg-config --cflags opencv4) -o $@ $< $$(pkg-config --libs opencv4)

tests_track_CFLAGS += -DTRK_BUILD_DIR='"$(B)"'
TESTS += test_track_video
test_track_video_SRCS := tests/track/test_track_video.c tests/support/alloc_count.c
test_track_video_DEPS := track pose posecanon detect

# dlib's HOG detector + shape predictor on every frame of a clip: the landmark reference of the
# drift figures (a test tool; its output is cached under build/test-data/track/).
TRK_CLIP_ORACLE := $(B)/tools/trk_clip_oracle
EXTRA_TEST += $(TRK_CLIP_ORACLE)
$(TRK_CLIP_ORACLE): tests/track/trk_clip_oracle.cpp
	@mkdir -p $(@D)
	$(CXX) -std=c++17 $(OPT) -Wall -Wextra -Werror $$(pkg-config --cflags dlib-1 opencv4) -o $@ $< \
	    $$(pkg-config --libs dlib-1 opencv4)

# The face stages (faces_frame) on the interview clips against the dlib reference (drift) and on
# the four-person scene (ids).
TESTS += test_track_clips
test_track_clips_SRCS := tests/track/test_track_clips.c
test_track_clips_DEPS := faces input preprocess
test_track_clips_LDLIBS := $(shell pkg-config --libs opencv4 2>/dev/null)
tests_track_CFLAGS += -DTRK_LM_DAT='"$(LM_DAT)"'
# The four-person capture as the loop sees it (registered depth + RGB per frame), remade with it.
$(B)/test-data/track/scene4-dump/INDEX.txt: $(B)/test-data/loop4-150.pcap | $(B)/avatarbox
	@rm -rf $(@D) $(@D).tmp && mkdir -p $(dir $(@D))
	$(B)/avatarbox dump $< $(@D).tmp --depth registered >/dev/null
	mv $(@D).tmp $(@D)
EXTRA_TEST += $(B)/test-data/track/scene4-dump/INDEX.txt

# The face stages on the expression video against dlib's fresh detection + fit on every frame
# (NME figures; the reference is cached in build/test-data/track/ by trk_clip_oracle).
TESTS += test_track_expr
test_track_expr_SRCS := tests/track/test_track_expr.c
test_track_expr_DEPS := faces input preprocess
test_track_expr_LDLIBS := $(shell pkg-config --libs opencv4 2>/dev/null)
