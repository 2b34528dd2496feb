// isoray-mpi — a raw or NRRD (raw encoding) file meshed across MPI ranks
// (docs/mpi.md):
//
//   mpirun -np N isoray-mpi --in FILE [raw options] [--iso V] --out OUT.ply
//          [--close-boundary] [--allow-crossings] [--faces triangles|quads]
//          [--placement projected|diagonal] [--adaptive TOL] [--brick N]
//          [--threads T] [--stats-json FILE] [--ascii] [--float]
//
// 1. A cheap first pass: the ranks share the bricks evenly, read each
//    brick's copy and keep its smallest and largest sample; gathered, they
//    give the range (and every sample is checked finite) and which bricks
//    hold surface.
// 2. The bricks, in z-major order, are cut into one contiguous range a rank,
//    balanced by surface bricks (an empty brick weighs 1/50 of one).
// 3. Each rank meshes its range (stream_mesh) from its own reads.
// 4. Seams: a vertex whose key lies in an earlier rank's bricks may be that
//    rank's; its key goes to the earlier ranks that could hold it, and the
//    first that does numbers it. Numbers are an exclusive scan of the counts
//    each rank numbers, so every vertex has one global number, the one the
//    single-process stream gives.
// 5. Rank 0 writes the PLY (StreamedMeshWriter) from every rank's vertices
//    and faces, in rank order: the file `isoray mesh --max-memory` writes
//    for the same options and brick size, byte for byte.
//
// A rank that fails (bad input, an unreadable region, a failed write) makes
// every rank stop at the next agreement point and exit with its status
// (1 bad data or I/O, 2 usage); rank 0 prints the first failing rank's
// message, and no output file appears.

#include <mpi.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include "engine/exceptions.h"
#include "engine/io/file_source.h"
#include "engine/io/write_streamed_mesh.h"
#include "engine/region/stream_mesh.h"
#include "input_options.h"
#include "stream_command.h"
#include "octree/parallel.h"
#include "progress.h"

namespace {

using isoray::InvalidInput;
using isoray::UsageError;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// isoray mesh's options; --threads is per rank and defaults to 1 here.
using Options = isoray::cli::MeshOptions;

// A failure on this rank: the exit status and the message.
struct Failure {
    int status = 0;
    std::string message;
};

class Ranks {
public:
    Ranks() {
        MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
        MPI_Comm_size(MPI_COMM_WORLD, &size_);
    }
    int rank() const { return rank_; }
    int size() const { return size_; }

    // The agreement point every rank reaches: if any rank failed, every
    // rank gets the first failing rank's status and message.
    std::optional<Failure> agree(const std::optional<Failure>& mine) const {
        int failed_rank = mine ? rank_ : size_;
        MPI_Allreduce(MPI_IN_PLACE, &failed_rank, 1, MPI_INT, MPI_MIN,
                      MPI_COMM_WORLD);
        if (failed_rank == size_) return std::nullopt;
        Failure f = rank_ == failed_rank ? *mine : Failure{};
        int status = f.status;
        MPI_Bcast(&status, 1, MPI_INT, failed_rank, MPI_COMM_WORLD);
        int length = int(f.message.size());
        MPI_Bcast(&length, 1, MPI_INT, failed_rank, MPI_COMM_WORLD);
        f.message.resize(std::size_t(length));
        MPI_Bcast(f.message.data(), length, MPI_CHAR, failed_rank,
                  MPI_COMM_WORLD);
        f.status = status;
        f.message = "rank " + std::to_string(failed_rank) + ": " + f.message;
        return f;
    }

    // Every rank's `send[q]` to rank q; returns what each rank sent here.
    // `bytes` counts what left and reached this rank.
    template <class T>
    std::vector<std::vector<T>> exchange(
        const std::vector<std::vector<T>>& send, std::uint64_t& bytes) const {
        const auto n = std::size_t(size_);
        std::vector<int> counts(n), back(n), sdispl(n), rdispl(n);
        for (std::size_t q = 0; q < n; ++q)
            counts[q] = int(send[q].size() * sizeof(T));
        MPI_Alltoall(counts.data(), 1, MPI_INT, back.data(), 1, MPI_INT,
                     MPI_COMM_WORLD);
        std::vector<char> out, in;
        for (std::size_t q = 0; q < n; ++q) {
            sdispl[q] = int(out.size());
            const auto* p = reinterpret_cast<const char*>(send[q].data());
            out.insert(out.end(), p, p + counts[q]);
            rdispl[q] = q == 0 ? 0 : rdispl[q - 1] + back[q - 1];
        }
        in.resize(std::size_t(rdispl.back() + back.back()));
        MPI_Alltoallv(out.data(), counts.data(), sdispl.data(), MPI_CHAR,
                      in.data(), back.data(), rdispl.data(), MPI_CHAR,
                      MPI_COMM_WORLD);
        bytes += out.size() + in.size();
        std::vector<std::vector<T>> got(n);
        for (std::size_t q = 0; q < n; ++q) {
            got[q].resize(std::size_t(back[q]) / sizeof(T));
            std::memcpy(got[q].data(), in.data() + rdispl[q],
                        std::size_t(back[q]));
        }
        return got;
    }

private:
    int rank_ = 0, size_ = 1;
};

// Runs `step` on this rank; any exception becomes a Failure.
template <class F>
std::optional<Failure> attempt(F&& step) {
    try {
        step();
        return std::nullopt;
    } catch (const UsageError& e) {
        return Failure{2, e.what()};
    } catch (const std::exception& e) {
        return Failure{1, e.what()};
    }
}

// The file's samples, with the range found by the first pass (every rank's
// share), so that stream_mesh does not read the whole file again.
class RangedSource final : public isoray::SampleSource {
public:
    RangedSource(const isoray::SampleSource& inner, isoray::ValueRange range)
        : inner_(inner), range_(range) {}
    const isoray::VolumeGeometry& geometry() const override {
        return inner_.geometry();
    }
    isoray::DType dtype() const override { return inner_.dtype(); }
    void read(const isoray::SampleBox& box,
              std::span<std::byte> out) const override {
        inner_.read(box, out);
    }
    isoray::ValueRange value_range() const override { return range_; }

private:
    const isoray::SampleSource& inner_;
    isoray::ValueRange range_;
};

// Large messages in pieces below MPI's int count.
constexpr std::size_t kPieceBytes = std::size_t(1) << 28;

template <class T>
void send_all(const std::vector<T>& v, int to) {
    std::uint64_t n = v.size();
    MPI_Send(&n, 1, MPI_UINT64_T, to, 0, MPI_COMM_WORLD);
    const auto* p = reinterpret_cast<const char*>(v.data());
    for (std::size_t at = 0, bytes = v.size() * sizeof(T); at < bytes;
         at += kPieceBytes)
        MPI_Send(p + at, int(std::min(kPieceBytes, bytes - at)), MPI_CHAR, to,
                 0, MPI_COMM_WORLD);
}

template <class T>
std::vector<T> receive_all(int from) {
    std::uint64_t n = 0;
    MPI_Recv(&n, 1, MPI_UINT64_T, from, 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    std::vector<T> v(n);
    auto* p = reinterpret_cast<char*>(v.data());
    for (std::size_t at = 0, bytes = v.size() * sizeof(T); at < bytes;
         at += kPieceBytes)
        MPI_Recv(p + at, int(std::min(kPieceBytes, bytes - at)), MPI_CHAR, from,
                 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    return v;
}

struct RankStats {
    std::size_t first_brick = 0, end_brick = 0, surface_bricks = 0;
    std::size_t vertices = 0, numbered = 0, seam_keys = 0, triangles = 0,
                quads = 0;
    std::uint64_t bytes_exchanged = 0, bytes_gathered = 0;
    double pass_seconds = 0, mesh_seconds = 0, seam_seconds = 0;
};

int run(const Options& o, const Ranks& ranks) {
    const int me = ranks.rank(), np = ranks.size();
    const auto nranks = std::size_t(np);
    std::optional<Failure> failed;
    const auto stop = [&](const std::optional<Failure>& f) {
        if (f && me == 0) std::cerr << "isoray-mpi: " << f->message << "\n";
        return f ? f->status : 0;
    };

    // Options and the file's layout, on every rank.
    std::optional<isoray::FileSource> file;
    int brick = 0;
    std::optional<isoray::VolumeFileLayout> layout;
    failed = attempt([&] {
        if (o.adaptive && !(*o.adaptive >= 0 && std::isfinite(*o.adaptive)))
            throw UsageError("--adaptive needs a tolerance in voxels >= 0");
        if (o.brick != 0 && o.brick < 4)
            throw UsageError("--brick needs at least 4 cells a side");
        if (o.adaptive && o.brick != 0 &&
            (o.brick < 8 || (o.brick & (o.brick - 1)) != 0))
            throw UsageError(
                "--brick needs a power of two >= 8 with --adaptive");
        if (o.placement != "projected" && o.placement != "diagonal")
            throw UsageError("unknown --placement '" + o.placement +
                             "' (projected or diagonal)");
        if (o.faces != "triangles" && o.faces != "quads")
            throw UsageError("unknown --faces '" + o.faces +
                             "' (triangles or quads)");
        if (o.threads < 1)
            throw UsageError("--threads must be >= 1 (threads per rank)");
        if (isoray::mesh_format_for(o.out) != isoray::MeshFormat::Ply)
            throw UsageError("isoray-mpi writes PLY; '" + o.out +
                             "' is not a .ply file");
        brick = o.brick ? o.brick : o.adaptive ? 32 : 64;
        layout = o.input.describe();
        file.emplace(*layout);
    });
    if (auto f = ranks.agree(failed)) return stop(f);
    isoray::ThreadLimit limit(o.threads);

    const isoray::CellBox grid =
        isoray::cell_grid(layout->geometry, o.close_boundary);
    const Eigen::Vector3i count = isoray::brick_count(grid, brick);
    const std::size_t total = std::size_t(count.x()) * count.y() * count.z();
    const auto brick_of = [&](std::size_t i) {
        const auto nx = std::size_t(count.x()), ny = std::size_t(count.y());
        return Eigen::Vector3i(int(i % nx), int(i / nx % ny),
                               int(i / (nx * ny)));
    };
    const int halo = o.adaptive ? isoray::kBrickHalo : 1;

    // 1. The first pass: each rank's even share of bricks, min and max of
    //    each brick's copy (its samples and halo, inside the grid).
    RankStats st;
    auto t0 = Clock::now();
    std::vector<double> lo(total, 0), hi(total, 0);
    const std::size_t share0 = total * std::size_t(me) / std::size_t(np);
    const std::size_t share1 = total * std::size_t(me + 1) / std::size_t(np);
    failed = attempt([&] {
        const Eigen::Vector3i dims = layout->geometry.dims;
        for (std::size_t b = share0; b < share1; ++b) {
            const isoray::CellBox cells =
                isoray::brick_cells(grid, brick, brick_of(b));
            const Eigen::Vector3i s0 = (cells.lo.array() - halo).max(0);
            const Eigen::Vector3i s1 =
                (cells.hi.array() + halo + 1).min(dims.array());
            const isoray::Volume v =
                isoray::read_box(*file, isoray::SampleBox{s0, s1 - s0});
            const isoray::VolumeView view = v.view();
            const Eigen::Vector3i n = s1 - s0;
            for (int k = 0; k < n.z(); ++k)
                for (int j = 0; j < n.y(); ++j)
                    for (int i = 0; i < n.x(); ++i)
                        if (!std::isfinite(view.value(i, j, k))) {
                            std::ostringstream m;
                            m << "a non-finite sample at (" << s0.x() + i
                              << ", " << s0.y() + j << ", " << s0.z() + k
                              << ") of " << o.input.spec
                              << "; volumes must hold finite values";
                            throw InvalidInput(m.str());
                        }
            const isoray::ValueRange r = isoray::value_range(view);
            lo[b] = r.min;
            hi[b] = r.max;
        }
    });
    if (auto f = ranks.agree(failed)) return stop(f);
    MPI_Allreduce(MPI_IN_PLACE, lo.data(), int(total), MPI_DOUBLE, MPI_SUM,
                  MPI_COMM_WORLD);
    MPI_Allreduce(MPI_IN_PLACE, hi.data(), int(total), MPI_DOUBLE, MPI_SUM,
                  MPI_COMM_WORLD);
    const isoray::ValueRange range{*std::min_element(lo.begin(), lo.end()),
                                   *std::max_element(hi.begin(), hi.end())};
    double iso = 0;
    failed = attempt([&] {
        iso = isoray::cli::choose_isovalue(o.iso, layout->suggested_isovalue,
                                           range);
    });
    if (auto f = ranks.agree(failed)) return stop(f);
    st.pass_seconds = seconds_since(t0);

    // 2. Contiguous ranges balanced by surface bricks. With close_boundary,
    //    bricks on the box also see the padding (the grid's minimum).
    std::vector<double> weight(total);
    std::size_t surface_total = 0;
    for (std::size_t b = 0; b < total; ++b) {
        const isoray::CellBox cells =
            isoray::brick_cells(grid, brick, brick_of(b));
        const bool padded =
            o.close_boundary &&
            ((cells.lo.array() - halo < 0).any() ||
             (cells.hi.array() + halo > layout->geometry.dims.array() - 1)
                 .any());
        const double bmin = padded ? range.min : lo[b];
        const bool surface = bmin < iso && hi[b] >= iso;
        surface_total += surface;
        weight[b] = surface ? 1.0 : 0.02;
    }
    std::vector<std::size_t> cut(nranks + 1, total);
    {
        double sum = 0;
        for (double w : weight) sum += w;
        double acc = 0;
        int r = 1;
        cut[0] = 0;
        for (std::size_t b = 0; b < total && r < np; ++b) {
            acc += weight[b];
            while (r < np && acc >= sum * r / np) cut[std::size_t(r++)] = b + 1;
        }
    }
    st.first_brick = cut[std::size_t(me)];
    st.end_brick = cut[std::size_t(me) + 1];
    for (std::size_t b = st.first_brick; b < st.end_brick; ++b)
        st.surface_bricks += weight[b] == 1.0;

    // 3. This rank's bricks.
    t0 = Clock::now();
    isoray::MeshCollector mine;
    const RangedSource source(*file, range);
    failed = attempt([&] {
        isoray::StreamMeshParams p = isoray::cli::stream_params(o, iso, brick);
        p.first_brick = st.first_brick;
        p.end_brick = st.end_brick;
        // Rank 0's bricks on a terminal: the fraction done and the time.
        std::optional<examples::Progress> progress;
        if (me == 0) {
            progress.emplace("isoray-mpi");
            p.progress = [&](std::size_t done, std::size_t n) {
                progress->show("rank 0 meshing its bricks", done, n);
            };
        }
        isoray::stream_mesh(source, p, mine);
    });
    if (auto f = ranks.agree(failed)) return stop(f);
    st.mesh_seconds = seconds_since(t0);

    // 4. Seams. Vertices whose key lies in an earlier rank's bricks may be
    //    that rank's (or one between): ask every earlier rank that could hold
    //    them (whose bricks reach past the key's).
    t0 = Clock::now();
    const std::size_t nv = mine.vertex_key.size();
    // The brick of a key's position moved `reach` cells up on every axis.
    const auto key_brick = [&](std::uint64_t key, int reach) {
        const Eigen::Vector3i at =
            (isoray::key_position(key, grid).array() + reach)
                .max(grid.lo.array())
                .min(grid.hi.array() - 1);
        const Eigen::Vector3i b = (at - grid.lo) / brick;
        return (std::size_t(b.z()) * std::size_t(count.y()) +
                std::size_t(b.y())) *
                   std::size_t(count.x()) +
               std::size_t(b.x());
    };
    // The vertices a later rank can share, by key: those a face owned past
    // this range can use (stream_mesh.h: up to 1 cell above the key's
    // position uniform, 2·kBrickHalo adaptive).
    const int reach = o.adaptive ? 2 * isoray::kBrickHalo : 1;
    std::unordered_map<std::uint64_t, std::uint32_t> local;
    for (std::size_t v = 0; v < nv; ++v)
        if (key_brick(mine.vertex_key[v], reach) >= st.end_brick)
            local.emplace(mine.vertex_key[v], std::uint32_t(v));
    std::vector<std::uint32_t>
        seam;  // this rank's vertices keyed in earlier bricks
    for (std::size_t v = 0; v < nv; ++v)
        if (key_brick(mine.vertex_key[v], 0) < st.first_brick)
            seam.push_back(std::uint32_t(v));
    st.seam_keys = seam.size();
    std::vector<std::vector<std::uint64_t>> ask(nranks);
    for (const std::uint32_t v : seam)
        for (int q = 0; q < me; ++q)
            if (cut[std::size_t(q)] < cut[std::size_t(q) + 1] &&
                key_brick(mine.vertex_key[v], 0) < cut[std::size_t(q) + 1])
                ask[std::size_t(q)].push_back(mine.vertex_key[v]);
    const auto asked = ranks.exchange(ask, st.bytes_exchanged);
    std::vector<std::vector<std::uint8_t>> have(nranks);
    for (int q = 0; q < np; ++q)
        for (const std::uint64_t k : asked[std::size_t(q)])
            have[std::size_t(q)].push_back(local.count(k) ? 1 : 0);
    const auto answers = ranks.exchange(have, st.bytes_exchanged);
    // The first rank holding each seam vertex; none: this rank numbers it.
    std::vector<int> holder(nv, me);
    {
        std::unordered_map<std::uint64_t, int> first_holder;
        for (int q = me - 1; q >= 0; --q)
            for (std::size_t i = 0; i < ask[std::size_t(q)].size(); ++i)
                if (answers[std::size_t(q)][i])
                    first_holder[ask[std::size_t(q)][i]] = q;
        for (const std::uint32_t v : seam)
            if (const auto it = first_holder.find(mine.vertex_key[v]);
                it != first_holder.end())
                holder[v] = it->second;
    }
    std::uint64_t numbered = 0;
    for (std::size_t v = 0; v < nv; ++v) numbered += holder[v] == me;
    std::uint64_t offset = 0;
    MPI_Exscan(&numbered, &offset, 1, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
    if (me == 0) offset = 0;
    std::vector<std::uint32_t> global(nv, 0);
    {
        std::uint64_t next = offset;
        for (std::size_t v = 0; v < nv; ++v)
            if (holder[v] == me) global[v] = std::uint32_t(next++);
    }
    std::uint64_t all_vertices = offset + numbered;
    MPI_Bcast(&all_vertices, 1, MPI_UINT64_T, np - 1, MPI_COMM_WORLD);
    failed = attempt([&] {
        if (all_vertices >= std::numeric_limits<std::uint32_t>::max())
            throw InvalidInput(
                "the mesh has more vertices than 32-bit indices can number");
    });
    if (auto f = ranks.agree(failed)) return stop(f);
    // The numbers of the seam vertices other ranks hold.
    std::vector<std::vector<std::uint64_t>> want(nranks);
    std::vector<std::vector<std::uint32_t>> want_vertex(nranks);
    for (const std::uint32_t v : seam)
        if (holder[v] != me) {
            want[std::size_t(holder[v])].push_back(mine.vertex_key[v]);
            want_vertex[std::size_t(holder[v])].push_back(v);
        }
    const auto wanted = ranks.exchange(want, st.bytes_exchanged);
    std::vector<std::vector<std::uint32_t>> numbers(nranks);
    for (int q = 0; q < np; ++q)
        for (const std::uint64_t k : wanted[std::size_t(q)])
            numbers[std::size_t(q)].push_back(global[local.at(k)]);
    const auto got = ranks.exchange(numbers, st.bytes_exchanged);
    for (int q = 0; q < np; ++q)
        for (std::size_t i = 0; i < want_vertex[std::size_t(q)].size(); ++i)
            global[want_vertex[std::size_t(q)][i]] = got[std::size_t(q)][i];
    st.seam_seconds = seconds_since(t0);

    // 5. This rank's vertices (those it numbers, in order) and its faces in
    //    global numbers, gathered and written by rank 0 in rank order.
    std::vector<Eigen::Vector3d> points;
    for (std::size_t v = 0; v < nv; ++v)
        if (holder[v] == me) points.push_back(mine.mesh.points_world[v]);
    for (auto& t : mine.mesh.triangles)
        for (auto& i : t) i = global[i];
    for (auto& q : mine.mesh.quads)
        for (auto& i : q) i = global[i];
    st.vertices = nv;
    st.numbered = numbered;
    st.triangles = mine.mesh.triangles.size();
    st.quads = mine.mesh.quads.size();

    std::optional<isoray::StreamedMeshWriter> writer;
    failed = me != 0 ? std::nullopt : attempt([&] {
        writer.emplace(
            o.out,
            isoray::WriteMeshParams{
                .binary = !o.ascii,
                .precision = o.single ? isoray::CoordinatePrecision::Float
                                      : isoray::CoordinatePrecision::Double});
    });
    if (auto f = ranks.agree(failed)) return stop(f);
    std::vector<RankStats> all(nranks);
    if (me == 0) {
        // Every rank's data is received even after a failed write, so that
        // no rank is left waiting in a send.
        failed = attempt([&] {
            writer->add_vertices(points, {});
            writer->add_faces(mine.mesh.triangles, mine.mesh.quads);
        });
        for (int r = 1; r < np; ++r) {
            const auto p = receive_all<Eigen::Vector3d>(r);
            const auto t = receive_all<std::array<std::uint32_t, 3>>(r);
            const auto q = receive_all<std::array<std::uint32_t, 4>>(r);
            st.bytes_gathered += p.size() * sizeof(p[0]) +
                                 t.size() * sizeof(t[0]) +
                                 q.size() * sizeof(q[0]);
            if (!failed)
                failed = attempt([&] {
                    writer->add_vertices(p, {});
                    writer->add_faces(t, q);
                });
        }
        if (!failed) failed = attempt([&] { writer->commit(); });
        if (failed) writer.reset();  // removes its temporaries
    } else {
        send_all(points, 0);
        send_all(mine.mesh.triangles, 0);
        send_all(mine.mesh.quads, 0);
    }
    if (auto f = ranks.agree(failed)) return stop(f);
    MPI_Gather(&st, int(sizeof(RankStats)), MPI_CHAR, all.data(),
               int(sizeof(RankStats)), MPI_CHAR, 0, MPI_COMM_WORLD);
    if (me != 0) return 0;

    std::cout << "input:      " << o.input.spec << " (range " << range.min
              << " .. " << range.max << ", read by " << np << " ranks)\n"
              << "isovalue:   " << iso << "\n"
              << "bricks:     " << total << " of " << brick << "^3 cells, "
              << surface_total << " with surface\n";
    for (int r = 0; r < np; ++r) {
        const RankStats& s = all[std::size_t(r)];
        std::cout << "rank " << r << ":     bricks " << s.first_brick << ".."
                  << s.end_brick << " (" << s.surface_bricks
                  << " with surface), " << s.numbered << " vertices numbered, "
                  << s.seam_keys << " seam keys, " << s.bytes_exchanged
                  << " bytes exchanged, mesh " << s.mesh_seconds << " s\n";
    }
    std::cout << "mesh:       " << all_vertices << " vertices\n"
              << "output:     " << o.out << "\n";
    if (!o.stats_json.empty()) {
        nlohmann::json j = {{"input", o.input.spec},
                            {"isovalue", iso},
                            {"ranks", np},
                            {"brick_cells", brick},
                            {"bricks", total},
                            {"surface_bricks", surface_total},
                            {"vertices", all_vertices},
                            {"output", o.out}};
        for (const RankStats& s : all)
            j["per_rank"].push_back({{"first_brick", s.first_brick},
                                     {"end_brick", s.end_brick},
                                     {"surface_bricks", s.surface_bricks},
                                     {"vertices", s.vertices},
                                     {"numbered", s.numbered},
                                     {"seam_keys", s.seam_keys},
                                     {"triangles", s.triangles},
                                     {"quads", s.quads},
                                     {"bytes_exchanged", s.bytes_exchanged},
                                     {"bytes_gathered", s.bytes_gathered},
                                     {"seconds",
                                      {{"first_pass", s.pass_seconds},
                                       {"mesh", s.mesh_seconds},
                                       {"seams", s.seam_seconds}}}});
        examples::write_text(o.stats_json, j.dump(2) + "\n");
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    MPI_Init(&argc, &argv);
    const Ranks ranks;
    Options o;
    o.threads = 1;  // one rank a core
    CLI::App app{"isoray-mpi: a raw or NRRD file meshed across MPI ranks"};
    o.input.add_to(&app, true);
    app.add_option("--iso", o.iso,
                   "isovalue (default: the input's suggested one)");
    app.add_option("--out", o.out, "OUT.ply")->required();
    app.add_option("--placement", o.placement, "projected | diagonal");
    app.add_option("--faces", o.faces, "triangles | quads");
    app.add_flag("--close-boundary", o.close_boundary,
                 "close surfaces at the volume's box");
    app.add_flag("--allow-crossings", o.allow_crossings, "the plain dual mesh");
    app.add_option("--adaptive", o.adaptive,
                   "adaptive octree mesh: tolerance, voxels");
    app.add_option("--brick", o.brick,
                   "cells per brick side (default 64, 32 adaptive)");
    app.add_option("--threads", o.threads,
                   "worker threads per rank (default 1)");
    app.add_option("--stats-json", o.stats_json,
                   "per-rank counts, bytes and times as JSON");
    app.add_flag("--ascii", o.ascii, "text PLY");
    app.add_flag("--float", o.single, "single-precision coordinates");
    int status = 0;
    try {
        app.parse(argc, argv);
        status = run(o, ranks);
    } catch (const CLI::ParseError& e) {
        // Every rank parses the same arguments, so all stop here alike.
        if (e.get_exit_code() == 0) {
            if (ranks.rank() == 0) app.exit(e);
        } else {
            if (ranks.rank() == 0)
                std::cerr << "isoray-mpi: " << e.what() << " (see --help)\n";
            status = 2;
        }
    }
    MPI_Finalize();
    return status;
}
