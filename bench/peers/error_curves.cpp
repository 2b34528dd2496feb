// isoray_error_curves: triangles against two-sided error, isoray's adaptive
// mesher across tolerances and OpenVDB's volumeToMesh across adaptivities,
// both scored by the same code (score_quality against the trilinear field).
//
// What is measured, per input (a read_volume spec at its suggested
// isovalue):
//   - isoray: extract with the adaptive mesher (triangles, projected
//     placement, close_boundary) at every tolerance, 0 being the uniform
//     mesh: embedded (the default, no crossing faces) and plain
//     (--allow-crossings); and the uniform mesh simplified (simplify_mesh)
//     at every simplify tolerance;
//   - OpenVDB: volumeToMesh on a FloatGrid copy of the samples whose
//     background is the volume's minimum (so surfaces close at the box, as
//     with close_boundary), quads split in two, at every adaptivity.
// Each mesh is scored against the trilinear interpolant of the volume padded
// by one layer of its minimum (the field both meshers close against):
// p99 of the surface → mesh distance (the exact grid-edge crossings) and of
// the mesh → surface distance (4 samples per triangle, projected onto the
// trilinear surface), in voxels, with components, χ and closedness.
//
// Output: a markdown table per input and the headline rows (OpenVDB at
// adaptivity 0.5 against isoray's smallest embedded, plain and simplified meshes whose
// larger p99 is within OpenVDB's) on stdout; one PNG per input (error
// against triangles) in DIR.

#include <openvdb/openvdb.h>
#include <openvdb/tools/Dense.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "engine/extract.h"
#include "engine/io/read_volume.h"
#include "engine/mesh/simplify_mesh.h"
#include "engine/quality/plot_report.h"
#include "engine/quality/score_quality.h"
#include "engine/volume/volume.h"
#include "samples_as_float.h"

namespace {

namespace fs = std::filesystem;

struct Point {
    std::string method;  // "isoray" or "OpenVDB"
    double parameter = 0;  // tolerance (voxels) or adaptivity
    std::size_t triangles = 0;
    double p99_surface_to_mesh = 0;  // voxels
    double p99_mesh_to_surface = 0;  // voxels
    double max_two_sided = 0;        // voxels
    std::size_t components = 0;
    long long euler = 0;
    bool closed = false;
    double error() const { return std::max(p99_surface_to_mesh, p99_mesh_to_surface); }
};

std::vector<double> parse_list(const std::string& s) {
    std::vector<double> out;
    std::stringstream in(s);
    for (std::string item; std::getline(in, item, ',');) out.push_back(std::stod(item));
    return out;
}

// The volume padded by one layer of its minimum, as float64 (exact for
// every sample type read_volume gives), one spacing further out.
isoray::Volume padded(const isoray::VolumeView& v, double fill) {
    isoray::VolumeGeometry g = v.geometry;
    g.dims += Eigen::Vector3i::Constant(2);
    g.origin_world -= g.spacing_world;
    isoray::Volume out(g, isoray::DType::Float64);
    auto s = out.samples<double>();
    std::fill(s.begin(), s.end(), fill);
    const Eigen::Vector3i& d = v.dims();
    isoray::dispatch_dtype(v.dtype, [&](auto tag) {
        using T = decltype(tag);
        const auto in = v.samples<T>();
        for (int z = 0; z < d.z(); ++z)
            for (int y = 0; y < d.y(); ++y)
                for (int x = 0; x < d.x(); ++x)
                    s[(std::size_t(z + 1) * std::size_t(g.dims.y()) + std::size_t(y + 1)) *
                          std::size_t(g.dims.x()) +
                      std::size_t(x + 1)] =
                        double(in[(std::size_t(z) * std::size_t(d.y()) + std::size_t(y)) *
                                      std::size_t(d.x()) +
                                  std::size_t(x)]);
    });
    return out;
}

Point score(const std::string& method, double parameter, const isoray::IndexedMesh& mesh,
            const isoray::VolumeView& reference, double iso) {
    const isoray::QualityReport q = isoray::score_quality(
        mesh, {.volume = reference, .isovalue = iso, .check_self_intersections = false});
    Point p;
    p.method = method;
    p.parameter = parameter;
    p.triangles = mesh.triangles.size() + 2 * mesh.quads.size();
    p.p99_surface_to_mesh = q.trilinear->surface_to_mesh.p99;
    p.p99_mesh_to_surface = q.trilinear->mesh_to_surface.p99;
    p.max_two_sided = q.trilinear->two_sided.max;
    p.components = q.topology.components;
    p.euler = q.topology.euler_characteristic;
    p.closed = q.topology.is_closed;
    return p;
}

std::string short_name(const std::string& spec) {
    std::string s = fs::path(spec).stem().string();
    std::replace(s.begin(), s.end(), ':', '-');
    return s;
}

void run_input(const std::string& spec, const std::vector<double>& tolerances,
               const std::vector<double>& simplify_tolerances,
               const std::vector<double>& adaptivities, const fs::path& dir) {
    std::fprintf(stderr, "isoray_error_curves: %s\n", spec.c_str());
    const isoray::LoadedVolume loaded = isoray::read_volume(spec);
    if (!loaded.suggested_isovalue)
        throw std::runtime_error(spec + ": the input suggests no isovalue");
    const double iso = *loaded.suggested_isovalue;
    const isoray::VolumeView view = loaded.volume.view();
    const isoray::ValueRange range = isoray::value_range(view);
    const isoray::Volume reference = padded(view, range.min);

    std::vector<Point> points;
    for (const bool embedded : {true, false})
        for (const double tol : tolerances) {
            std::fprintf(stderr, "  isoray%s tolerance %g\n", embedded ? "" : " plain", tol);
            const isoray::ExtractResult r = isoray::extract(
                view, {.isovalue = iso,
                       .method = tol > 0 ? isoray::Method::Adaptive : isoray::Method::Dual,
                       .tolerance = tol,
                       .close_boundary = true,
                       .embedded = embedded});
            points.push_back(
                score(embedded ? "isoray" : "isoray plain", tol, r.mesh, reference.view(), iso));
        }

    if (!simplify_tolerances.empty()) {
        const isoray::ExtractResult uniform = isoray::extract(
            view, {.isovalue = iso, .method = isoray::Method::Dual, .close_boundary = true});
        for (const double tol : simplify_tolerances) {
            std::fprintf(stderr, "  isoray simplified tolerance %g\n", tol);
            const isoray::SimplifyMeshResult r = isoray::simplify_mesh(
                view, uniform.mesh, {.isovalue = iso, .tolerance = tol, .close_boundary = true});
            points.push_back(score("isoray simplified", tol, r.mesh, reference.view(), iso));
        }
    }

    // OpenVDB works in index space: sample (i, j, k) at (i, j, k).
    std::vector<float> samples = isoray::peers::samples_as_float(view);
    const Eigen::Vector3i& d = view.dims();
    const openvdb::tools::Dense<float, openvdb::tools::LayoutXYZ> dense(
        openvdb::CoordBBox(openvdb::Coord(0, 0, 0),
                           openvdb::Coord(d.x() - 1, d.y() - 1, d.z() - 1)),
        samples.data());
    auto grid = openvdb::FloatGrid::create(float(range.min));
    openvdb::tools::copyFromDense(dense, *grid, 0.0f);
    for (const double a : adaptivities) {
        std::fprintf(stderr, "  OpenVDB adaptivity %g\n", a);
        std::vector<openvdb::Vec3s> vp;
        std::vector<openvdb::Vec3I> vt;
        std::vector<openvdb::Vec4I> vq;
        openvdb::tools::volumeToMesh(*grid, vp, vt, vq, iso, a);
        isoray::IndexedMesh m;
        m.points_world.reserve(vp.size());
        for (const openvdb::Vec3s& p : vp)
            m.points_world.push_back(view.geometry.origin_world +
                                     view.geometry.spacing_world.cwiseProduct(
                                         Eigen::Vector3d(p.x(), p.y(), p.z())));
        for (const openvdb::Vec3I& t : vt) m.triangles.push_back({t.x(), t.y(), t.z()});
        for (const openvdb::Vec4I& q : vq) m.quads.push_back({q.x(), q.y(), q.z(), q.w()});
        points.push_back(score("OpenVDB", a, m, reference.view(), iso));
    }

    std::printf("\n### %s (isovalue %g)\n\n", spec.c_str(), iso);
    std::printf("| method | tolerance / adaptivity | triangles | p99 surface→mesh | "
                "p99 mesh→surface | max two-sided | components | χ | closed |\n");
    std::printf("|---|---:|---:|---:|---:|---:|---:|---:|---|\n");
    for (const Point& p : points)
        std::printf("| %s | %g | %zu | %.3f | %.3f | %.3f | %zu | %lld | %s |\n",
                    p.method.c_str(), p.parameter, p.triangles, p.p99_surface_to_mesh,
                    p.p99_mesh_to_surface, p.max_two_sided, p.components, p.euler,
                    p.closed ? "yes" : "no");

    // The headline: OpenVDB at 0.5 against isoray's smallest mesh within
    // its error.
    const auto vdb = std::find_if(points.begin(), points.end(), [](const Point& p) {
        return p.method == "OpenVDB" && p.parameter == 0.5;
    });
    for (const std::string method : {"isoray", "isoray plain", "isoray simplified"}) {
        if (vdb == points.end()) break;
        const Point* best = nullptr;
        for (const Point& p : points)
            if (p.method == method && p.error() <= vdb->error() &&
                (!best || p.triangles < best->triangles))
                best = &p;
        if (best)
            std::printf("\nheadline | %s | OpenVDB a0.5: %zu at %.3f / %.3f | %s TOL %g: "
                        "%zu at %.3f / %.3f | ratio %.2f\n",
                        spec.c_str(), vdb->triangles, vdb->p99_surface_to_mesh,
                        vdb->p99_mesh_to_surface, method.c_str(), best->parameter,
                        best->triangles, best->p99_surface_to_mesh,
                        best->p99_mesh_to_surface,
                        double(best->triangles) / double(vdb->triangles));
        else
            std::printf("\nheadline | %s | no %s mesh within OpenVDB a0.5's %.3f\n",
                        spec.c_str(), method.c_str(), vdb->error());
    }

    isoray::PlotSpec plot;
    plot.title = short_name(spec) + ": p99 error against triangles";
    plot.x_label = "triangles";
    plot.y_label = "larger p99 of the two sides (voxels)";
    plot.log_x = true;
    for (const char* method : {"isoray", "isoray plain", "isoray simplified", "OpenVDB"}) {
        isoray::PlotSeries s;
        s.label = method;
        s.points = true;
        for (const Point& p : points)
            if (p.method == method && p.triangles > 0) {
                s.x.push_back(double(p.triangles));
                s.y.push_back(p.error());
            }
        plot.series.push_back(std::move(s));
    }
    isoray::write_plot_png(plot, dir / (short_name(spec) + ".png"));
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<double> tolerances{0, 0.25, 0.5, 1, 2, 4, 8, 16};
    std::vector<double> simplify_tolerances{0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.6, 0.75, 1};
    std::vector<double> adaptivities{0, 0.1, 0.25, 0.5, 0.75, 1};
    fs::path dir = ".";
    std::vector<std::string> inputs;
    try {
        for (int a = 1; a < argc; ++a) {
            const std::string arg = argv[a];
            if (arg == "--tolerances" && a + 1 < argc) tolerances = parse_list(argv[++a]);
            else if (arg == "--simplify-tolerances" && a + 1 < argc)
                simplify_tolerances = parse_list(argv[++a]);
            else if (arg == "--adaptivities" && a + 1 < argc) adaptivities = parse_list(argv[++a]);
            else if (arg == "--out" && a + 1 < argc) dir = argv[++a];
            else if (arg.rfind("--", 0) == 0) throw std::invalid_argument(arg);
            else inputs.push_back(arg);
        }
    } catch (const std::exception& e) {
        inputs.clear();
        std::fprintf(stderr, "isoray_error_curves: bad argument %s\n", e.what());
    }
    if (inputs.empty()) {
        std::fprintf(stderr,
                     "usage: isoray_error_curves [--tolerances A,B,..] [--simplify-tolerances A,B,..] "
                     "[--adaptivities A,B,..] "
                     "[--out DIR] SPEC...\n  SPEC: a volume with a suggested isovalue\n");
        return 2;
    }
    try {
        openvdb::initialize();
        fs::create_directories(dir);
        std::printf("# Triangles against two-sided p99 error: isoray and OpenVDB %s\n",
                    OPENVDB_LIBRARY_VERSION_STRING);
        for (const std::string& spec : inputs) run_input(spec, tolerances, simplify_tolerances, adaptivities, dir);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "isoray_error_curves: %s\n", e.what());
        return 1;
    }
    return 0;
}
