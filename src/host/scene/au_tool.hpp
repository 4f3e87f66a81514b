/* SPDX-License-Identifier: Apache-2.0 */
// au_tool.hpp — what the AU plotter and the peak-frame tool share (host tools, C++).
//   au_split("AU01_r,AU12_r", ',')  -> { "AU01_r", "AU12_r" }   (empty fields kept: "a,,b" -> 3)
//   au_busiest_face(est)            -> the face_id with the most successful rows; ties go to the
//                                      lowest id; 0 when the estimate has no face_id column.
#ifndef AVB_AU_TOOL_HPP
#define AVB_AU_TOOL_HPP
#include <map>
#include <string>
#include <vector>
extern "C" {
#include "au_csv.h"
}

inline std::vector<std::string> au_split(const char *s, char sep)
{
    std::vector<std::string> out;
    std::string cur;
    for (const char *p = s;; p++) {
        if (*p == sep || !*p) {
            out.push_back(cur);
            cur.clear();
            if (!*p) break;
        } else cur += *p;
    }
    return out;
}

inline int au_busiest_face(const au_table &est)
{
    const int fid = au_table_col(&est, "face_id"), ok = au_table_col(&est, "success");
    if (fid < 0) return 0;
    std::map<int, int> count;
    for (int j = 0; j < est.n_rows; j++)
        if (ok < 0 || au_table_at(&est, j, ok) != 0) count[(int)au_table_at(&est, j, fid)]++;
    int best = 0, n = -1;
    for (const auto &kv : count) if (kv.second > n) { best = kv.first; n = kv.second; }
    return best;
}
#endif
