/*
 * tseg_core.h - status codes, checked allocation, callbacks, seeded RNG, arrays, timers,
 * reading a whole file.
 *
 * Everything else in transeg stands on this header. It uses only libc and libm.
 *
 * Errors: every fallible function returns a tseg_status; a human-readable message goes into a
 * caller-supplied tseg_error (which may be NULL when the caller does not care). There is no
 * global error state.
 *
 * Allocation: tseg_malloc and friends check for size overflow and support fault injection for
 * tests (tseg_alloc_fail_after). The injection counter is thread-local, so tests that use it
 * must allocate on the thread that armed it.
 */
#ifndef TSEG_CORE_H
#define TSEG_CORE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---------------------------------------------------------------- status and errors */

typedef enum tseg_status {
    TSEG_OK = 0,
    TSEG_NOMEM,      /* allocation failed (or was made to fail) */
    TSEG_INVAL,      /* bad argument from the caller: a programming or usage error */
    TSEG_IO,         /* reading or writing a file failed */
    TSEG_FORMAT,     /* input data is malformed (mesh, .seg, labels, archive entry) */
    TSEG_DB,         /* the SQLite store reported an error or holds inconsistent data */
    TSEG_SOLVER,     /* a numerical or ILP solver failed */
    TSEG_INFEASIBLE, /* an optimisation problem has no feasible point */
    TSEG_NUMERIC,    /* NaN/inf or an ill-conditioned computation */
    TSEG_NOTFOUND,   /* a named thing (shape, file, entry) does not exist */
    TSEG_CANCELED    /* a progress callback asked to stop */
} tseg_status;

/* Short constant name of a status ("ok", "out of memory", ...). Never NULL. */
const char *tseg_status_str(tseg_status status);

#define TSEG_ERROR_MSG_SIZE 512

/* Caller-owned error record: the status of the first failure and its message. */
typedef struct tseg_error {
    tseg_status status;
    char msg[TSEG_ERROR_MSG_SIZE];
} tseg_error;

/* Clear an error record (status TSEG_OK, empty message). err may be NULL. */
void tseg_error_clear(tseg_error *err);

/*
 * Record a failure: sets err->status and formats the message (printf-style). If err already
 * holds a failure, the new text is prepended as context ("outer: inner") only when
 * tseg_error_wrap is used; tseg_error_set overwrites. err may be NULL. Returns status so that
 * callers can write `return tseg_error_set(err, TSEG_FORMAT, "...")`.
 */
tseg_status tseg_error_set(tseg_error *err, tseg_status status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Prefix the message already in err with more context: "<context>: <old message>". */
tseg_status tseg_error_wrap(tseg_error *err, tseg_status status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* ---------------------------------------------------------------- allocation */

/* malloc/calloc/realloc/free with overflow checks; return NULL on failure (or injection). */
void *tseg_malloc(size_t size);
void *tseg_calloc(size_t count, size_t size);
void *tseg_malloc_array(size_t count, size_t size);
void *tseg_realloc_array(void *ptr, size_t count, size_t size);
char *tseg_strdup(const char *s);
void tseg_free(void *ptr);

/*
 * Fault injection for tests: after n more successful allocations, every following allocation
 * on this thread fails until tseg_alloc_fail_after(-1) disarms it. Returns the number of
 * allocations made since the last call (useful to size a fail-the-Nth loop).
 */
long tseg_alloc_fail_after(long n);

/* ---------------------------------------------------------------- callbacks */

typedef enum tseg_log_level {
    TSEG_LOG_DEBUG = 0,
    TSEG_LOG_INFO = 1,
    TSEG_LOG_WARN = 2,
    TSEG_LOG_ERROR = 3
} tseg_log_level;

/* Log sink: user first, then level and a complete message without trailing newline. */
typedef void (*tseg_log_fn)(void *user, tseg_log_level level, const char *msg);

/*
 * Progress sink: stage name, units done, units total (total <= 0 when unknown). Return
 * non-zero to ask the caller to stop; the caller then returns TSEG_CANCELED.
 */
typedef int (*tseg_progress_fn)(void *user, const char *stage, long done, long total);

/* A log + progress pair, passed by pointer through long-running calls. Any field may be NULL. */
typedef struct tseg_reporter {
    tseg_log_fn log;
    tseg_progress_fn progress;
    void *user;
} tseg_reporter;

/* Send a formatted message to rep->log (no-op when rep or rep->log is NULL). */
void tseg_report_log(const tseg_reporter *rep, tseg_log_level level, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Forward to rep->progress; returns its value (0 when there is no callback). */
int tseg_report_progress(const tseg_reporter *rep, const char *stage, long done, long total);

/* ---------------------------------------------------------------- seeded RNG */

/* xoshiro256** generator, seeded through splitmix64. Plain data: copy it to fork a stream. */
typedef struct tseg_rng {
    uint64_t s[4];
} tseg_rng;

void tseg_rng_seed(tseg_rng *rng, uint64_t seed);
uint64_t tseg_rng_next(tseg_rng *rng);
/* Uniform double in [0, 1). */
double tseg_rng_uniform(tseg_rng *rng);
/* Uniform integer in [0, n); n > 0. Unbiased (rejection sampling). */
uint64_t tseg_rng_below(tseg_rng *rng, uint64_t n);
/* Standard normal deviate (Box-Muller, no cached state). */
double tseg_rng_normal(tseg_rng *rng);
/* A uniformly random rotation, row-major R [9] (from a normalised Gaussian quaternion). */
void tseg_rng_rotation(tseg_rng *rng, double *R);

/* 64-bit FNV-1a hash of a byte range, continuing from h (start with TSEG_HASH_INIT). */
#define TSEG_HASH_INIT 0xcbf29ce484222325ULL
uint64_t tseg_hash_bytes(uint64_t h, const void *data, size_t size);

/* ---------------------------------------------------------------- growable arrays */

/* Growable array of fixed-size elements. Zero-initialise ({0}) or call tseg_vec_init. */
typedef struct tseg_vec {
    void *data;
    size_t size;     /* elements in use */
    size_t capacity; /* elements allocated */
    size_t elem_size;
} tseg_vec;

void tseg_vec_init(tseg_vec *vec, size_t elem_size);
/* Ensure room for at least capacity elements. TSEG_NOMEM on failure (vec unchanged). */
tseg_status tseg_vec_reserve(tseg_vec *vec, size_t capacity);
/* Append one element copied from elem. */
tseg_status tseg_vec_push(tseg_vec *vec, const void *elem);
/* Append count elements copied from elems. */
tseg_status tseg_vec_append(tseg_vec *vec, const void *elems, size_t count);
/* Free the storage; vec can be reused after tseg_vec_init. */
void tseg_vec_free(tseg_vec *vec);
/* Hand the storage to the caller (free with tseg_free) and reset vec to empty. */
void *tseg_vec_release(tseg_vec *vec);

#define TSEG_VEC_AT(vec, type, i) (((type *)(vec)->data)[i])

/* ---------------------------------------------------------------- files */

/*
 * Read the whole file at path into a new buffer: *out_data receives the contents followed by
 * one NUL byte (so text parsers may treat it as a string; caller frees with tseg_free) and
 * *out_size the number of content bytes (without the NUL). max_bytes > 0 refuses a larger
 * file with TSEG_FORMAT; max_bytes <= 0 means no limit. Regular files are read at their
 * stat size (and past it, should they grow meanwhile); pipes and devices are read to their
 * end. Errors name the path: TSEG_NOTFOUND when it does not exist, TSEG_IO when it cannot be
 * opened or read or is a directory, TSEG_NOMEM. Nothing is returned on failure. Reentrant.
 */
tseg_status tseg_file_read(const char *path, int64_t max_bytes, unsigned char **out_data,
                           size_t *out_size, tseg_error *err);

/* ---------------------------------------------------------------- timers */

/* Monotonic wall-clock seconds (arbitrary origin). */
double tseg_time_now(void);

#ifdef __cplusplus
}
#endif

#endif /* TSEG_CORE_H */
