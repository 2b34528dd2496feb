#include "stream_command.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "engine/exceptions.h"
#include "engine/io/file_source.h"
#include "engine/io/write_streamed_mesh.h"
#include "engine/region/stream_mesh.h"
#include "octree/parallel.h"
#include "progress.h"

namespace isoray::cli {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A "Vm...:" line of /proc/self/status, bytes (0 where there is none).
std::size_t status_bytes(const std::string& field) {
    std::ifstream in("/proc/self/status");
    for (std::string line; std::getline(in, line);)
        if (line.starts_with(field + ":")) {
            std::istringstream s(line.substr(field.size() + 1));
            std::size_t kib = 0;
            s >> kib;
            return kib * 1024;
        }
    return 0;
}

}  // namespace

int run_mesh_streamed(const MeshOptions& o) {
    if (o.brick != 0 && o.brick < 4)
        throw UsageError("--brick needs at least 4 cells a side");
    if (o.adaptive && o.brick != 0 &&
        (o.brick < 8 || (o.brick & (o.brick - 1)) != 0))
        throw UsageError("--brick needs a power of two >= 8 with --adaptive");
    ThreadLimit limit(o.threads);
    const auto t0 = Clock::now();
    const VolumeFileLayout layout = o.input.describe();
    const FileSource source(layout);
    const int brick_cells = o.brick ? o.brick : o.adaptive ? 32 : 64;
    // The limit is the process's: the bricks get three quarters of what
    // its footprint so far leaves, the rest is for the vertex front and
    // the write buffers. Checked before the pass over the file.
    const std::size_t resident = status_bytes("VmRSS");
    const std::size_t one =
        stream_mesh_brick_bytes(brick_cells, layout.dtype, bool(o.adaptive));
    const std::size_t brick_budget =
        o.max_memory > resident ? (o.max_memory - resident) / 4 * 3 : 0;
    if (brick_budget < one) {
        const std::size_t least = resident + one / 3 * 4 + (1 << 20);
        throw UsageError(
            "--max-memory " + std::to_string(o.max_memory >> 20) +
            " MiB holds no brick of " + std::to_string(brick_cells) +
            "^3 cells (about " + std::to_string(one >> 20) +
            " MiB each while meshed, after the process's own " +
            std::to_string(resident >> 20) + " MiB): give at least " +
            std::to_string((least >> 20) + 1) + "M, or a smaller --brick");
    }
    // The output's folder is checked before the pass over the file.
    StreamedMeshWriter writer(
        o.out, {.binary = !o.ascii,
                .precision = o.single ? CoordinatePrecision::Float
                                      : CoordinatePrecision::Double});
    // A pass over the file: the range, and every sample checked finite,
    // before anything is written.
    const ValueRange range = source.value_range();
    const double iso = choose_isovalue(o.iso, layout.suggested_isovalue, range);
    const double range_seconds = seconds_since(t0);

    StreamMeshParams p = stream_params(o, iso, brick_cells);
    p.max_bytes = brick_budget;

    std::optional<examples::Progress> progress(std::in_place, "isoray");
    p.progress = [&](std::size_t done, std::size_t total) {
        progress->show("meshing by bricks", done, total);
    };
    const auto t_mesh = Clock::now();
    const StreamMeshStats st = stream_mesh(source, p, writer);
    const double mesh_seconds = seconds_since(t_mesh);
    const auto t_write = Clock::now();
    writer.commit();
    const double write_seconds = seconds_since(t_write);
    progress.reset();  // clears its line before the summary
    const std::size_t peak_rss = status_bytes("VmHWM");
    const int threads =
        o.threads > 0 ? o.threads : int(std::thread::hardware_concurrency());

    const Eigen::Vector3i& d = layout.geometry.dims;
    std::cout << "input:      " << o.input.spec << "  (" << d.x() << " "
              << d.y() << " " << d.z() << ", " << dtype_name(layout.dtype)
              << ", range " << range.min << " .. " << range.max
              << ", read by bricks)\n"
              << "isovalue:   " << iso << "\n"
              << "method:     dual (" << o.placement << " placement)"
              << (o.adaptive
                      ? ", adaptive tolerance " + std::to_string(*o.adaptive)
                      : "")
              << "  (threads " << threads << ")\n"
              << "bricks:     " << st.bricks << " of " << brick_cells
              << "^3 cells, " << st.surface_bricks << " with surface, "
              << st.bricks_in_flight << " in flight\n"
              << "memory:     peak " << (peak_rss >> 20) << " MiB of "
              << (o.max_memory >> 20) << " MiB allowed\n"
              << "mesh:       " << st.vertices << " vertices, " << st.triangles
              << " triangles, " << st.quads << " quads\n"
              << "output:     " << o.out << "\n"
              << "extract_seconds: " << mesh_seconds << "\n";

    if (!o.stats_json.empty()) {
        const nlohmann::json stats = {
            {"input", o.input.spec},
            {"dims", {d.x(), d.y(), d.z()}},
            {"dtype", std::string(dtype_name(layout.dtype))},
            {"isovalue", iso},
            {"method", "dual"},
            {"threads", threads},
            {"vertices", st.vertices},
            {"triangles", st.triangles},
            {"quads", st.quads},
            {"stream",
             {{"max_memory_bytes", o.max_memory},
              {"brick_budget_bytes", p.max_bytes},
              {"brick_cells", brick_cells},
              {"bricks", st.bricks},
              {"surface_bricks", st.surface_bricks},
              {"bricks_in_flight", st.bricks_in_flight},
              {"brick_bytes_estimate", st.brick_bytes},
              {"peak_front_vertices", st.peak_front_vertices},
              {"samples_read", st.samples_read},
              {"bytes_read", source.bytes_read()},
              {"peak_rss_bytes", peak_rss}}},
            {"seconds",
             {{"range", range_seconds},
              {"mesh", mesh_seconds},
              {"write", write_seconds}}},
            {"extract_seconds", mesh_seconds},
            {"output", o.out}};
        examples::write_text(o.stats_json, stats.dump(2) + "\n");
    }
    return 0;
}

}  // namespace isoray::cli
