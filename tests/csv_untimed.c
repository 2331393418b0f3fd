/* csv_untimed.c: print a sweep.csv (or render.csv-compatible file) with the
 * timing columns (ns_per_sample, efficiency, time_to_1pct_s, threads) zeroed,
 * so that shell tests can compare two runs with cmp. Usage: csv_untimed FILE */
#include <stdio.h>
#include <stdlib.h>

#include "reports/csv.h"

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: csv_untimed FILE\n");
        return 2;
    }
    mc_row *rows;
    size_t count;
    mc_error err;
    if (mc_csv_read(argv[1], &rows, &count, &err)) {
        fprintf(stderr, "%s\n", err.msg);
        return 2;
    }
    printf("%s\n", mc_csv_header);
    for (size_t i = 0; i < count; i++) {
        rows[i].ns_per_sample = rows[i].efficiency = rows[i].time_to_1pct_s = 0;
        rows[i].threads = 0;
        mc_csv_write_row(stdout, &rows[i]);
        mc_row_free(&rows[i]);
    }
    free(rows);
    return 0;
}
