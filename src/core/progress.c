/* SPDX-License-Identifier: Apache-2.0 */
#include "core/progress.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define BAR_CHARS 40

void avb_progress_init(struct avb_progress *p, void *stream)
{
    memset(p, 0, sizeof *p);
    p->stream = stream;
    p->last_pct = -1;
    if (!stream) return;
    const char *force = getenv("AVATARBOX_PROGRESS");
    if (force && !strcmp(force, "tty")) p->tty = 1;
    else if (force && !strcmp(force, "log")) p->tty = 0;
    else p->tty = isatty(fileno((FILE *)stream));
}

void avb_progress_set(struct avb_progress *p, const char *what, uint64_t done, uint64_t total)
{
    if (!p->stream || !p->tty || !total) return;
    if (done > total) done = total;
    int pct = (int)(done * 100 / total);
    if (pct == p->last_pct && what == p->what) return;
    p->last_pct = pct;
    p->what = what;
    char bar[BAR_CHARS + 1];
    for (int i = 0; i < BAR_CHARS; i++) bar[i] = i < pct * BAR_CHARS / 100 ? '#' : '.';
    bar[BAR_CHARS] = 0;
    fprintf((FILE *)p->stream, "\r  %-10s [%s] %3d%%", what, bar, pct);
    fflush((FILE *)p->stream);
    p->drawn = 1;
}

void avb_progress_end(struct avb_progress *p)
{
    if (!p->stream || !p->drawn) return;
    fputs("\r\033[K", (FILE *)p->stream); /* carriage return, erase to the end of the line */
    fflush((FILE *)p->stream);
    p->drawn = 0;
    p->last_pct = -1;
}
