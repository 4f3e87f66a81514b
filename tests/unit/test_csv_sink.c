/* SPDX-License-Identifier: Apache-2.0 */
/* test_csv_sink.c — rows pushed from one thread reach the file in order through the writer thread,
 * the file appears under its name only at close, and nothing is allocated per row. */
#include "../support/test.h"
#include "../support/alloc_count.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "app/csv_sink.h"

static char mem[(CSV_SINK_ROW_MAX + 64) * 40];

TEST(rows_arrive_in_order_and_the_file_is_renamed_at_close)
{
    char path[64];
    snprintf(path, sizeof path, "/tmp/avb-csv-%d.csv", (int)getpid());
    struct avb_arena a;
    avb_arena_init(&a, "csv test", mem, sizeof mem);
    struct csv_sink *k;
    CHECK_EQ_INT(csv_sink_open(path, "frame, value\n", &a, 32, &k), 0);
    CHECK(access(path, F_OK) != 0); /* only the .tmp exists while rows flow */
    /* The first row before counting: the writer thread is then running (a sanitizer runtime
     * allocates in a new thread's start-up, which is not ours to count). */
    char row[64];
    uint32_t pushed = 0;
    int n0 = snprintf(row, sizeof row, "%d, %d\n", 1, 7);
    if (csv_sink_push(k, row, (size_t)n0) == 0) pushed++;
    for (int w = 0; w < 2000 && csv_sink_rows(k) < 1; w++) usleep(1000);
    alloc_count_arm();
    for (int i = 2; i <= 2000; i++) {
        int n = snprintf(row, sizeof row, "%d, %d\n", i, i * 7);
        if (csv_sink_push(k, row, (size_t)n) == 0) pushed++;
        if (i % 16 == 0) usleep(200); /* let the writer keep up most of the time */
    }
    alloc_count_disarm();
    CHECK_EQ_INT(alloc_count_allocations(), 0);
    CHECK_EQ_INT(csv_sink_close(k), 0);
    CHECK_EQ_INT(pushed + csv_sink_dropped(k), 2000);
    CHECK_EQ_INT(csv_sink_rows(k), pushed);
    NOTE("%u rows written, %u dropped", pushed, csv_sink_dropped(k));
    FILE *f = fopen(path, "r");
    CHECK(f != NULL);
    if (!f) return;
    char line[128];
    CHECK(fgets(line, sizeof line, f) && strcmp(line, "frame, value\n") == 0);
    int last = 0, lines = 0, ordered = 1;
    while (fgets(line, sizeof line, f)) {
        int i, v;
        if (sscanf(line, "%d, %d", &i, &v) != 2 || v != i * 7 || i <= last) ordered = 0;
        last = i;
        lines++;
    }
    fclose(f);
    CHECK(ordered);
    CHECK_EQ_INT(lines, pushed);
    unlink(path);
}

TEST(an_unwritable_path_is_an_error_naming_it)
{
    struct avb_arena a;
    avb_arena_init(&a, "csv test", mem, sizeof mem);
    struct csv_sink *k;
    CHECK(csv_sink_open("/nonexistent-dir/x.csv", "h\n", &a, 4, &k) < 0);
    CHECK(k == NULL);
}

int main(void)
{
    RUN(rows_arrive_in_order_and_the_file_is_renamed_at_close);
    RUN(an_unwritable_path_is_an_error_naming_it);
    return test_summary();
}
