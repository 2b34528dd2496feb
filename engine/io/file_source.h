#pragma once
//! \file
//! \brief A SampleSource over a raw or NRRD file on disk: each read() takes
//! the samples of one box from the file, so a volume larger than memory can
//! be meshed region by region (engine/region/) while only the boxes being
//! meshed are held. The file's layout comes from `describe_volume_file`
//! (engine/io/read_volume.h), which validates it as `read_volume` would.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <mutex>
#include <span>

#include "engine/io/read_volume.h"
#include "engine/volume/sample_source.h"

namespace isoray {

//! \brief The samples of a volume file, read box by box with POSIX pread
//! (one call per run of samples contiguous in the file: an x-run of a box
//! row, the rows of a z-slice when the box spans whole rows, or the whole
//! box when it spans whole slices) and put into native byte order. Holds no
//! samples beyond the box asked for, so its memory does not grow with the
//! volume. read(), value_range() and bytes_read() may be called from
//! several threads at once (pread does not move a shared file position).
class FileSource final : public SampleSource {
public:
    //! Opens `layout.data` and checks that it still holds the samples.
    //! \throw InvalidInput for bad geometry (`checked_sample_count`) or a
    //!        file shorter than `layout.offset` plus the samples' bytes
    //!        ("truncated"; bytes after the samples are allowed).
    //! \throw IoError if the file cannot be opened or is not a regular file.
    explicit FileSource(VolumeFileLayout layout);
    ~FileSource() override;  // closes the file
    FileSource(const FileSource&) = delete;
    FileSource& operator=(const FileSource&) = delete;

    const VolumeGeometry& geometry() const override { return layout_.geometry; }
    DType dtype() const override { return layout_.dtype; }
    const VolumeFileLayout& layout() const { return layout_; }
    //! \throw InvalidInput as `detail::check_read` (box outside the grid,
    //!        `out` of the wrong size).
    //! \throw IoError if pread fails or the file ends before the box's
    //!        samples do (it shrank since it was opened).
    void read(const SampleBox& box, std::span<std::byte> out) const override;
    //! Found on the first call by one pass over the whole file, in runs of
    //! a fixed size (kScanBytes), so memory stays bounded whatever the
    //! volume's size; that
    //! call's outcome, the range or the error, is every later call's.
    //! \throw InvalidInput naming the first (i, j, k) holding NaN or ±Inf,
    //!        and the file (as `read_volume`'s finiteness check).
    //! \throw IoError as read().
    ValueRange value_range() const override;
    //! Bytes pread from the file so far, by read() and value_range().
    std::uint64_t bytes_read() const {
        return bytes_read_.load(std::memory_order_relaxed);
    }

private:
    //! Fills `to` from the file's bytes at `offset`.
    void pread_exactly(std::span<std::byte> to, std::uint64_t offset) const;
    ValueRange scan_samples() const;

    VolumeFileLayout layout_;
    int fd_ = -1;
    mutable std::atomic<std::uint64_t> bytes_read_{0};
    mutable std::once_flag range_once_;
    mutable ValueRange range_{};
    mutable std::exception_ptr range_error_;
};

}  // namespace isoray
