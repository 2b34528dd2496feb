#include "engine/io/file_source.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

namespace isoray {
namespace {

namespace fs = std::filesystem;

//! The most bytes value_range reads at a time: its buffer, whatever the
//! volume's size.
constexpr std::size_t kScanBytes = std::size_t(8) << 20;

std::string errno_text() {
    return std::error_code(errno, std::generic_category()).message();
}

//! "cannot <verb> '<path>': <why>".
IoError io_error(std::string_view verb, const fs::path& p, std::string_view why) {
    std::ostringstream s;
    s << "cannot " << verb << " '" << p.string() << "': " << why;
    return IoError(s.str());
}

//! Closes its descriptor unless released: the constructor's checks may
//! throw after the file is open.
class OpenFile {
public:
    explicit OpenFile(int fd) : fd_(fd) {}
    ~OpenFile() {
        if (fd_ >= 0) ::close(fd_);
    }
    OpenFile(const OpenFile&) = delete;
    OpenFile& operator=(const OpenFile&) = delete;
    int fd() const { return fd_; }
    int release() { return std::exchange(fd_, -1); }

private:
    int fd_;
};

//! Opens the file of `layout` and checks that it is a regular file holding
//! the samples; returns its descriptor.
int open_samples(const VolumeFileLayout& layout) {
    const std::uint64_t need =
        checked_sample_count(layout.geometry) * dtype_size(layout.dtype);
    // O_NONBLOCK: a FIFO put where the file was must not block the open
    // (it is refused below); it changes nothing for a regular file.
    OpenFile file(::open(layout.data.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK));
    if (file.fd() < 0) throw io_error("open", layout.data, errno_text());
    struct stat st {};
    if (::fstat(file.fd(), &st) != 0)
        throw io_error("read", layout.data, errno_text());
    if (!S_ISREG(st.st_mode))
        throw io_error("read", layout.data, "not a regular file");
    const std::uint64_t size = std::uint64_t(st.st_size);
    if (layout.offset > size || size - layout.offset < need) {
        std::ostringstream s;
        s << "volume file '" << layout.data.string() << "' holds " << size
          << " bytes, but its samples need " << need << " from byte "
          << layout.offset << " on (truncated)";
        throw InvalidInput(s.str());
    }
    return file.release();
}

}  // namespace

FileSource::FileSource(VolumeFileLayout layout)
    : layout_(std::move(layout)), fd_(open_samples(layout_)) {}

FileSource::~FileSource() { ::close(fd_); }

void FileSource::pread_exactly(std::span<std::byte> to, std::uint64_t offset) const {
    std::size_t done = 0;
    while (done < to.size()) {
        const ::ssize_t got = ::pread(fd_, to.data() + done, to.size() - done,
                                      ::off_t(offset + done));
        if (got < 0 && errno == EINTR) continue;
        if (got < 0) throw io_error("read", layout_.data, errno_text());
        if (got == 0) {
            std::ostringstream s;
            s << "the file ends at byte " << offset + done << ", before the "
              << "samples do (it shrank since it was opened)";
            throw io_error("read", layout_.data, s.str());
        }
        done += std::size_t(got);
        bytes_read_.fetch_add(std::uint64_t(got), std::memory_order_relaxed);
    }
}

void FileSource::read(const SampleBox& box, std::span<std::byte> out) const {
    detail::check_read(box, layout_.geometry, out.size(), layout_.dtype);
    if (box.count() == 0) return;
    const Eigen::Vector3i& n = layout_.geometry.dims;
    const std::size_t size = dtype_size(layout_.dtype);
    // Runs of samples contiguous in the file: rows of a box spanning whole
    // rows follow each other, and so do z-slices spanning whole slices.
    const bool whole_rows = box.dims.x() == n.x();
    const bool whole_slices = whole_rows && box.dims.y() == n.y();
    const int runs_per_slice = whole_rows ? 1 : box.dims.y();
    const int slices = whole_slices ? 1 : box.dims.z();
    const std::size_t run_bytes =
        box.count() / (std::size_t(runs_per_slice) * std::size_t(slices)) * size;
    std::byte* to = out.data();
    for (int k = 0; k < slices; ++k)
        for (int j = 0; j < runs_per_slice; ++j) {
            const std::uint64_t first =
                (std::uint64_t(box.lo.z() + k) * std::uint64_t(n.y()) +
                 std::uint64_t(box.lo.y() + j)) * std::uint64_t(n.x()) +
                std::uint64_t(box.lo.x());
            pread_exactly({to, run_bytes}, layout_.offset + first * size);
            to += run_bytes;
        }
    detail::to_native_order(out, layout_.dtype, layout_.big_endian);
}

ValueRange FileSource::value_range() const {
    // The scan's error is kept rather than let out of call_once, so that
    // every call sees the first one's outcome without scanning again.
    std::call_once(range_once_, [&] {
        try {
            range_ = scan_samples();
        } catch (...) {
            range_error_ = std::current_exception();
        }
    });
    if (range_error_) std::rethrow_exception(range_error_);
    return range_;
}

ValueRange FileSource::scan_samples() const {
    return dispatch_dtype(layout_.dtype, [&](auto tag) {
        using T = decltype(tag);
        const std::uint64_t n = checked_sample_count(layout_.geometry);
        std::vector<T> buffer(std::size_t(std::min<std::uint64_t>(n, kScanBytes / sizeof(T))));
        ValueRange r{std::numeric_limits<double>::infinity(),
                     -std::numeric_limits<double>::infinity()};
        for (std::uint64_t first = 0; first < n; first += buffer.size()) {
            const std::span<T> part(
                buffer.data(), std::size_t(std::min<std::uint64_t>(buffer.size(), n - first)));
            const std::span<std::byte> bytes = std::as_writable_bytes(part);
            pread_exactly(bytes, layout_.offset + first * sizeof(T));
            detail::to_native_order(bytes, layout_.dtype, layout_.big_endian);
            if constexpr (std::is_floating_point_v<T>) {
                const auto bad = std::find_if(part.begin(), part.end(),
                                              [](T x) { return !std::isfinite(x); });
                if (bad != part.end()) {
                    const std::uint64_t at = first + std::uint64_t(bad - part.begin());
                    const std::uint64_t nx = std::uint64_t(layout_.geometry.dims.x());
                    const std::uint64_t ny = std::uint64_t(layout_.geometry.dims.y());
                    std::ostringstream m;
                    m << "volume file '" << layout_.data.string() << "': sample ("
                      << at % nx << ", " << (at / nx) % ny << ", " << at / (nx * ny)
                      << ") is " << (std::isnan(*bad) ? "NaN" : "infinite")
                      << "; volumes must hold finite values";
                    throw InvalidInput(m.str());
                }
            }
            const auto [lo, hi] = std::minmax_element(part.begin(), part.end());
            r.min = std::min(r.min, double(*lo));
            r.max = std::max(r.max, double(*hi));
        }
        return r;
    });
}

}  // namespace isoray
