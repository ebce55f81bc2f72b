/*
 * bench_frontier.h - `crusher bench frontier RUNS.csv COUNTS.csv [--svg F]`:
 * the time-dependent error-cost frontier table and Pareto plot of the
 * tick (tools/frontier.sh makes the two CSV files; docs/performance.md).
 */
#ifndef CT_BENCH_FRONTIER_H
#define CT_BENCH_FRONTIER_H

#include "cli.h"

/* argv: the options after "frontier".  0, CT_EXIT_USAGE or CT_EXIT_FAIL. */
int ct_bench_frontier(const ct_io *io, int argc, char **argv);

#endif /* CT_BENCH_FRONTIER_H */
