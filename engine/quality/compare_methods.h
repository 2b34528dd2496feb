#pragma once
//! \file
//! \brief Runs several extraction methods on one volume, scores each mesh
//! with `score_quality`, and writes the comparison report (report.json,
//! report.md, PNG plots and the meshes).
//!
//! A method is one `MethodSpec` entry: a name and an extraction function.
//! `standard_methods()` lists Marching Cubes and the uniform dual mesher with
//! both placements; `adaptive_methods(tolerances)` one adaptive octree mesh
//! (adaptive_contour, projected placement) per tolerance.

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/mesh/indexed_mesh.h"
#include "engine/quality/score_quality.h"
#include "engine/volume/volume.h"
#include "octree/parallel.h"

namespace isoray {

struct MethodSpec {
    std::string name;    //!< unique, file-name safe: "mc", "dual-projected"
    std::string family;  //!< "mc", "dual" or "adaptive"
    std::optional<double> tolerance{};  //!< voxels; adaptive methods only
    //! Extracts the isosurface `iso` (field units) of the volume.
    std::function<IndexedMesh(const VolumeView&, double iso,
                              ExecutionPolicy policy)>
        extract{};
};

//! Marching Cubes, uniform dual contouring with projected placement, and
//! with diagonal placement (triangles, open at the volume's box).
std::vector<MethodSpec> standard_methods();

//! One method "adaptive-<tol>" per tolerance (voxels), in the given order.
//! \throw InvalidInput for a negative or non-finite tolerance.
std::vector<MethodSpec> adaptive_methods(const std::vector<double>& tolerances);

struct CompareParams {
    double isovalue = 0.0;  //!< field units
    //! Adaptive tolerances (voxels) of the methods, for the report.
    std::vector<double> tolerances{};
    std::optional<AnalyticField> field{};  //!< analytic reference, if any
    bool check_self_intersections = true;
    ExecutionPolicy policy = ExecutionPolicy::Parallel;
    //! Called with a one-line message before each step (may be empty).
    std::function<void(const std::string&)> progress{};
};

struct MethodOutcome {
    std::string name;
    std::string family;
    std::optional<double> tolerance{};
    //! False if the extraction threw; `error` holds its message and the
    //! mesh and quality are empty.
    bool ok = false;
    std::string error{};
    double extract_seconds = 0.0;
    double score_seconds = 0.0;
    IndexedMesh mesh{};
    QualityReport quality{};
};

struct ComparisonReport {
    std::string source{};  //!< input spec, for the report
    VolumeGeometry geometry{};
    double isovalue = 0.0;
    std::vector<double> requested_tolerances{};
    std::vector<std::string> notes{};
    std::vector<MethodOutcome> methods{};
};

//! \brief Runs every method of `methods` in order and scores its mesh
//! against the volume's trilinear surface (and `params.field`).
//!
//! An extraction that throws is recorded as a failed outcome (with the
//! message) and the other methods still run; scoring errors propagate.
//! \throw InvalidInput for a non-finite isovalue or a volume with fewer
//!        than 2 samples along an axis.
ComparisonReport compare_methods(const VolumeView& volume,
                                 const std::vector<MethodSpec>& methods,
                                 const CompareParams& params = {});

//! Every metric of `report` as JSON text (the schema of `score --json`).
std::string quality_report_json(const QualityReport& report);

//! report.json: input, isovalue, adaptive status, and per method its
//! timings and every metric.
std::string comparison_report_json(const ComparisonReport& report);

//! report.md: one table row per method (see the file for the columns),
//! distances against the analytic field when there is one, else against the
//! trilinear surface, then the notes.
std::string comparison_report_markdown(const ComparisonReport& report);

//! \brief Writes report.json, report.md, min_angle_histogram.png,
//! valence_histogram.png, error_vs_triangles.png and one `<name>.ply` per
//! successful method into `dir` (created if missing), every file atomically.
//! \return the paths written.
//! \throw IoError if the folder cannot be created or a file not written.
std::vector<std::filesystem::path> write_comparison_report(
    const ComparisonReport& report, const std::filesystem::path& dir);

}  // namespace isoray
