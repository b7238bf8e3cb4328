/*
 * ilp_int.h - the GLPK discipline shared by the two ILPs (select.c, label.c): output off, a
 * terminal hook that swallows text, an error hook that longjmps back to the caller (GLPK
 * aborts if the hook returns) after which the thread's environment is freed, and the MIP
 * options both use. Only the ILP files include this header (and with it glpk.h).
 *
 * Use:
 *     tseg_ilp_guard guard;
 *     if (setjmp(guard.jump)) { tseg_ilp_abandon(); ...GLPK failed... }
 *     tseg_ilp_begin(&guard);
 *     ...glp_* calls...
 *     tseg_ilp_end();
 * The setjmp has to be in the caller's frame, which stays active while GLPK runs. GLPK's
 * environment is thread-local, so calls on different threads are independent. Rows and
 * columns are 1-based only between begin and end.
 */
#ifndef TSEG_ILP_INT_H
#define TSEG_ILP_INT_H

#include <glpk.h>
#include <setjmp.h>

typedef struct tseg_ilp_guard {
    jmp_buf jump;
} tseg_ilp_guard;

/* Install the hooks (guard must stay alive until tseg_ilp_end or tseg_ilp_abandon). */
void tseg_ilp_begin(tseg_ilp_guard *guard);
/* Remove the error hook after the last glp_* call of a successful solve. */
void tseg_ilp_end(void);
/* After the longjmp of a GLPK error: remove the hook and free the unusable environment. */
void tseg_ilp_abandon(void);
/* MIP options: messages off, presolve on, time limit `seconds` (at least 1 ms). */
void tseg_ilp_options(glp_iocp *iocp, double seconds);

#endif /* TSEG_ILP_INT_H */
