// `isoray mesh --max-memory 1G` on a generated 1024³ float32 volume (4 GiB
// on disk, four times the limit): the process's peak resident memory, read
// by wait4 from the kernel, stays within the limit and below the size of
// the mesh's own arrays; the mesh, read back
// from the file, is one closed 2-manifold sphere (χ = 2) whose vertices lie
// on the sampled field's surface. Prints the time, the peak and the sizes
// (docs/performance.md, "Out-of-core").

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/io/read_polygon_soup.h"
#include "tests/support/mesh_checks.h"
#include "tests/support/temp_dir.h"

namespace isoray {
namespace {

namespace fs = std::filesystem;

constexpr int kN = 1024;           // samples per axis
constexpr double kRadius = 250.0;  // voxels
const Eigen::Vector3d kCentre(511.3, 512.6, 510.8);  // off the lattice

// kRadius − distance to kCentre, sample by sample, written slab by slab.
void write_sphere(const fs::path& path) {
    std::ofstream out(path, std::ios::binary);
    std::vector<float> slab(std::size_t(kN) * kN);
    for (int k = 0; k < kN; ++k) {
        for (int j = 0; j < kN; ++j)
            for (int i = 0; i < kN; ++i)
                slab[std::size_t(j) * kN + std::size_t(i)] =
                    float(kRadius - (Eigen::Vector3d(i, j, k) - kCentre).norm());
        out.write(reinterpret_cast<const char*>(slab.data()),
                  std::streamsize(slab.size() * sizeof(float)));
    }
    ASSERT_TRUE(out.flush().good());
}

struct ChildRun {
    int status = -1;
    std::size_t peak_rss = 0;  // bytes, the child's ru_maxrss
    double seconds = 0;
};

ChildRun run_isoray(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    std::string program = ISORAY_CLI;
    argv.push_back(program.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    const auto t0 = std::chrono::steady_clock::now();
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::execv(program.c_str(), argv.data());
        ::_exit(127);
    }
    ChildRun r;
    int status = 0;
    rusage usage{};
    if (pid < 0 || ::wait4(pid, &status, 0, &usage) != pid) return r;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.peak_rss = std::size_t(usage.ru_maxrss) * 1024;  // KiB on Linux
    return r;
}

TEST(StreamCliLarge, AVolumeFourTimesTheLimitMeshesWithinItIntoOneClosedSphere) {
    test::TempDir dir;
    const fs::path raw = dir.path() / "sphere.raw";
    write_sphere(raw);
    ASSERT_EQ(fs::file_size(raw), std::uintmax_t(4) << 30);
    const fs::path ply = dir.path() / "sphere.ply";
    const fs::path json = dir.path() / "stats.json";
    const std::size_t limit = std::size_t(1) << 30;
    const ChildRun r = run_isoray({"mesh", "--in", raw.string(), "--dims", "1024", "1024", "1024",
                              "--dtype", "float32", "--iso", "0", "--max-memory", "1G", "--out",
                              ply.string(), "--stats-json", json.string()});
    ASSERT_EQ(r.status, 0);
    EXPECT_LE(r.peak_rss, limit);
    std::ifstream in(json);
    const auto stats = nlohmann::json::parse(
        std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()));
    EXPECT_LE(stats["stream"]["peak_rss_bytes"].get<std::size_t>(), limit);
    // Neither the volume nor the mesh was held whole: the peak is below the
    // mesh's own arrays (24 bytes a vertex, 12 a triangle).
    const std::size_t mesh_bytes = 24 * stats["vertices"].get<std::size_t>() +
                                   12 * stats["triangles"].get<std::size_t>();
    EXPECT_LT(r.peak_rss, mesh_bytes);
    EXPECT_GE(stats["stream"]["bytes_read"].get<std::size_t>(), std::size_t(4) << 30);
    std::printf("4 GiB float32 volume, --max-memory 1G: %.1f s, peak RSS %.0f MiB (wait4), "
                "%zu vertices, %zu triangles, %zu bricks (%zu with surface, %zu in flight), "
                "peak front %zu vertices, output %.1f MiB\n",
                r.seconds, double(r.peak_rss) / (1 << 20), stats["vertices"].get<std::size_t>(),
                stats["triangles"].get<std::size_t>(),
                stats["stream"]["bricks"].get<std::size_t>(),
                stats["stream"]["surface_bricks"].get<std::size_t>(),
                stats["stream"]["bricks_in_flight"].get<std::size_t>(),
                stats["stream"]["peak_front_vertices"].get<std::size_t>(),
                double(fs::file_size(ply)) / (1 << 20));
    fs::remove(raw);

    const IndexedMesh m = read_polygon_soup(ply).mesh;
    EXPECT_TRUE(test::is_closed(m));
    EXPECT_TRUE(test::is_two_manifold(m));
    EXPECT_EQ(test::connected_components(m), 1u);
    EXPECT_EQ(test::euler_characteristic(m), 2);
    EXPECT_EQ(test::referenced_vertex_count(m), m.points_world.size());
    // The trilinear interpolant of the sampled distance lies within a
    // hundredth of a voxel of the sphere at this radius.
    double worst = 0;
    for (const Eigen::Vector3d& p : m.points_world)
        worst = std::max(worst, std::abs((p - kCentre).norm() - kRadius));
    EXPECT_LT(worst, 0.01);
}

}  // namespace
}  // namespace isoray
