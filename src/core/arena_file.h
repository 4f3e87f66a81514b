/* SPDX-License-Identifier: Apache-2.0 */
/* arena_file.h — a whole file read into arena memory at init (model blobs, the blendshape basis).
 *
 *   struct avb_file_bytes f;
 *   int rc = avb_arena_read_file(a, "build/models/face_cascade.bin", 64 << 20, 16, "detect",
 *                                "run make to build the model", &f);      -> f.p, f.len
 *
 * Threads: init only (the arena is not thread-safe). Memory: len bytes of `a` at `align`, kept until
 * the arena is reset (the caller parses them in place or unpacks them). Errors: -errno of open/read,
 * -EINVAL for a file that is empty, larger than max_bytes or not statable, -ENOMEM when the arena is
 * full; each logged once under module `mod`, naming the path ("PATH: cannot open: No such file or
 * directory (HINT)", "PATH: size 0: not a file of 1 .. MAX bytes", "PATH: read failed at byte N: ..."). */
#ifndef AVB_ARENA_FILE_H
#define AVB_ARENA_FILE_H
#include <stddef.h>
#include <stdint.h>
#include "core/arena.h"

struct avb_file_bytes {
    uint8_t *p;   /* arena memory */
    size_t len;   /* the file's size, 1 .. max_bytes */
};

/* hint (may be NULL) says where the file comes from; it follows the open error in parentheses. */
int avb_arena_read_file(struct avb_arena *a, const char *path, size_t max_bytes, size_t align, const char *mod,
                        const char *hint, struct avb_file_bytes *out);
#endif
