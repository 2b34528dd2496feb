// compare_methods: the method list, failure recording, the report files, and
// agreement between scoring a written mesh file (the `score` path) and the
// in-memory scoring `compare` does.

#include "engine/quality/compare_methods.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>

#include "engine/baselines/marching_cubes.h"
#include "engine/volume/generate_volume.h"
#include "engine/io/read_polygon_soup.h"
#include "engine/quality/score_quality.h"
#include "tests/support/written_mesh_checks.h"

// Fontconfig (loaded by PLplot's cairo device) keeps its font cache for the
// life of the process; LeakSanitizer reports it at exit. Nothing of isoray's
// is suppressed by this.
extern "C" const char* __lsan_default_suppressions() {
    return "leak:libfontconfig.so\n";
}

namespace isoray {
namespace {

namespace fs = std::filesystem;

// A fresh folder under the system temp dir, removed at the end of the test.
class TempDir {
public:
    TempDir() {
        const auto* info = testing::UnitTest::GetInstance()->current_test_info();
        path_ = fs::temp_directory_path() /
                ("isoray-" + std::string(info->name()) + "-" +
                 std::to_string(::getpid()));
        fs::remove_all(path_);
        fs::create_directories(path_);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    const fs::path& path() const { return path_; }

private:
    fs::path path_;
};

std::string read_text(const fs::path& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

// Metrics that survive a round trip through a mesh file whose coordinates
// may be stored in single precision: counts exactly, geometry to 1e-4.
void expect_same_quality(const QualityReport& a, const QualityReport& b) {
    const TopologyReport &ta = a.topology, &tb = b.topology;
    EXPECT_EQ(ta.vertices, tb.vertices);
    EXPECT_EQ(ta.faces, tb.faces);
    EXPECT_EQ(ta.triangles, tb.triangles);
    EXPECT_EQ(ta.quads, tb.quads);
    EXPECT_EQ(ta.edges, tb.edges);
    EXPECT_EQ(ta.boundary_edges, tb.boundary_edges);
    EXPECT_EQ(ta.boundary_loops, tb.boundary_loops);
    EXPECT_EQ(ta.non_manifold_edges, tb.non_manifold_edges);
    EXPECT_EQ(ta.non_manifold_vertices, tb.non_manifold_vertices);
    EXPECT_EQ(ta.components, tb.components);
    EXPECT_EQ(ta.euler_characteristic, tb.euler_characteristic);
    EXPECT_EQ(ta.genus, tb.genus);
    EXPECT_EQ(ta.duplicate_faces, tb.duplicate_faces);
    EXPECT_EQ(a.shape.triangles, b.shape.triangles);
    EXPECT_EQ(a.shape.valence_histogram, b.shape.valence_histogram);
    EXPECT_NEAR(a.shape.min_angle_deg.mean, b.shape.min_angle_deg.mean, 1e-4);
    EXPECT_NEAR(a.shape.mean_ratio.mean, b.shape.mean_ratio.mean, 1e-4);
    ASSERT_EQ(a.trilinear.has_value(), b.trilinear.has_value());
    if (a.trilinear) {
        EXPECT_NEAR(a.trilinear->two_sided.rms, b.trilinear->two_sided.rms, 1e-4);
        EXPECT_NEAR(a.trilinear->two_sided.max, b.trilinear->two_sided.max, 1e-4);
        EXPECT_NEAR(a.trilinear->normal_deviation_deg.mean,
                    b.trilinear->normal_deviation_deg.mean, 1e-3);
    }
    EXPECT_EQ(a.self_intersections.intersecting_face_pairs,
              b.self_intersections.intersecting_face_pairs);
}

TEST(CompareMethods, StandardListIsMcAndBothDualPlacements) {
    const std::vector<MethodSpec> m = standard_methods();
    ASSERT_EQ(m.size(), 3u);
    EXPECT_EQ(m[0].name, "mc");
    EXPECT_EQ(m[1].name, "dual-projected");
    EXPECT_EQ(m[2].name, "dual-diagonal");
}

TEST(CompareMethods, AdaptiveListHasOneMethodPerTolerance) {
    const std::vector<MethodSpec> m = adaptive_methods({0.1, 0.5});
    ASSERT_EQ(m.size(), 2u);
    EXPECT_EQ(m[0].name, "adaptive-0.1");
    EXPECT_EQ(m[1].name, "adaptive-0.5");
    EXPECT_EQ(m[1].family, "adaptive");
    EXPECT_EQ(m[1].tolerance, 0.5);
    const GeneratedVolume g = generate_volume("gen:sphere:32");
    const IndexedMesh coarse = m[1].extract(g.volume.view(), 0.0,
                                            ExecutionPolicy::Parallel);
    const IndexedMesh fine = standard_methods()[1].extract(
        g.volume.view(), 0.0, ExecutionPolicy::Parallel);
    EXPECT_LT(coarse.triangles.size(), fine.triangles.size());
    EXPECT_THROW(adaptive_methods({-1.0}), InvalidInput);
}

TEST(CompareMethods, FailedMethodIsRecordedAndOthersRun) {
    const GeneratedVolume g = generate_volume("gen:sphere:16");
    std::vector<MethodSpec> methods = {standard_methods()[0]};
    methods.push_back({"broken", "test", std::nullopt,
                       [](const VolumeView&, double, ExecutionPolicy) -> IndexedMesh {
                           throw std::runtime_error("no mesh today");
                       }});
    methods.push_back(standard_methods()[0]);
    methods.back().name = "mc-again";
    std::vector<std::string> steps;
    const ComparisonReport r = compare_methods(
        g.volume.view(), methods,
        {.isovalue = 0.0,
         .tolerances = {0.25},
         .progress = [&](const std::string& s) { steps.push_back(s); }});
    ASSERT_EQ(r.methods.size(), 3u);
    EXPECT_TRUE(r.methods[0].ok);
    EXPECT_FALSE(r.methods[1].ok);
    EXPECT_EQ(r.methods[1].error, "no mesh today");
    EXPECT_TRUE(r.methods[2].ok);
    EXPECT_FALSE(steps.empty());
    ASSERT_EQ(r.notes.size(), 1u);
    EXPECT_NE(r.notes[0].find("broken: extraction failed"), std::string::npos);
    const std::string md = comparison_report_markdown(r);
    EXPECT_NE(md.find("failed: no mesh today"), std::string::npos);
}

TEST(CompareMethods, ReportFilesAgreeWithScoringTheWrittenMeshes) {
    const std::string spec = "gen:torus:24";
    const GeneratedVolume g = generate_volume(spec);
    std::vector<MethodSpec> methods = standard_methods();
    for (MethodSpec& m : adaptive_methods({0.1, 0.5})) methods.push_back(std::move(m));
    ComparisonReport r = compare_methods(
        g.volume.view(), methods,
        {.isovalue = 0.0, .tolerances = {0.1, 0.5}, .field = analytic_field_for(spec)});
    r.source = spec;
    const TempDir dir;
    const std::vector<fs::path> written = write_comparison_report(r, dir.path());
    for (const char* name : {"report.json", "report.md", "min_angle_histogram.png",
                             "valence_histogram.png", "error_vs_triangles.png"}) {
        EXPECT_TRUE(fs::is_regular_file(dir.path() / name)) << name;
        EXPECT_GT(fs::file_size(dir.path() / name), 0u) << name;
    }

    const nlohmann::json j = nlohmann::json::parse(read_text(dir.path() / "report.json"));
    EXPECT_EQ(j["input"], spec);
    EXPECT_EQ(j["adaptive"]["tolerances"].size(), 2u);
    ASSERT_EQ(j["methods"].size(), r.methods.size());

    const std::string md = read_text(dir.path() / "report.md");
    EXPECT_NE(md.find("| method | triangles |"), std::string::npos);
    EXPECT_NE(md.find("| adaptive-0.5 |"), std::string::npos) << md;
    ASSERT_EQ(r.methods.size(), 5u);
    EXPECT_TRUE(r.methods[4].ok);
    EXPECT_EQ(j["methods"][4]["family"], "adaptive");
    EXPECT_LT(r.methods[4].quality.topology.faces, r.methods[1].quality.topology.faces);

    for (std::size_t i = 0; i < r.methods.size(); ++i) {
        const MethodOutcome& m = r.methods[i];
        SCOPED_TRACE(m.name);
        if (!m.ok) continue;  // recorded in the report; nothing written
        EXPECT_EQ(j["methods"][i]["quality"]["topology"]["faces"].get<std::size_t>(),
                  m.quality.topology.faces);
        const PolygonSoupResult file = read_polygon_soup(dir.path() / (m.name + ".ply"));
        EXPECT_EQ(test::degenerate_faces_as_read(dir.path() / (m.name + ".ply")), 0u);
        const QualityReport q = score_quality(
            file.mesh, {.volume = g.volume.view(),
                        .isovalue = 0.0,
                        .field = analytic_field_for(spec)});
        expect_same_quality(m.quality, q);
    }
    // Marching Cubes must always have run.
    ASSERT_TRUE(r.methods[0].ok);
    EXPECT_EQ(r.methods[0].quality.topology.genus, 1);
}

TEST(CompareMethods, PolygonSoupReaderKeepsNonManifoldEdges) {
    const TempDir dir;
    const fs::path off = dir.path() / "book.off";
    // Three triangles on the edge 0–1: one edge used three times.
    std::ofstream(off) << "OFF\n5 3 0\n0 0 0\n0 0 1\n1 0 0\n-1 0 0\n0 1 0\n"
                          "3 0 1 2\n3 1 0 3\n3 0 1 4\n";
    const PolygonSoupResult r = read_polygon_soup(off);
    EXPECT_EQ(r.mesh.points_world.size(), 5u);
    ASSERT_EQ(r.mesh.triangles.size(), 3u);
    EXPECT_EQ(score_quality(r.mesh).topology.non_manifold_edges, 1u);
    EXPECT_THROW(read_polygon_soup(dir.path() / "missing.ply"), IoError);
    EXPECT_THROW(read_polygon_soup(dir.path() / "mesh.xyz"), UsageError);
}

}  // namespace
}  // namespace isoray
