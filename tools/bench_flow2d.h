/*
 * bench_flow2d.h - error against cost of the 2D flow solver (issue 3,
 * section 6), printed as markdown tables for docs/flow2d.md.
 *
 *   ct_bench_flow2d(argc, argv)   argv: options after the command name
 *     --meshes 8x2,16x4,...   meshes, the last one is the reference
 *     --ph 0.7,1.2,1.7        applied pressures
 *     --repeats N             timed repeats per solve (median), default 7
 *     --dph D                 warm-start jump in p_h, default 0.157
 *     --bubbles 1|2|3         velocity enrichment, default CM_FLOW_DEFAULT_BUBBLES
 *     --quad 2|3              Gauss points per direction (default: 3 with
 *                             bubbles 3, else CM_FLOW_DEFAULT_QUAD)
 *     --cont-steps S          continuation steps (CM_FLOW_DEFAULT_CONT_STEPS)
 *     --cont-iters I          iterations per step (CM_FLOW_DEFAULT_CONT_ITERS)
 *
 * Returns 0, or 2 for a bad option (message on stderr).
 */
#ifndef CT_BENCH_FLOW2D_H
#define CT_BENCH_FLOW2D_H

int ct_bench_flow2d(int argc, char **argv);

#endif /* CT_BENCH_FLOW2D_H */
