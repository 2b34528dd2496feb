#pragma once
// Volume input flags shared by the isoray subcommands: --in plus the raw
// layout flags, turned into an isoray::ReadParams.

#include <CLI/CLI.hpp>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "engine/exceptions.h"
#include "engine/io/file_source.h"
#include "engine/io/read_volume.h"
#include "engine/volume/volume.h"

namespace isoray::cli {

struct InputOptions {
    std::string spec;
    std::vector<int> dims;
    std::string dtype;
    std::vector<double> spacing;
    std::vector<double> origin;
    bool big_endian = false;

    void add_to(CLI::App* app, bool required) {
        auto* in = app->add_option("--in", spec,
                                   "volume: FILE.nhdr|FILE.nrrd|FILE.raw or "
                                   "gen:NAME[:N][:key=value...]");
        if (required) in->required();
        app->add_option("--dims", dims, "raw input: samples NX NY NZ")
            ->expected(3);
        app->add_option("--dtype", dtype,
                        "raw input: uint8 int8 uint16 int16 uint32 int32 "
                        "float32 float64");
        app->add_option("--spacing", spacing, "sample spacing SX SY SZ (world)")
            ->expected(3);
        app->add_option("--origin", origin, "world position OX OY OZ of sample 0")
            ->expected(3);
        app->add_flag("--big-endian", big_endian, "raw input is big endian");
    }

    LoadedVolume load() const { return read_volume(spec, read_params()); }

    //! Where the file's samples are, for reading it by regions.
    VolumeFileLayout describe() const { return describe_volume_file(spec, read_params()); }

    ReadParams read_params() const {
        ReadParams p;
        if (!dims.empty()) p.dims = Eigen::Vector3i(dims[0], dims[1], dims[2]);
        if (!dtype.empty()) p.dtype = parse_dtype(dtype);
        if (!spacing.empty())
            p.spacing_world = Eigen::Vector3d(spacing[0], spacing[1], spacing[2]);
        if (!origin.empty())
            p.origin_world = Eigen::Vector3d(origin[0], origin[1], origin[2]);
        p.big_endian = big_endian;
        return p;
    }
};

//! The isovalue a command meshes or scores at: --iso, else the input's
//! suggested one. Positive means value ≥ iso, so the surface is empty
//! unless min < iso ≤ max; that is reported as bad data (exit 1), not
//! written as an empty file.
//! \throw UsageError without either, or for a non-finite --iso.
//! \throw InvalidInput for an isovalue outside (min, max].
inline double choose_isovalue(const std::optional<double>& iso_option,
                              const std::optional<double>& suggested, const ValueRange& range) {
    double iso = 0.0;
    if (iso_option) iso = *iso_option;
    else if (suggested) iso = *suggested;
    else throw UsageError("--iso is required for this input (it suggests none)");
    if (!std::isfinite(iso)) throw UsageError("--iso must be finite");
    if (!(range.min < iso && iso <= range.max)) {
        std::ostringstream s;
        s << "isovalue " << iso << " is outside the data range (" << range.min
          << ", " << range.max << "]: the surface would be empty";
        throw InvalidInput(s.str());
    }
    return iso;
}

}  // namespace isoray::cli
