#pragma once
//! \file
//! \brief A mesh file written as the mesh is made (stream_mesh.h), so that
//! neither the mesh nor the volume has to fit in memory: vertices,
//! triangles and quads go to temporary files beside the output as they
//! come, and commit() writes the file (header, then the three bodies, read
//! back in order) through the same CGAL PLY writer as write_mesh, to a
//! temporary file renamed over the output. Until then no file is at the
//! output's path; a writer destroyed without commit() removes its files.
//!
//! Memory: the write buffers and read-back buffers, a few MiB, whatever the
//! mesh's size. Disk: the bodies twice (temporaries and output) at the peak.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <span>

#include "engine/io/write_mesh.h"
#include "engine/region/stream_mesh.h"

namespace isoray {

class StreamedMeshWriter final : public MeshSink {
public:
    //! \throw UsageError unless `path` ends in .ply (the streamed format);
    //! IoError if its folder is missing or the temporaries cannot be made.
    StreamedMeshWriter(std::filesystem::path path, const WriteMeshParams& params = {});
    ~StreamedMeshWriter() override;
    StreamedMeshWriter(const StreamedMeshWriter&) = delete;
    StreamedMeshWriter& operator=(const StreamedMeshWriter&) = delete;

    //! \throw IoError if a temporary file cannot be written (a full disk).
    //! The keys are not written.
    void add_vertices(std::span<const Eigen::Vector3d> points_world,
                      std::span<const std::uint64_t> keys) override;
    void add_faces(std::span<const std::array<std::uint32_t, 3>> triangles,
                   std::span<const std::array<std::uint32_t, 4>> quads) override;

    //! Writes the output file and removes the temporaries; faces are
    //! written triangles first, then quads, as write_mesh does.
    //! \throw IoError if writing fails (no file is left at the path then).
    void commit();

    std::size_t vertices() const { return counts_[0]; }
    std::size_t triangles() const { return counts_[1]; }
    std::size_t quads() const { return counts_[2]; }

private:
    void append(int body, const void* data, std::size_t bytes);
    void remove_temporaries();

    std::filesystem::path path_;
    WriteMeshParams params_;
    // Vertices (3 float64), triangles (3 uint32), quads (4 uint32).
    std::array<std::filesystem::path, 3> body_path_{};
    std::array<std::FILE*, 3> body_{};
    std::array<std::size_t, 3> counts_{};
};

}  // namespace isoray
