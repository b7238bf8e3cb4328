/*
 * ilp.c - the GLPK guard of ilp_int.h and the release of GLPK's per-thread environment.
 *
 * GLPK allocates an environment on first use in each thread and keeps it until
 * glp_free_env() is called on that thread; worker threads that solved ILPs call
 * tseg_segment_thread_cleanup() before they exit so nothing outlives them.
 */
#include "ilp_int.h"
#include "segment_int.h"

#include <math.h>

static void on_glpk_error(void *info)
{
    tseg_ilp_guard *guard = info;
    longjmp(guard->jump, 1);
}

static int on_glpk_term(void *info, const char *text)
{
    (void)info;
    (void)text;
    return 1; /* non-zero: GLPK does not print */
}

void tseg_ilp_begin(tseg_ilp_guard *guard)
{
    glp_error_hook(on_glpk_error, guard);
    glp_term_hook(on_glpk_term, NULL);
    glp_term_out(GLP_OFF);
}

void tseg_ilp_end(void)
{
    glp_error_hook(NULL, NULL);
}

void tseg_ilp_abandon(void)
{
    glp_error_hook(NULL, NULL);
    glp_free_env();
}

void tseg_ilp_options(glp_iocp *iocp, double seconds)
{
    glp_init_iocp(iocp);
    iocp->msg_lev = GLP_MSG_OFF;
    iocp->presolve = GLP_ON;
    iocp->tm_lim = (int)fmin(seconds * 1000.0, 2.0e9);
    if (iocp->tm_lim < 1) iocp->tm_lim = 1;
}

void tseg_segment_thread_cleanup(void)
{
    /* Returns 1 when the thread has no environment: nothing to do then. */
    (void)glp_free_env();
}
