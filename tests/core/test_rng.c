/* Tests core/rng.c: determinism, range and rough uniformity. */
#include "check.h"
#include "tseg_core.h"

static void test_determinism(void)
{
    tseg_rng a, b, c;
    tseg_rng_seed(&a, 42);
    tseg_rng_seed(&b, 42);
    tseg_rng_seed(&c, 43);
    int same_c = 0;
    for (int i = 0; i < 100; i++) {
        uint64_t x = tseg_rng_next(&a);
        CHECK(x == tseg_rng_next(&b));
        if (x == tseg_rng_next(&c)) same_c++;
    }
    CHECK(same_c < 3);
}

static void test_ranges(void)
{
    tseg_rng r;
    tseg_rng_seed(&r, 7);
    int counts[10] = {0};
    double sum = 0, sum2 = 0;
    for (int i = 0; i < 100000; i++) {
        double u = tseg_rng_uniform(&r);
        CHECK(u >= 0.0 && u < 1.0);
        uint64_t k = tseg_rng_below(&r, 10);
        CHECK(k < 10);
        counts[k]++;
        double g = tseg_rng_normal(&r);
        sum += g;
        sum2 += g * g;
    }
    for (int k = 0; k < 10; k++) CHECK(counts[k] > 9500 && counts[k] < 10500);
    CHECK_NEAR(sum / 100000, 0.0, 0.02);
    CHECK_NEAR(sum2 / 100000, 1.0, 0.03);
}

/* tseg_rng_rotation: orthonormal with determinant +1, and deterministic. */
static void test_rotation(void)
{
    tseg_rng a, b;
    tseg_rng_seed(&a, 11);
    tseg_rng_seed(&b, 11);
    for (int t = 0; t < 100; t++) {
        double R[9], S[9];
        tseg_rng_rotation(&a, R);
        tseg_rng_rotation(&b, S);
        for (int i = 0; i < 9; i++) CHECK(R[i] == S[i]);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double dot = 0;
                for (int k = 0; k < 3; k++) dot += R[3 * i + k] * R[3 * j + k];
                CHECK_NEAR(dot, i == j ? 1.0 : 0.0, 1e-12);
            }
        double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
                     R[2] * (R[3] * R[7] - R[4] * R[6]);
        CHECK_NEAR(det, 1.0, 1e-12);
    }
}

int main(void)
{
    RUN(test_determinism);
    RUN(test_ranges);
    RUN(test_rotation);
    return check_report();
}
