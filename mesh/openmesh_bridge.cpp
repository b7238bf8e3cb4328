// openmesh_bridge.cpp - OpenMesh behind a C API: OBJ/PLY/STL reading and quadric decimation.
//
// Reading goes through OpenMesh's own format readers with a collecting importer (a
// BaseImporter subclass that appends every vertex and face to flat arrays), so faces keep
// their file order and none is dropped for being non-manifold, as a PolyMesh would do.
// OpenMesh's readers trust their input (they assert, loop forever or silently drop faces on
// some malformed files), so the bytes first pass the strict checks of format_check.c, which
// also give the line-numbered messages; the counts OpenMesh reports are then compared with
// what the check saw.
//
// OpenMesh's readers are process-wide singletons with per-read member state, and they
// report problems on the omerr()/omlog() streams. So every read holds one mutex, and those
// streams are disabled once (std::call_once) before the first call: nothing is printed.
// Decimation works on a local mesh and needs no lock. No C++ exception crosses the C boundary: each
// entry point catches everything (std::bad_alloc becomes TSEG_NOMEM).
//
// References: OpenMesh 9 documentation, "Mesh Input and Output" (IOManager, BaseImporter,
// Options) and the Decimater module (DecimaterT, ModQuadricT).

#include "format_check_int.h"
#include "openmesh_bridge_int.h"
extern "C" {
#include "mesh_int.h"
}

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <new>
#include <sstream>
#include <string>
#include <vector>

namespace
{

std::mutex openmesh_lock; // guards OpenMesh's reader singletons (see the file comment)
std::once_flag silence_once;

void silence_openmesh()
{
    std::call_once(silence_once, [] {
        omerr().disable();
        omlog().disable();
        omout().disable();
    });
}

using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;
using OpenMesh::IO::BaseImporter;

// Collects what a reader reports; everything else is accepted and ignored.
class Collector : public BaseImporter
{
  public:
    explicit Collector(bool triangulate) : triangulate_(triangulate)
    {
    }

    std::vector<double> vertices;
    std::vector<int32_t> corners;    // every face's corners, in file order
    std::vector<int32_t> face_start{0}; // face f: corners[face_start[f] .. face_start[f+1])
    long file_faces = 0;     // faces as the file has them
    long polygons = 0;       // faces with more than 3 corners
    long first_polygon = -1; // file index of the first one
    int first_polygon_corners = 0;
    long short_faces = 0; // faces with fewer than 3 corners
    long first_short = -1;
    long bad_index_face = -1; // first face with an invalid or out-of-range index
    long bad_index = 0;

    VertexHandle add_vertex(const OpenMesh::Vec3f &p) override
    {
        return push_vertex(p[0], p[1], p[2]);
    }
    VertexHandle add_vertex(const OpenMesh::Vec3d &p) override
    {
        return push_vertex(p[0], p[1], p[2]);
    }
    VertexHandle add_vertex() override
    {
        return push_vertex(0, 0, 0);
    }
    HalfedgeHandle add_edge(VertexHandle, VertexHandle) override
    {
        return HalfedgeHandle();
    }

    FaceHandle add_face(const VHandles &idx) override
    {
        long f = file_faces++;
        const long nv = static_cast<long>(vertices.size() / 3);
        for (const VertexHandle &vh : idx) {
            if (!vh.is_valid() || vh.idx() >= nv) {
                if (bad_index_face < 0) {
                    bad_index_face = f;
                    bad_index = vh.idx();
                }
                return FaceHandle();
            }
        }
        if (idx.size() < 3) {
            if (short_faces++ == 0) first_short = f;
            return FaceHandle();
        }
        if (idx.size() > 3) {
            if (polygons++ == 0) {
                first_polygon = f;
                first_polygon_corners = static_cast<int>(idx.size());
            }
            if (!triangulate_) return FaceHandle();
        }
        const int face = static_cast<int>(face_start.size() - 1);
        for (const VertexHandle &vh : idx) corners.push_back(vh.idx());
        face_start.push_back(static_cast<int32_t>(corners.size()));
        return FaceHandle(face);
    }
    FaceHandle add_face(HalfedgeHandle) override
    {
        return FaceHandle();
    }

    void add_face_texcoords(FaceHandle, VertexHandle, const std::vector<OpenMesh::Vec2f> &) override
    {
    }
    void add_face_texcoords(FaceHandle, VertexHandle, const std::vector<OpenMesh::Vec3f> &) override
    {
    }
    void set_face_texindex(FaceHandle, int) override
    {
    }
    void set_point(VertexHandle vh, const OpenMesh::Vec3f &p) override
    {
        if (vh.is_valid() && static_cast<size_t>(vh.idx()) < vertices.size() / 3) {
            vertices[3 * static_cast<size_t>(vh.idx())] = p[0];
            vertices[3 * static_cast<size_t>(vh.idx()) + 1] = p[1];
            vertices[3 * static_cast<size_t>(vh.idx()) + 2] = p[2];
        }
    }
    void set_halfedge(VertexHandle, HalfedgeHandle) override
    {
    }
    void set_normal(VertexHandle, const OpenMesh::Vec3f &) override
    {
    }
    void set_normal(VertexHandle, const OpenMesh::Vec3d &) override
    {
    }
    void set_color(VertexHandle, const OpenMesh::Vec3uc &) override
    {
    }
    void set_color(VertexHandle, const OpenMesh::Vec4uc &) override
    {
    }
    void set_color(VertexHandle, const OpenMesh::Vec3f &) override
    {
    }
    void set_color(VertexHandle, const OpenMesh::Vec4f &) override
    {
    }
    void set_texcoord(VertexHandle, const OpenMesh::Vec2f &) override
    {
    }
    void set_status(VertexHandle, const OpenMesh::Attributes::StatusInfo &) override
    {
    }
    void set_next(HalfedgeHandle, HalfedgeHandle) override
    {
    }
    void set_face(HalfedgeHandle, FaceHandle) override
    {
    }
    void request_face_texcoords2D() override
    {
    }
    void set_texcoord(HalfedgeHandle, const OpenMesh::Vec2f &) override
    {
    }
    void set_texcoord(VertexHandle, const OpenMesh::Vec3f &) override
    {
    }
    void set_texcoord(HalfedgeHandle, const OpenMesh::Vec3f &) override
    {
    }
    void set_status(HalfedgeHandle, const OpenMesh::Attributes::StatusInfo &) override
    {
    }
    void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec3uc &) override
    {
    }
    void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec4uc &) override
    {
    }
    void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec3f &) override
    {
    }
    void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec4f &) override
    {
    }
    void set_status(OpenMesh::EdgeHandle, const OpenMesh::Attributes::StatusInfo &) override
    {
    }
    void set_normal(FaceHandle, const OpenMesh::Vec3f &) override
    {
    }
    void set_normal(FaceHandle, const OpenMesh::Vec3d &) override
    {
    }
    void set_color(FaceHandle, const OpenMesh::Vec3uc &) override
    {
    }
    void set_color(FaceHandle, const OpenMesh::Vec4uc &) override
    {
    }
    void set_color(FaceHandle, const OpenMesh::Vec3f &) override
    {
    }
    void set_color(FaceHandle, const OpenMesh::Vec4f &) override
    {
    }
    void set_status(FaceHandle, const OpenMesh::Attributes::StatusInfo &) override
    {
    }
    void add_texture_information(int, std::string) override
    {
    }

    size_t n_vertices() const override
    {
        return vertices.size() / 3;
    }
    size_t n_faces() const override
    {
        return static_cast<size_t>(file_faces);
    }
    size_t n_edges() const override
    {
        return 0;
    }

  private:
    VertexHandle push_vertex(double x, double y, double z)
    {
        vertices.push_back(x);
        vertices.push_back(y);
        vertices.push_back(z);
        return VertexHandle(static_cast<int>(vertices.size() / 3 - 1));
    }

    bool triangulate_;
};

const char *format_name(tseg_mesh_format f)
{
    switch (f) {
    case TSEG_MESH_FORMAT_OBJ: return "OBJ";
    case TSEG_MESH_FORMAT_PLY: return "PLY";
    case TSEG_MESH_FORMAT_STL: return "STL";
    default: return "mesh";
    }
}

tseg_status read_locked(const char *name, const char *data, size_t size, tseg_mesh_format format,
                        const tseg_mesh_load_params *params, tseg_mesh *out, tseg_error *err)
{
    const char *what = format_name(format);
    tseg_mesh_int_format_info info;
    char *clean = nullptr;
    tseg_status rc = tseg_mesh_int_check_format(name, data, size, format, params->triangulate,
                                                &clean, &info, err);
    if (rc != TSEG_OK) return rc;
    std::string bytes = clean ? std::string(clean, size) : std::string(data, size);
    tseg_free(clean);

    OpenMesh::IO::Options opt;
    if (info.binary) opt += OpenMesh::IO::Options::Binary;
    if (info.big_endian) opt += OpenMesh::IO::Options::MSB;
    const char *ext = format == TSEG_MESH_FORMAT_OBJ   ? "obj"
                      : format == TSEG_MESH_FORMAT_PLY ? "ply"
                                                       : "stl";
    Collector collector(params->triangulate != 0);
    std::istringstream in(bytes, std::ios::in | std::ios::binary);
    bool ok = OpenMesh::IO::IOManager().read(in, ext, collector, opt);
    if (!ok)
        return tseg_error_set(err, TSEG_FORMAT, "%s: OpenMesh's %s reader rejected the file", name,
                              what);
    /* Backstops: the checks above should make these impossible. */
    if (collector.bad_index_face >= 0)
        return tseg_error_set(
            err, TSEG_FORMAT, "%s: face %ld: vertex index %ld out of range (%zu vertices)", name,
            collector.bad_index_face, collector.bad_index, collector.vertices.size() / 3);
    if (collector.short_faces > 0)
        return tseg_error_set(err, TSEG_FORMAT, "%s: face %ld has fewer than 3 corners", name,
                              collector.first_short);
    if (collector.polygons > 0 && !params->triangulate)
        return tseg_error_set(err, TSEG_FORMAT,
                              "%s: face %ld is a polygon with %d corners (only triangles are read "
                              "unless triangulation is enabled)",
                              name, collector.first_polygon, collector.first_polygon_corners);
    if (collector.file_faces != info.n_faces ||
        (info.n_vertices >= 0 &&
         static_cast<long long>(collector.vertices.size() / 3) != info.n_vertices))
        return tseg_error_set(err, TSEG_FORMAT,
                              "%s: the file has %lld faces but OpenMesh's %s reader passed on "
                              "%ld; face order cannot be kept",
                              name, info.n_faces, what, collector.file_faces);
    const size_t nv = collector.vertices.size() / 3, nf = collector.face_start.size() - 1;
    if (nv == 0 || nf == 0)
        return tseg_error_set(err, TSEG_FORMAT, "%s: empty %s mesh (%zu vertices, %zu faces)", name,
                              what, nv, nf);
    if (nv > static_cast<size_t>(INT32_MAX / 3) || collector.corners.size() >
                                                       static_cast<size_t>(INT32_MAX / 3))
        return tseg_error_set(err, TSEG_FORMAT, "%s: too many elements", name);

    double *vertices = static_cast<double *>(tseg_malloc_array(nv * 3, sizeof(double)));
    int32_t *starts = static_cast<int32_t *>(tseg_malloc_array(nf + 1, sizeof(int32_t)));
    int32_t *corners =
        static_cast<int32_t *>(tseg_malloc_array(collector.corners.size(), sizeof(int32_t)));
    if (!vertices || !starts || !corners) {
        tseg_free(vertices);
        tseg_free(starts);
        tseg_free(corners);
        return tseg_error_set(err, TSEG_NOMEM, "%s: out of memory", name);
    }
    std::memcpy(vertices, collector.vertices.data(), nv * 3 * sizeof(double));
    std::memcpy(starts, collector.face_start.data(), (nf + 1) * sizeof(int32_t));
    std::memcpy(corners, collector.corners.data(), collector.corners.size() * sizeof(int32_t));
    rc = tseg_mesh_int_from_polygons(name, static_cast<int32_t>(nv), vertices,
                                     static_cast<int32_t>(nf), starts, corners, out, err);
    if (rc == TSEG_OK && collector.polygons > 0)
        tseg_report_log(params->reporter, TSEG_LOG_INFO,
                        "%s: triangulated %ld polygon(s): %ld faces became %d triangles "
                        "(results are written per face of the file)",
                        name, collector.polygons, collector.file_faces, (int)out->n_faces);
    return rc;
}

struct DoubleTraits : public OpenMesh::DefaultTraits {
    typedef OpenMesh::Vec3d Point;
    typedef OpenMesh::Vec3d Normal;
};
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;

tseg_status decimate_mesh(const tseg_mesh *mesh, int32_t target_faces, tseg_mesh *out,
                          tseg_error *err)
{
    TriMesh tm;
    std::vector<TriMesh::VertexHandle> vh(static_cast<size_t>(mesh->n_vertices));
    for (int32_t v = 0; v < mesh->n_vertices; v++) {
        const double *p = mesh->vertices + 3 * static_cast<size_t>(v);
        vh[static_cast<size_t>(v)] = tm.add_vertex(TriMesh::Point(p[0], p[1], p[2]));
    }
    for (int32_t f = 0; f < mesh->n_faces; f++) {
        const int32_t *t = mesh->faces + 3 * static_cast<size_t>(f);
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
        // add_face refuses (invalid handle) faces that would make the mesh non-manifold;
        // the caller maps every original face by position, so none is lost.
        tm.add_face(vh[static_cast<size_t>(t[0])], vh[static_cast<size_t>(t[1])],
                    vh[static_cast<size_t>(t[2])]);
    }
    if (tm.n_faces() == 0)
        return tseg_error_set(err, TSEG_FORMAT, "decimate: no face could be represented");

    using Decimater = OpenMesh::Decimater::DecimaterT<TriMesh>;
    using ModQuadric = OpenMesh::Decimater::ModQuadricT<TriMesh>::Handle;
    using ModFlip = OpenMesh::Decimater::ModNormalFlippingT<TriMesh>::Handle;
    tm.request_face_normals();
    tm.update_face_normals();
    Decimater decimater(tm);
    ModQuadric quadric;
    ModFlip no_flips; // a binary module: refuses collapses that flip a face normal
    decimater.add(quadric);
    decimater.add(no_flips);
    decimater.module(quadric).unset_max_err(); // decimate by count only
    if (!decimater.initialize())
        return tseg_error_set(err, TSEG_SOLVER, "decimate: OpenMesh decimater failed to start");
    decimater.decimate_to_faces(0, static_cast<size_t>(target_faces));
    tm.garbage_collection();

    // Compact: keep referenced vertices only, in OpenMesh's order.
    std::vector<int32_t> remap(tm.n_vertices(), -1);
    std::vector<double> verts;
    std::vector<int32_t> faces;
    for (TriMesh::FaceIter fi = tm.faces_begin(); fi != tm.faces_end(); ++fi) {
        for (TriMesh::FaceVertexIter fv = tm.fv_iter(*fi); fv.is_valid(); ++fv) {
            size_t v = static_cast<size_t>(fv->idx());
            if (remap[v] < 0) {
                remap[v] = static_cast<int32_t>(verts.size() / 3);
                TriMesh::Point p = tm.point(*fv);
                verts.push_back(p[0]);
                verts.push_back(p[1]);
                verts.push_back(p[2]);
            }
            faces.push_back(remap[v]);
        }
    }
    if (faces.size() % 3 != 0 || faces.empty())
        return tseg_error_set(err, TSEG_SOLVER, "decimate: OpenMesh returned a non-triangle mesh");
    out->vertices = static_cast<double *>(tseg_malloc_array(verts.size(), sizeof(double)));
    out->faces = static_cast<int32_t *>(tseg_malloc_array(faces.size(), sizeof(int32_t)));
    if (!out->vertices || !out->faces) {
        tseg_mesh_free(out);
        return tseg_error_set(err, TSEG_NOMEM, "decimate: out of memory");
    }
    std::memcpy(out->vertices, verts.data(), verts.size() * sizeof(double));
    std::memcpy(out->faces, faces.data(), faces.size() * sizeof(int32_t));
    out->n_vertices = static_cast<int32_t>(verts.size() / 3);
    out->n_faces = static_cast<int32_t>(faces.size() / 3);
    return TSEG_OK;
}

} // namespace

extern "C" tseg_status tseg_mesh_int_bridge_read(const char *name, const void *data, size_t size,
                                                 tseg_mesh_format format,
                                                 const tseg_mesh_load_params *params,
                                                 tseg_mesh *out_mesh, tseg_error *err)
{
    std::memset(out_mesh, 0, sizeof *out_mesh);
    if (size == 0) return tseg_error_set(err, TSEG_FORMAT, "%s: empty file (0 bytes)", name);
    try {
        silence_openmesh();
        std::lock_guard<std::mutex> guard(openmesh_lock);
        tseg_status rc =
            read_locked(name, static_cast<const char *>(data), size, format, params, out_mesh, err);
        if (rc != TSEG_OK) tseg_mesh_free(out_mesh);
        return rc;
    } catch (const std::bad_alloc &) {
        tseg_mesh_free(out_mesh);
        return tseg_error_set(err, TSEG_NOMEM, "%s: out of memory in the %s reader", name,
                              format_name(format));
    } catch (const std::exception &e) {
        tseg_mesh_free(out_mesh);
        return tseg_error_set(err, TSEG_FORMAT, "%s: %s reader failed: %s", name,
                              format_name(format), e.what());
    } catch (...) {
        tseg_mesh_free(out_mesh);
        return tseg_error_set(err, TSEG_FORMAT, "%s: %s reader failed", name, format_name(format));
    }
}

extern "C" tseg_status tseg_mesh_int_bridge_decimate(const tseg_mesh *mesh, int32_t target_faces,
                                                     tseg_mesh *out_coarse, tseg_error *err)
{
    std::memset(out_coarse, 0, sizeof *out_coarse);
    try {
        silence_openmesh(); // a local mesh and decimater: no shared state, no lock
        return decimate_mesh(mesh, target_faces, out_coarse, err);
    } catch (const std::bad_alloc &) {
        tseg_mesh_free(out_coarse);
        return tseg_error_set(err, TSEG_NOMEM, "decimate: out of memory");
    } catch (...) {
        tseg_mesh_free(out_coarse);
        return tseg_error_set(err, TSEG_SOLVER, "decimate: OpenMesh failed");
    }
}
