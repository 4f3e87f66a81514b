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
