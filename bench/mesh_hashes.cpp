// Refactoring guard: one FNV-1a hash per mesh over a fixed suite of inputs
// and every option combination of isoray::extract, serial and parallel.
// A change that should not alter output (a move, a split, a rename) must
// leave every line the same:
//
//   isoray_mesh_hashes > before.txt   # at the old commit
//   isoray_mesh_hashes > after.txt    # at the new one
//   diff before.txt after.txt
//
// The hashes cover the vertex coordinates' bits and the face indices in
// order, so a reordering counts as a change. They hold for one compiler and
// machine; across toolchains only the diff at one toolchain means anything.
// Not run by CI (scripts/mesh-hashes.sh runs it and the CLI's suite).

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/extract.h"
#include "engine/io/read_volume.h"

namespace {

using namespace isoray;

struct Fnv {
    std::uint64_t h = 14695981039346656037ull;
    void add(const void* p, std::size_t n) {
        const auto* b = static_cast<const unsigned char*>(p);
        for (std::size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
    }
};

std::uint64_t hash_mesh(const IndexedMesh& m) {
    Fnv f;
    for (const auto& p : m.points_world) f.add(p.data(), 3 * sizeof(double));
    for (const auto& t : m.triangles) f.add(t.data(), sizeof t);
    for (const auto& q : m.quads) f.add(q.data(), sizeof q);
    return f.h;
}

const char* name(Method m) {
    return m == Method::Dual ? "dual" : m == Method::Adaptive ? "adaptive" : "mc";
}

}  // namespace

int main(int argc, char** argv) {
    const std::string data = argc > 1 ? argv[1] : ISORAY_SHARED_DATA_DIR;
    std::vector<std::string> specs = {
        "gen:sphere:33",          "gen:gyroid:48",
        "gen:marschner-lobb:41",  "gen:random:20:seed=7",
        "gen:random:16:seed=9:levels=4",
        "gen:random:18:seed=11:levels=3:border=1"};
    for (const char* f : {"nut.nhdr", "brainsmall.nhdr"})
        if (std::filesystem::exists(data + "/" + f)) specs.push_back(data + "/" + f);

    struct Config {
        ExtractParams p;
        std::string label;
    };
    std::vector<Config> configs;
    for (Method m : {Method::Dual, Method::Adaptive, Method::MarchingCubes})
        for (double tol : {0.5, 2.0})
            for (PlacementMode pl : {PlacementMode::Projected, PlacementMode::Diagonal})
                for (FaceKind fk : {FaceKind::Triangles, FaceKind::Quads})
                    for (bool close : {false, true})
                        for (bool emb : {true, false}) {
                            if (m != Method::Adaptive && tol != 0.5) continue;
                            if (m == Method::MarchingCubes &&
                                (pl != PlacementMode::Projected ||
                                 fk != FaceKind::Triangles || close || !emb))
                                continue;
                            ExtractParams p{.method = m,
                                            .tolerance = tol,
                                            .placement = pl,
                                            .faces = fk,
                                            .close_boundary = close,
                                            .embedded = emb};
                            char label[128];
                            std::snprintf(label, sizeof label,
                                          "%s tol=%.1f %s %s %s %s", name(m), tol,
                                          pl == PlacementMode::Projected ? "proj" : "diag",
                                          fk == FaceKind::Triangles ? "tri" : "quad",
                                          close ? "closed" : "open",
                                          emb ? "embedded" : "plain");
                            configs.push_back({p, label});
                        }

    try {
        Fnv all;
        for (const std::string& spec : specs) {
            const LoadedVolume lv = read_volume(spec, {});
            const double iso = lv.suggested_isovalue.value_or(0.5);
            const std::string shown = std::filesystem::path(spec).filename().string();
            for (Config c : configs) {
                c.p.isovalue = iso;
                for (int run = 0; run < 2; ++run) {
                    c.p.policy = run == 0 ? ExecutionPolicy::Sequential
                                          : ExecutionPolicy::Parallel;
                    c.p.threads = run == 0 ? 1 : 2;
                    const ExtractResult r = extract(lv.volume.view(), c.p);
                    const std::uint64_t h = hash_mesh(r.mesh);
                    all.add(&h, sizeof h);
                    std::printf("%s | %s | %s | %zu v %zu t %zu q | %016llx\n",
                                shown.c_str(), c.label.c_str(),
                                run == 0 ? "serial" : "parallel",
                                r.mesh.points_world.size(), r.mesh.triangles.size(),
                                r.mesh.quads.size(), (unsigned long long)h);
                }
            }
        }
        std::printf("all | %016llx\n", (unsigned long long)all.h);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "isoray_mesh_hashes: %s\n", e.what());
        return 1;
    }
    return 0;
}
