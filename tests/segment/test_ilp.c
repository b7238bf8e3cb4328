/*
 * Tests segment/ilp.c: the MIP options both ILPs use, the guard (hooks installed, a tiny
 * integer program solved between tseg_ilp_begin and tseg_ilp_end, a GLPK error caught by the
 * longjmp instead of an abort), and the release of GLPK's per-thread environment
 * (tseg_segment_thread_cleanup), also on a worker thread.
 */
#include "check.h"
#include "ilp_int.h"
#include "segment_int.h"

#include <pthread.h>
#include <string.h>

/* tseg_ilp_options: messages off, presolve on, the time limit in ms (at least 1, capped),
   every other field GLPK's default. */
static void test_options(void)
{
    glp_iocp defaults, iocp;
    glp_init_iocp(&defaults);
    const double seconds[5] = {2.5, 1.0, 0.0, 1e-6, 1e9};
    const int want_ms[5] = {2500, 1000, 1, 1, 2000000000};
    for (int t = 0; t < 5; t++) {
        memset(&iocp, 0x5a, sizeof iocp);
        tseg_ilp_options(&iocp, seconds[t]);
        CHECK_EQ(iocp.msg_lev, GLP_MSG_OFF);
        CHECK_EQ(iocp.presolve, GLP_ON);
        CHECK_EQ(iocp.tm_lim, want_ms[t]);
        CHECK(iocp.tm_lim >= 1);
        /* the rest as glp_init_iocp leaves it */
        CHECK_EQ(iocp.br_tech, defaults.br_tech);
        CHECK_EQ(iocp.bt_tech, defaults.bt_tech);
        CHECK(iocp.tol_int == defaults.tol_int && iocp.tol_obj == defaults.tol_obj);
        CHECK_EQ(iocp.out_frq, defaults.out_frq);
        CHECK(iocp.mip_gap == defaults.mip_gap);
        CHECK(iocp.cb_func == defaults.cb_func);
        CHECK_EQ(iocp.gmi_cuts, defaults.gmi_cuts);
        CHECK_EQ(iocp.binarize, defaults.binarize);
    }
}

/* max 5x + 4y s.t. 6x + 4y <= 24, x + 2y <= 6, x, y >= 0 integer: the LP optimum (3, 1.5)
   is fractional, the integer one (4, 0) with 20 unique. Returns 0 on success. */
static int solve_tiny(double *out_obj, double *out_x, double *out_y)
{
    tseg_ilp_guard guard;
    glp_prob *volatile lp = NULL;
    if (setjmp(guard.jump)) {
        tseg_ilp_abandon();
        return -1;
    }
    tseg_ilp_begin(&guard);
    lp = glp_create_prob();
    glp_set_obj_dir(lp, GLP_MAX);
    glp_add_rows(lp, 2);
    glp_set_row_bnds(lp, 1, GLP_UP, 0, 24);
    glp_set_row_bnds(lp, 2, GLP_UP, 0, 6);
    glp_add_cols(lp, 2);
    for (int j = 1; j <= 2; j++) {
        glp_set_col_bnds(lp, j, GLP_LO, 0, 0);
        glp_set_col_kind(lp, j, GLP_IV);
    }
    glp_set_obj_coef(lp, 1, 5);
    glp_set_obj_coef(lp, 2, 4);
    int ia[5] = {0, 1, 1, 2, 2}, ja[5] = {0, 1, 2, 1, 2};
    double ar[5] = {0, 6, 4, 1, 2};
    glp_load_matrix(lp, 4, ia, ja, ar);
    glp_iocp iocp;
    tseg_ilp_options(&iocp, 5.0);
    int rc = glp_intopt(lp, &iocp);
    int status = glp_mip_status(lp);
    *out_obj = glp_mip_obj_val(lp);
    *out_x = glp_mip_col_val(lp, 1);
    *out_y = glp_mip_col_val(lp, 2);
    glp_delete_prob(lp);
    tseg_ilp_end();
    return rc == 0 && status == GLP_OPT ? 0 : 1;
}

static void test_guard_and_solve(void)
{
    double obj = 0, x = -1, y = -1;
    CHECK_EQ(solve_tiny(&obj, &x, &y), 0);
    CHECK_NEAR(obj, 20, 1e-9);
    CHECK_NEAR(x, 4, 1e-9);
    CHECK_NEAR(y, 0, 1e-9);
    /* a GLPK error (a column index out of range) longjmps back instead of aborting; the
       environment is freed and the next solve starts a new one */
    tseg_ilp_guard guard;
    volatile int caught = 0;
    if (setjmp(guard.jump)) {
        tseg_ilp_abandon();
        caught = 1;
    } else {
        tseg_ilp_begin(&guard);
        glp_prob *lp = glp_create_prob();
        glp_add_cols(lp, 1);
        glp_set_col_bnds(lp, 5, GLP_LO, 0, 0); /* GLPK: column number out of range */
        glp_delete_prob(lp);
        tseg_ilp_end();
    }
    CHECK_EQ(caught, 1);
    obj = 0;
    CHECK_EQ(solve_tiny(&obj, &x, &y), 0);
    CHECK_NEAR(obj, 20, 1e-9);
}

/* tseg_segment_thread_cleanup: harmless with no environment, twice in a row, and between
   solves. */
static void test_thread_cleanup(void)
{
    tseg_segment_thread_cleanup();
    tseg_segment_thread_cleanup();
    double obj = 0, x, y;
    CHECK_EQ(solve_tiny(&obj, &x, &y), 0);
    tseg_segment_thread_cleanup();
    tseg_segment_thread_cleanup();
    obj = 0;
    CHECK_EQ(solve_tiny(&obj, &x, &y), 0);
    CHECK_NEAR(obj, 20, 1e-9);
    tseg_segment_thread_cleanup();
}

/* A worker thread solves, then releases its environment (as the CLI's workers do). */
static void *worker(void *arg)
{
    double *obj = arg, x, y;
    if (solve_tiny(obj, &x, &y) != 0) *obj = -1;
    tseg_segment_thread_cleanup();
    tseg_segment_thread_cleanup();
    return NULL;
}

static void test_worker_threads(void)
{
    pthread_t th[2];
    double obj[2] = {0, 0};
    for (int k = 0; k < 2; k++) CHECK(pthread_create(&th[k], NULL, worker, &obj[k]) == 0);
    for (int k = 0; k < 2; k++) pthread_join(th[k], NULL);
    CHECK_NEAR(obj[0], 20, 1e-9);
    CHECK_NEAR(obj[1], 20, 1e-9);
}

int main(void)
{
    RUN(test_options);
    RUN(test_guard_and_solve);
    RUN(test_thread_cleanup);
    RUN(test_worker_threads);
    tseg_segment_thread_cleanup();
    return check_report();
}
