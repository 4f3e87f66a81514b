/* SPDX-License-Identifier: Apache-2.0 */
// trk_clip_oracle — test tool: dlib's HOG face detector and 68-point shape predictor on every frame
// of a video, the reference the tracker's landmarks are measured against (tests/track). Frames
// are scaled into 640x480 exactly as src/input does for `avatarbox run --input` (aspect kept,
// centred on black, INTER_LINEAR when enlarging), the predictor sees dlib's grey ((r+g+b)/3) of
// that frame, and so does the HOG detector (no further upsampling: its window is 80 px, the faces
// of the 320x240 clips are 80..160 px once scaled).
//   trk_clip_oracle MODEL.dat CLIP OUT.txt
// OUT.txt: "frame N faces K" then K lines "box l t r b pts x0 y0 ... x67 y67" (640x480 pixels,
// dlib's inclusive box corners), written as OUT.txt.tmp.PID and renamed.
#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <opencv2/opencv.hpp>
#include <cstdio>
#include <string>
#include <unistd.h>

int main(int argc, char **argv)
{
    if (argc != 4) { std::fprintf(stderr, "usage: trk_clip_oracle MODEL.dat CLIP OUT.txt\n"); return 2; }
    dlib::shape_predictor sp;
    try {
        dlib::deserialize(argv[1]) >> sp;
    } catch (std::exception &e) {
        std::fprintf(stderr, "trk_clip_oracle: %s: %s\n", argv[1], e.what());
        return 1;
    }
    cv::VideoCapture cap(argv[2]);
    if (!cap.isOpened()) { std::fprintf(stderr, "trk_clip_oracle: cannot open %s\n", argv[2]); return 1; }
    std::string tmp = std::string(argv[3]) + ".tmp." + std::to_string(getpid());
    FILE *f = std::fopen(tmp.c_str(), "w");
    if (!f) { std::perror(tmp.c_str()); return 1; }
    dlib::frontal_face_detector hog = dlib::get_frontal_face_detector();
    cv::Mat fr, scaled;
    int n = 0;
    while (cap.read(fr)) {
        double s = std::min(640.0 / fr.cols, 480.0 / fr.rows);
        int sw = std::max(1, (int)(fr.cols * s + 0.5)), sh = std::max(1, (int)(fr.rows * s + 0.5));
        cv::Mat out(480, 640, CV_8UC3, cv::Scalar(0, 0, 0));
        if (sw == fr.cols && sh == fr.rows) scaled = fr;
        else cv::resize(fr, scaled, cv::Size(sw, sh), 0, 0, s < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
        scaled.copyTo(out(cv::Rect((640 - sw) / 2, (480 - sh) / 2, sw, sh)));
        dlib::array2d<unsigned char> g(480, 640);
        for (int y = 0; y < 480; y++)
            for (int x = 0; x < 640; x++) {
                const cv::Vec3b &p = out.at<cv::Vec3b>(y, x);
                g[y][x] = (unsigned char)((p[0] + p[1] + p[2]) / 3);
            }
        std::vector<dlib::rectangle> dets = hog(g);
        std::fprintf(f, "frame %d faces %zu\n", n, dets.size());
        for (const dlib::rectangle &r : dets) {
            dlib::full_object_detection d = sp(g, r);
            std::fprintf(f, "box %ld %ld %ld %ld pts", r.left(), r.top(), r.right(), r.bottom());
            for (unsigned long k = 0; k < d.num_parts(); k++) std::fprintf(f, " %ld %ld", d.part(k).x(), d.part(k).y());
            std::fprintf(f, "\n");
        }
        n++;
    }
    if (std::fclose(f) || n == 0 || std::rename(tmp.c_str(), argv[3])) { std::fprintf(stderr, "trk_clip_oracle: write failed\n"); return 1; }
    std::printf("%d frames\n", n);
    return 0;
}
