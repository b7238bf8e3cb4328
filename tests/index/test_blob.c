/* Tests index/blob.c: BLOB arrays are little-endian whatever the host order, and round-trip
   exactly. */
#include "check.h"
#include "store_int.h"

#include <string.h>

static void test_layout(void)
{
    int32_t ints[2] = {1, -2};
    unsigned char bytes[8];
    tseg_blob_put_i32(bytes, ints, 2);
    const unsigned char expect_i[8] = {1, 0, 0, 0, 0xfe, 0xff, 0xff, 0xff};
    CHECK(!memcmp(bytes, expect_i, 8));
    double one = 1.0;
    unsigned char dbytes[8];
    tseg_blob_put_f64(dbytes, &one, 1);
    const unsigned char expect_d[8] = {0, 0, 0, 0, 0, 0, 0xf0, 0x3f}; /* IEEE-754 1.0, LSB first */
    CHECK(!memcmp(dbytes, expect_d, 8));
}

static void test_round_trip(void)
{
    double values[3] = {-0.0, 3.25e-300, 1e300}, back[3];
    unsigned char buf[3 * sizeof(double)];
    tseg_blob_put_f64(buf, values, 3);
    tseg_blob_get_f64(back, buf, 3);
    CHECK(!memcmp(values, back, sizeof values));
    int32_t ints[3] = {INT32_MIN, 0, INT32_MAX}, iback[3];
    unsigned char ibuf[3 * sizeof(int32_t)];
    tseg_blob_put_i32(ibuf, ints, 3);
    tseg_blob_get_i32(iback, ibuf, 3);
    CHECK(!memcmp(ints, iback, sizeof ints));
}

int main(void)
{
    RUN(test_layout);
    RUN(test_round_trip);
    return check_report();
}
