// cgal_sdf_segment.cpp - the peer of `transeg bench speed`: CGAL's shape-diameter segmentation
// (Surface Mesh Segmentation package: sdf_values, then segmentation_from_sdf_values with its
// documented defaults: 25 rays in a 120-degree cone, 5 clusters, smoothing lambda 0.26) of
// one mesh, written as a .seg file (one segment id per face, in the file's face order).
//
// usage: cgal_sdf_segment MESH.off OUT.seg
//
// Built by bench/peer/build.sh against Debian's libcgal-dev; not part of the main build.
// References: Shapira, Shamir, Cohen-Or, "Consistent mesh partitioning and skeletonisation
// using the shape diameter function", Visual Computer 2008; the CGAL manual, "Triangulated
// Surface Mesh Segmentation".
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/mesh_segmentation.h>

#include <cstdio>
#include <fstream>
#include <iostream>

typedef CGAL::Exact_predicates_inexact_constructions_kernel Kernel;
typedef CGAL::Surface_mesh<Kernel::Point_3> Mesh;
typedef boost::graph_traits<Mesh>::face_descriptor Face;

int main(int argc, char **argv)
{
    if (argc != 3) {
        std::fprintf(stderr, "usage: cgal_sdf_segment MESH.off OUT.seg\n");
        return 2;
    }
    Mesh mesh;
    std::ifstream in(argv[1]);
    if (!in || !CGAL::IO::read_OFF(in, mesh) || !CGAL::is_triangle_mesh(mesh)) {
        std::fprintf(stderr, "cgal_sdf_segment: %s: not a readable triangle mesh (OFF)\n",
                     argv[1]);
        return 1;
    }
    Mesh::Property_map<Face, double> sdf =
        mesh.add_property_map<Face, double>("f:sdf", 0.0).first;
    CGAL::sdf_values(mesh, sdf);
    Mesh::Property_map<Face, std::size_t> segment =
        mesh.add_property_map<Face, std::size_t>("f:segment", 0).first;
    std::size_t n_segments = CGAL::segmentation_from_sdf_values(mesh, sdf, segment);
    std::ofstream out(argv[2]);
    for (Face f : faces(mesh))
        out << segment[f] << '\n';
    if (!out) {
        std::fprintf(stderr, "cgal_sdf_segment: cannot write %s\n", argv[2]);
        return 1;
    }
    std::fprintf(stderr, "%s: %zu segments (%zu faces)\n", argv[1], n_segments,
                 (std::size_t)mesh.number_of_faces());
    return 0;
}
