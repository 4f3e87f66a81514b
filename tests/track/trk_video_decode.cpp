/* SPDX-License-Identifier: Apache-2.0 */
// trk_video_decode — test tool: a video file -> raw 8-bit grey frames (OpenCV decode, BGR -> grey),
// concatenated, for tests/track/test_track_video.c. Usage: trk_video_decode IN OUT (OUT written
// as OUT.tmp.PID and renamed, so concurrent runs never read a partial file).
#include <opencv2/opencv.hpp>
#include <cstdio>
#include <string>
#include <unistd.h>

int main(int argc, char **argv)
{
    if (argc != 3) { std::fprintf(stderr, "usage: trk_video_decode IN OUT\n"); return 2; }
    cv::VideoCapture cap(argv[1]);
    if (!cap.isOpened()) { std::fprintf(stderr, "trk_video_decode: cannot open %s\n", argv[1]); return 1; }
    std::string tmp = std::string(argv[2]) + ".tmp." + std::to_string(getpid());
    FILE *f = std::fopen(tmp.c_str(), "wb");
    if (!f) { std::perror(tmp.c_str()); return 1; }
    cv::Mat fr, g;
    int n = 0;
    while (cap.read(fr)) {
        cv::cvtColor(fr, g, cv::COLOR_BGR2GRAY);
        if (g.cols != 640 || g.rows != 480 || !g.isContinuous()) {
            std::fprintf(stderr, "trk_video_decode: frame %d is %dx%d, want 640x480\n", n, g.cols, g.rows);
            return 1;
        }
        std::fwrite(g.data, 1, 640 * 480, f);
        n++;
    }
    if (std::fclose(f) || n == 0 || std::rename(tmp.c_str(), argv[2])) { std::fprintf(stderr, "trk_video_decode: write failed\n"); return 1; }
    std::printf("%d frames\n", n);
    return 0;
}
