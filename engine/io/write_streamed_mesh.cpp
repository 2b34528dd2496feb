#include "engine/io/write_streamed_mesh.h"

#include <CGAL/Simple_cartesian.h>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

#include "engine/exceptions.h"
#include "engine/io/atomic_file.h"
#include "engine/io/detail/write_soup.h"

namespace isoray {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kBufferBytes = std::size_t(1)
                                     << 20;  // per body, each way
constexpr std::array<std::size_t, 3> kRecordBytes = {
    3 * sizeof(double), 3 * sizeof(std::uint32_t), 4 * sizeof(std::uint32_t)};
constexpr std::array<const char*, 3> kBodyName = {"vertices", "triangles",
                                                  "quads"};

std::string quoted(const fs::path& p) { return "'" + p.string() + "'"; }

// Fixed-size records of a file, read in order through a buffer; a record
// asked for out of order is read from its offset.
class BodyReader {
public:
    BodyReader(const fs::path& path, std::size_t record, std::size_t count)
        : path_(path), record_(record), count_(count) {
        fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd_ < 0)
            throw IoError("cannot read back " + quoted(path) + ": " +
                          std::strerror(errno));
        buffer_.resize(std::max<std::size_t>(1, kBufferBytes / record) *
                       record);
    }
    ~BodyReader() { ::close(fd_); }
    BodyReader(const BodyReader&) = delete;
    BodyReader& operator=(const BodyReader&) = delete;

    const std::byte* record(std::size_t i) {
        if (i < first_ || i >= first_ + held_) fill(i);
        return buffer_.data() + (i - first_) * record_;
    }

private:
    void fill(std::size_t i) {
        const std::size_t n = std::min(buffer_.size() / record_, count_ - i);
        std::size_t done = 0;
        const std::size_t bytes = n * record_;
        while (done < bytes) {
            const ssize_t got =
                ::pread(fd_, buffer_.data() + done, bytes - done,
                        off_t(i * record_ + done));
            if (got <= 0)
                throw IoError("cannot read back " + quoted(path_) + ": " +
                              (got < 0 ? std::strerror(errno)
                                       : "file shorter than written"));
            done += std::size_t(got);
        }
        first_ = i;
        held_ = n;
    }

    fs::path path_;
    std::size_t record_;
    std::size_t count_;
    int fd_ = -1;
    std::vector<std::byte> buffer_;
    std::size_t first_ = 0, held_ = 0;
};

// A random-access view of `count` values decoded by `get(i)`, as CGAL's
// soup writers read their ranges (size(), begin() + i, the element, which
// stays valid until the next is asked for; OBJ's and OFF's writers, which
// are instantiated alongside, use operator[]).
template <class Value, class Get>
class RecordRange {
public:
    using value_type = Value;
    RecordRange(std::size_t count, Get get)
        : count_(count), get_(std::move(get)) {}

    class const_iterator {
    public:
        using iterator_category = std::random_access_iterator_tag;
        using value_type = Value;
        using difference_type = std::ptrdiff_t;
        using pointer = const Value*;
        using reference = const Value&;
        const_iterator() = default;
        const_iterator(const RecordRange* r, std::size_t i) : r_(r), i_(i) {}
        reference operator*() const { return r_->at(i_); }
        pointer operator->() const { return &r_->at(i_); }
        const_iterator& operator++() {
            ++i_;
            return *this;
        }
        const_iterator operator++(int) {
            const_iterator old = *this;
            ++i_;
            return old;
        }
        const_iterator operator+(difference_type d) const {
            return {r_, std::size_t(difference_type(i_) + d)};
        }
        difference_type operator-(const const_iterator& o) const {
            return difference_type(i_) - difference_type(o.i_);
        }
        bool operator==(const const_iterator& o) const { return i_ == o.i_; }
        bool operator!=(const const_iterator& o) const { return i_ != o.i_; }

    private:
        const RecordRange* r_ = nullptr;
        std::size_t i_ = 0;
    };
    using iterator = const_iterator;

    std::size_t size() const { return count_; }
    const_iterator begin() const { return {this, 0}; }
    const_iterator end() const { return {this, count_}; }
    const Value& at(std::size_t i) const {
        current_ = get_(i);
        return current_;
    }
    const Value& operator[](std::size_t i) const { return at(i); }

private:
    std::size_t count_;
    Get get_;
    mutable Value current_{};
};

template <class Value, class Get>
RecordRange<Value, Get> record_range(std::size_t count, Get get) {
    return RecordRange<Value, Get>(count, std::move(get));
}

template <class T, std::size_t N>
std::array<T, N> load(const std::byte* p) {
    std::array<T, N> out;
    std::memcpy(out.data(), p, sizeof(out));
    return out;
}

}  // namespace

StreamedMeshWriter::StreamedMeshWriter(fs::path path,
                                       const WriteMeshParams& params)
    : path_(std::move(path)), params_(params) {
    if (mesh_format_for(path_) != MeshFormat::Ply)
        throw UsageError("a streamed mesh is written as PLY; '" +
                         path_.string() + "' is not a .ply file");
    const fs::path folder =
        path_.parent_path().empty() ? fs::path(".") : path_.parent_path();
    std::error_code ec;
    if (!fs::is_directory(folder, ec))
        throw IoError("cannot write " + quoted(path_) + ": folder " +
                      quoted(folder) + " does not exist");
    for (int b = 0; b < 3; ++b) {
        fs::path p = temporary_beside(path_);
        p += std::string(".") + kBodyName[b];
        const int fd =
            ::open(p.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
        std::FILE* f = fd < 0 ? nullptr : ::fdopen(fd, "wb");
        if (!f) {
            const std::string why = std::strerror(errno);
            if (fd >= 0) ::close(fd);
            remove_temporaries();
            throw IoError("cannot write " + quoted(p) + ": " + why);
        }
        body_path_[b] = std::move(p);
        body_[b] = f;
        std::setvbuf(f, nullptr, _IOFBF, kBufferBytes);
    }
}

StreamedMeshWriter::~StreamedMeshWriter() { remove_temporaries(); }

void StreamedMeshWriter::remove_temporaries() {
    for (int b = 0; b < 3; ++b) {
        if (body_[b]) std::fclose(body_[b]);
        body_[b] = nullptr;
        std::error_code ec;
        if (!body_path_[b].empty()) fs::remove(body_path_[b], ec);
        body_path_[b].clear();
    }
}

void StreamedMeshWriter::append(int body, const void* data, std::size_t bytes) {
    if (!body_[body])
        throw std::logic_error("StreamedMeshWriter: written after commit()");
    if (bytes != 0 && std::fwrite(data, 1, bytes, body_[body]) != bytes)
        throw IoError("cannot write " + quoted(body_path_[body]) + ": " +
                      std::strerror(errno));
}

void StreamedMeshWriter::add_vertices(
    std::span<const Eigen::Vector3d> points_world,
    std::span<const std::uint64_t>) {
    // Eigen::Vector3d is three packed doubles (no padding for fixed size 3).
    static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double));
    append(0, points_world.data(), points_world.size_bytes());
    counts_[0] += points_world.size();
}

void StreamedMeshWriter::add_faces(
    std::span<const std::array<std::uint32_t, 3>> triangles,
    std::span<const std::array<std::uint32_t, 4>> quads) {
    append(1, triangles.data(), triangles.size_bytes());
    append(2, quads.data(), quads.size_bytes());
    counts_[1] += triangles.size();
    counts_[2] += quads.size();
}

void StreamedMeshWriter::commit() {
    for (int b = 0; b < 3; ++b) {
        if (!body_[b])
            throw std::logic_error("StreamedMeshWriter: commit() twice");
        const bool ok = std::fflush(body_[b]) == 0 && !std::ferror(body_[b]);
        const std::string why = std::strerror(errno);
        std::fclose(body_[b]);
        body_[b] = nullptr;
        if (!ok) {
            remove_temporaries();
            throw IoError("cannot write " + quoted(body_path_[b]) + ": " + why);
        }
    }
    try {
        BodyReader points(body_path_[0], kRecordBytes[0], counts_[0]);
        BodyReader tris(body_path_[1], kRecordBytes[1], counts_[1]);
        BodyReader quads(body_path_[2], kRecordBytes[2], counts_[2]);
        const std::size_t nt = counts_[1];
        const auto faces = record_range<detail::SoupFace>(
            counts_[1] + counts_[2], [&](std::size_t i) -> detail::SoupFace {
                if (i < nt) {
                    const auto t = load<std::uint32_t, 3>(tris.record(i));
                    return {{t[0], t[1], t[2], 0}, 3};
                }
                return {load<std::uint32_t, 4>(quads.record(i - nt)), 4};
            });
        const auto write = [&]<class Point>(const fs::path& tmp) {
            const auto pts =
                record_range<Point>(counts_[0], [&](std::size_t i) {
                    const auto p = load<double, 3>(points.record(i));
                    using Coordinate =
                        typename CGAL::Kernel_traits<Point>::Kernel::FT;
                    return Point(Coordinate(p[0]), Coordinate(p[1]),
                                 Coordinate(p[2]));
                });
            return detail::write_soup(pts, faces, tmp, MeshFormat::Ply,
                                      params_.binary);
        };
        write_file_atomically(path_, [&](const fs::path& tmp) {
            return params_.precision == CoordinatePrecision::Double
                       ? write.template
                         operator()<CGAL::Simple_cartesian<double>::Point_3>(
                             tmp)
                       : write.template
                         operator()<CGAL::Simple_cartesian<float>::Point_3>(
                             tmp);
        });
    } catch (...) {
        remove_temporaries();
        throw;
    }
    remove_temporaries();
}

}  // namespace isoray
