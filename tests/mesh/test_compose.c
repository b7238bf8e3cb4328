/* Tests mesh/compose.c: the spiked dumbbell is one closed, consistently oriented manifold
   (no boundary or non-manifold edge, one component), keeps the dumbbell's neck unmoved,
   labels every spike's faces, and puts the spike faces farther from their bulb's centre than
   the bulb's own faces. */
#include "check.h"
#include "tseg_mesh.h"

#include <string.h>

static void test_spiked_dumbbell(void)
{
    static const int bulb[4] = {0, 0, 1, 1};
    static const double dirs[12] = {-1, 0, 0, 0, 1, 0, 1, 0, 0, 0, 0, -1};
    static const double lens[4] = {1.5, 1.2, 1.7, 1.4};
    tseg_mesh m = {0}, plain = {0};
    int32_t *part = NULL, *plain_part = NULL;
    CHECK_EQ(tseg_shape_spiked_dumbbell(4, 4, bulb, dirs, lens, 12.0, 0.06, &m, &part),
             TSEG_OK);
    CHECK_EQ(tseg_shape_dumbbell(4, &plain, &plain_part), TSEG_OK);
    CHECK_EQ(m.n_faces, plain.n_faces);
    tseg_topology topo;
    CHECK_EQ(tseg_topology_build(&m, &topo, NULL), TSEG_OK);
    CHECK_EQ(topo.n_boundary_edges, 0);
    CHECK_EQ(topo.n_nonmanifold_edges, 0);
    CHECK_EQ(topo.n_components, 1);
    tseg_topology_free(&topo);
    int32_t count[7] = {0};
    double far_spike[4] = {0}, far_bulb = 0;
    double *c = tseg_malloc_array((size_t)m.n_faces * 3, sizeof *c);
    tseg_mesh_face_centroids(&m, c);
    for (int32_t f = 0; f < m.n_faces; f++) {
        CHECK(part[f] >= 0 && part[f] < 7);
        count[part[f]]++;
        /* a face is a spike's or the dumbbell's own part */
        CHECK(part[f] >= 3 || part[f] == plain_part[f]);
        double cx = part[f] == 0 || (part[f] >= 3 && bulb[part[f] - 3] == 0) ? -2.0 : 2.0;
        double r = sqrt((c[3 * f] - cx) * (c[3 * f] - cx) + c[3 * f + 1] * c[3 * f + 1] +
                        c[3 * f + 2] * c[3 * f + 2]);
        if (part[f] >= 3 && r > far_spike[part[f] - 3]) far_spike[part[f] - 3] = r;
        if ((part[f] == 0 || part[f] == 2) && r > far_bulb) far_bulb = r;
    }
    for (int k = 0; k < 4; k++) {
        CHECK(count[3 + k] > 50);          /* every spike has faces */
        CHECK(far_spike[k] > 1.0 + 0.8 * lens[k]); /* and reaches out about its length */
    }
    CHECK(far_bulb < 1.0 + 0.5);
    CHECK(count[1] > 0);
    /* the neck (|x| < 1.4) is where the plain dumbbell's is */
    for (int32_t v = 0; v < m.n_vertices; v++)
        if (fabs(plain.vertices[3 * v]) < 1.4)
            CHECK(memcmp(&m.vertices[3 * v], &plain.vertices[3 * v], 3 * sizeof(double)) == 0);
    /* total area grows by the spikes */
    CHECK(tseg_mesh_total_area(&m) > 1.2 * tseg_mesh_total_area(&plain));
    tseg_free(c);
    tseg_free(part);
    tseg_free(plain_part);
    tseg_mesh_free(&m);
    tseg_mesh_free(&plain);
    /* without the part map */
    CHECK_EQ(tseg_shape_spiked_dumbbell(2, 4, bulb, dirs, lens, 12.0, 0.06, &m, NULL), TSEG_OK);
    CHECK_EQ(m.n_faces, 320);
    tseg_mesh_free(&m);
}

int main(void)
{
    RUN(test_spiked_dumbbell);
    return check_report();
}
