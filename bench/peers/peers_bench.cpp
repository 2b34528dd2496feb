// isoray_peers: isoray's extractors against two established peers, VTK's
// vtkFlyingEdges3D and OpenVDB's volumeToMesh.
//
// What is measured: for every input volume (command-line specs, as accepted
// by isoray::read_volume, at the isovalue the input suggests) and for 1 and
// 2 threads, the wall time of one extraction by each method:
//   isoray uniform dual contouring (plain and with a workspace), isoray
//   adaptive (tolerance 0.5 voxels), isoray Marching Cubes, VTK Flying
//   Edges (SMP backend, TBB when present), OpenVDB's dense → FloatGrid
//   conversion (its own row) and volumeToMesh at adaptivity 0 and 0.5 on
//   that grid.
// How: every method runs on the SAME in-memory volume; the copies the peers
// need (a vtkImageData in the native sample type, a float buffer for
// OpenVDB) are made once per input, outside every timing. Each method runs
// 5 times under the same isoray::ThreadLimit (a tbb::global_control, which
// also caps VTK's TBB backend and OpenVDB, both TBB-based); the table
// reports the median steady_clock time, the triangle count (a quad counts
// as 2), the time relative to Flying Edges at the same thread count and, at
// 2 threads, the speed-up over the method's own 1-thread time. isoray dual
// runs twice: plain, and with a DualContourWorkspace recycled between runs
// (repeated extraction without fresh pages).
// Building each result's mesh is timed; destroying it is not.
//
// Output: a markdown header (CPU, threads, library versions) and one table
// on stdout; progress goes to stderr.

#include <openvdb/openvdb.h>
#include <openvdb/tools/Dense.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <tbb/version.h>
#include <vtkAOSDataArrayTemplate.h>
#include <vtkFlyingEdges3D.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkVersion.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdio>
#include <exception>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "engine/extract.h"
#include "engine/io/read_volume.h"
#include "engine/volume/volume.h"
#include "octree/parallel.h"
#include "samples_as_float.h"
#include "vtk_smp.h"

namespace {

constexpr int kRepetitions = 5;
constexpr int kThreadCounts[] = {1, 2};
constexpr const char* kFlyingEdges = "VTK FlyingEdges3D";

struct Row {
    std::string input;
    int threads = 0;
    std::string method;
    double median_ms = 0.0;
    std::optional<std::size_t> triangles;  // empty for the conversion row
};

// Runs `make` kRepetitions times and returns the median wall time in ms.
// `keep` receives each result after its clock has stopped, so a result's
// destruction (freeing a large mesh) is not part of the measured time.
template <class Make, class Keep>
double median_ms(const Make& make, const Keep& keep) {
    using Clock = std::chrono::steady_clock;
    std::vector<double> ms;
    for (int r = 0; r < kRepetitions; ++r) {
        const auto t0 = Clock::now();
        auto result = make();
        const auto t1 = Clock::now();
        ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        keep(std::move(result));
    }
    std::sort(ms.begin(), ms.end());
    return ms[ms.size() / 2];
}

std::string cpu_model() {
    std::ifstream in("/proc/cpuinfo");
    for (std::string line; std::getline(in, line);) {
        if (line.rfind("model name", 0) != 0) continue;
        const auto colon = line.find(':');
        if (colon != std::string::npos)
            return line.substr(line.find_first_not_of(" \t", colon + 1));
    }
    return "unknown";
}

// A copy of the volume as vtkImageData with unit spacing, keeping the native
// sample type so that Flying Edges reads the same bytes isoray does.
vtkSmartPointer<vtkImageData> to_vtk_image(const isoray::VolumeView& view) {
    auto image = vtkSmartPointer<vtkImageData>::New();
    const auto& d = view.dims();
    image->SetDimensions(d.x(), d.y(), d.z());
    image->SetSpacing(1.0, 1.0, 1.0);
    image->SetOrigin(0.0, 0.0, 0.0);
    isoray::dispatch_dtype(view.dtype, [&](auto tag) {
        using T = decltype(tag);
        const auto s = view.samples<T>();
        vtkNew<vtkAOSDataArrayTemplate<T>> array;
        array->SetName("scalars");
        array->SetNumberOfValues(static_cast<vtkIdType>(s.size()));
        std::copy(s.begin(), s.end(), array->GetPointer(0));
        image->GetPointData()->SetScalars(array);
    });
    return image;
}

struct VdbMesh {
    std::vector<openvdb::Vec3s> points;
    std::vector<openvdb::Vec3I> triangles;
    std::vector<openvdb::Vec4I> quads;
};

void bench_input(const std::string& spec, std::vector<Row>& rows) {
    std::fprintf(stderr, "isoray_peers: reading %s\n", spec.c_str());
    const isoray::LoadedVolume loaded = isoray::read_volume(spec);
    if (!loaded.suggested_isovalue)
        throw std::runtime_error(spec + ": the input suggests no isovalue");
    const double iso = *loaded.suggested_isovalue;
    const isoray::VolumeView view = loaded.volume.view();
    const auto& d = view.dims();

    const vtkSmartPointer<vtkImageData> image = to_vtk_image(view);
    vtkNew<vtkFlyingEdges3D> flying_edges;
    flying_edges->SetInputData(image);
    flying_edges->SetValue(0, iso);
    flying_edges->ComputeNormalsOff();
    flying_edges->ComputeGradientsOff();
    flying_edges->ComputeScalarsOff();
    flying_edges->InterpolateAttributesOff();

    std::vector<float> dense_samples = isoray::peers::samples_as_float(view);
    const openvdb::CoordBBox bbox(openvdb::Coord(0, 0, 0),
                                  openvdb::Coord(d.x() - 1, d.y() - 1, d.z() - 1));
    const openvdb::tools::Dense<float, openvdb::tools::LayoutXYZ> dense(
        bbox, dense_samples.data());
    // The grid's background is what OpenVDB sees outside the volume's box.
    // The minimum sample (below the isovalue for any non-empty surface) lets
    // voxels equal to it become inactive tiles, as in a sparse density grid,
    // and closes a surface that leaves the box (isoray's close_boundary
    // convention), so OpenVDB meshes a few more triangles than the open
    // extractors there.
    const float background =
        *std::min_element(dense_samples.begin(), dense_samples.end());

    const auto triangles_of = [](const isoray::IndexedMesh& m) {
        return m.triangles.size() + 2 * m.quads.size();
    };

    for (const int threads : kThreadCounts) {
        std::fprintf(stderr, "isoray_peers: %s, %d thread(s)\n", spec.c_str(),
                     threads);
        const isoray::ThreadLimit limit(threads);
        const auto add = [&](const char* method, double ms,
                             std::optional<std::size_t> triangles) {
            rows.push_back({spec, threads, method, ms, triangles});
        };
        std::size_t triangles = 0;

        // Every isoray row through isoray::extract, the call users make.
        const isoray::ExtractParams dual{.isovalue = iso};
        const isoray::ExtractParams adaptive{
            .isovalue = iso, .method = isoray::Method::Adaptive, .tolerance = 0.5};
        const isoray::ExtractParams mc{.isovalue = iso,
                                       .method = isoray::Method::MarchingCubes};
        double ms = median_ms(
            [&] { return isoray::extract(view, dual); },
            [&](isoray::ExtractResult r) { triangles = triangles_of(r.mesh); });
        add("isoray dual (uniform)", ms, triangles);

        // The same with an ExtractWorkspace whose result is recycled
        // after each run, as a caller extracting again and again would; one
        // call before the clock fills it (the steady state, not the first
        // call).
        {
            isoray::ExtractWorkspace workspace;
            workspace.recycle(isoray::extract(view, dual, workspace));
            ms = median_ms(
                [&] { return isoray::extract(view, dual, workspace); },
                [&](isoray::ExtractResult r) {
                    triangles = triangles_of(r.mesh);
                    workspace.recycle(std::move(r));
                });
            add("isoray dual (uniform), workspace", ms, triangles);
        }

        ms = median_ms(
            [&] { return isoray::extract(view, adaptive); },
            [&](isoray::ExtractResult r) { triangles = triangles_of(r.mesh); });
        add("isoray adaptive TOL 0.5", ms, triangles);

        ms = median_ms(
            [&] { return isoray::extract(view, mc); },
            [&](isoray::ExtractResult r) { triangles = triangles_of(r.mesh); });
        add("isoray MC", ms, triangles);

        ms = median_ms(
            [&] {
                // Without Modified() a second Update() would be a no-op.
                flying_edges->Modified();
                flying_edges->Update();
                return static_cast<std::size_t>(
                    flying_edges->GetOutput()->GetNumberOfPolys());
            },
            [&](std::size_t n) { triangles = n; });
        add(kFlyingEdges, ms, triangles);

        openvdb::FloatGrid::Ptr grid;
        ms = median_ms(
            [&] {
                auto g = openvdb::FloatGrid::create(background);
                openvdb::tools::copyFromDense(dense, *g, 0.0f);
                return g;
            },
            [&](openvdb::FloatGrid::Ptr g) { grid = std::move(g); });
        add("OpenVDB dense->FloatGrid", ms, std::nullopt);

        for (const double adaptivity : {0.0, 0.5}) {
            ms = median_ms(
                [&] {
                    VdbMesh m;
                    openvdb::tools::volumeToMesh(*grid, m.points, m.triangles,
                                                 m.quads, iso, adaptivity);
                    return m;
                },
                [&](VdbMesh m) {
                    triangles = m.triangles.size() + 2 * m.quads.size();
                });
            add(adaptivity == 0.0 ? "OpenVDB volumeToMesh a=0"
                                  : "OpenVDB volumeToMesh a=0.5",
                ms, triangles);
        }
    }
}

// The row of `method` on `input` at `threads`, or null.
const Row* find_row(const std::vector<Row>& rows, const std::string& input,
                    int threads, const std::string& method) {
    for (const Row& r : rows)
        if (r.input == input && r.threads == threads && r.method == method)
            return &r;
    return nullptr;
}

void print_table(const std::vector<Row>& rows) {
    std::printf("| input | threads | method | median ms | triangles | time / FE "
                "| speed-up over 1 thread |\n");
    std::printf("|---|---:|---|---:|---:|---:|---:|\n");
    for (const Row& row : rows) {
        const Row* fe = find_row(rows, row.input, row.threads, kFlyingEdges);
        const Row* one = find_row(rows, row.input, 1, row.method);
        const std::string triangles =
            row.triangles ? std::to_string(*row.triangles) : "–";
        char speed_up[32] = "–";
        if (row.threads > 1 && one && row.median_ms > 0.0)
            std::snprintf(speed_up, sizeof speed_up, "%.2f",
                          one->median_ms / row.median_ms);
        std::printf("| %s | %d | %s | %.2f | %s | %.2f | %s |\n",
                    row.input.c_str(), row.threads, row.method.c_str(),
                    row.median_ms, triangles.c_str(),
                    fe && fe->median_ms > 0.0 ? row.median_ms / fe->median_ms
                                              : 0.0,
                    speed_up);
    }
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr,
                     "usage: isoray_peers SPEC...\n"
                     "  SPEC: a volume for isoray::read_volume with a suggested "
                     "isovalue\n  (a gen: spec, or a NRRD whose header has "
                     "'# suggested isovalue: V')\n");
        return 2;
    }
    try {
        openvdb::initialize();
        // VTK picks its SMP backend at run time; TBB is the one that the
        // thread limit (a tbb::global_control) caps.
        if (std::string(isoray::peers::vtk_smp_backend()) != "TBB" &&
            !isoray::peers::set_vtk_smp_backend("TBB"))
            std::fprintf(stderr,
                         "isoray_peers: VTK has no TBB backend; Flying Edges "
                         "is not capped by the thread limit\n");

        std::printf("# isoray vs. VTK Flying Edges vs. OpenVDB\n\n");
        std::printf("- CPU: %s\n", cpu_model().c_str());
        std::printf("- hardware threads: %u\n", std::thread::hardware_concurrency());
        std::printf("- VTK %s (SMP backend: %s), OpenVDB %s, oneTBB %s\n",
                    vtkVersion::GetVTKVersion(), isoray::peers::vtk_smp_backend(),
                    OPENVDB_LIBRARY_VERSION_STRING, TBB_VERSION_STRING);
        std::printf("- median of %d runs on the same in-memory volume; threads "
                    "capped by tbb::global_control; peers use unit spacing\n\n",
                    kRepetitions);

        std::vector<Row> rows;
        for (int a = 1; a < argc; ++a) bench_input(argv[a], rows);
        print_table(rows);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "isoray_peers: %s\n", e.what());
        return 1;
    }
    return 0;
}
