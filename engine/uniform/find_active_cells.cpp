// Steps 1–2 of dual_contour.h (stage 4, mesh): every sample's sign once,
// as bits, and from them the active cells (corners of both signs) in row
// order.

#include "engine/uniform/detail/mesher.h"

namespace isoray::detail {

// Every sample's sign once, one bit each, row by row, in one straight
// read of the volume: the sweeps for active cells, blocks and box
// crossings read these bits, not the samples. Padding samples take the
// sign of `outside`.
void Mesher::build_sign_bits() {
    const long samples = grid_.ncx + 1;  // per row, padding included
    sign_words_ = std::size_t((samples + 63) / 64);
    const std::size_t rows =
        std::size_t(grid_.ncy + 1) * std::size_t(grid_.ncz + 1);
    sign_bits_.assign(rows * sign_words_, 0);
    const bool outside_positive =
        sampler_.padded && positive(sampler_.outside);
    const long shift = -grid_.lo;  // bit of sample i is i + shift
    // The one pass that reads every sample: compiled per sample type, the
    // sign test in that type (detail/sample_sign.h).
    dispatch_dtype(view_.dtype, [&](auto tag) {
    using T = decltype(tag);
    const SampleSign<T> sign(params_.isovalue);
    // Samples (·, j, k), or null for a row outside the volume (padding).
    const auto sample_row = [&](long j, long k) -> const T* {
        if (j < 0 || k < 0 || j >= sampler_.ny || k >= sampler_.nz)
            return nullptr;
        return reinterpret_cast<const T*>(view_.data) + sampler_.index(0, j, k);
    };
    parallel_for(params_.policy, rows, kRowGrain,
                 [&](std::size_t r0, std::size_t r1) {
        for (std::size_t r = r0; r < r1; ++r) {
            const long j = grid_.lo + long(r) % (grid_.ncy + 1);
            const long k = grid_.lo + long(r) / (grid_.ncy + 1);
            std::uint64_t* out = sign_bits_.data() + r * sign_words_;
            const auto set = [out](long x) {
                out[std::size_t(x / 64)] |= std::uint64_t{1} << (x % 64);
            };
            const T* row = sample_row(j, k);
            if (!row) {
                if (outside_positive)
                    for (long x = 0; x < samples; ++x) set(x);
                continue;
            }
            for (long i0 = 0; i0 < sampler_.nx; i0 += 64) {
                const std::uint64_t w = detail::sign_word(
                    row + i0, int(std::min<long>(64, sampler_.nx - i0)),
                    sign);
                const long x = i0 + shift;
                const std::size_t at = std::size_t(x / 64);
                out[at] |= w << (x % 64);
                // Bits shifted past the word: none when the row ends
                // in it (its next word is the next row's, written by
                // another task).
                if (x % 64 != 0 && at + 1 < sign_words_)
                    out[at + 1] |= w >> (64 - x % 64);
            }
            if (outside_positive) {
                set(0);
                set(samples - 1);
            }
        }
    });
    });
}

// Sets the bit of every active cell of cell row r (bit i − lo) and
// returns how many. A cell is active iff its 8 corner signs differ: the
// four sample rows (j or j + 1, k or k + 1) are combined 64 cells per
// word, "some corner positive" and "every corner positive" over the
// samples x and x + 1 of cell x.
std::size_t Mesher::mark_active_cells(std::size_t r,
                                      std::span<std::uint64_t> bits) const {
    const long j = grid_.lo + long(r) % grid_.ncy;
    const long k = grid_.lo + long(r) / grid_.ncy;
    const std::uint64_t* a = sign_row(j, k);
    const std::uint64_t* b = sign_row(j + 1, k);
    const std::uint64_t* c = sign_row(j, k + 1);
    const std::uint64_t* d = sign_row(j + 1, k + 1);
    std::size_t n = 0;
    // Each word's "some" and "every" once: word w + 1's are kept for the
    // next step.
    std::uint64_t some = a[0] | b[0] | c[0] | d[0];
    std::uint64_t every = a[0] & b[0] & c[0] & d[0];
    for (std::size_t w = 0; w < bits.size(); ++w) {
        std::uint64_t some_next = 0, every_next = 0;
        if (w + 1 < sign_words_) {
            some_next = a[w + 1] | b[w + 1] | c[w + 1] | d[w + 1];
            every_next = a[w + 1] & b[w + 1] & c[w + 1] & d[w + 1];
        }
        const std::uint64_t some2 = some | (some >> 1) | (some_next << 63);
        const std::uint64_t every2 =
            every & ((every >> 1) | (every_next << 63));
        std::uint64_t active = some2 & ~every2;
        const long last = grid_.ncx - long(64 * w);  // cells in this word
        if (last < 64) active &= (std::uint64_t{1} << last) - 1;
        bits[w] = active;
        n += std::size_t(std::popcount(active));
        some = some_next;
        every = every_next;
    }
    return n;
}

// 8³-cell blocks whose samples have both signs (a census for reports;
// the word-wide sweep above needs no skipping).
std::size_t Mesher::count_active_blocks(std::size_t& blocks) const {
    const long nbx = (grid_.ncx + kBlock - 1) / kBlock;
    const long nby = (grid_.ncy + kBlock - 1) / kBlock;
    const long nbz = (grid_.ncz + kBlock - 1) / kBlock;
    blocks = std::size_t(nbx * nby * nbz);
    return parallel_reduce(
        params_.policy, blocks, kRowGrain * 64, std::size_t{0},
        [&](std::size_t b0, std::size_t b1) {
            std::size_t n = 0;
            for (std::size_t b = b0; b < b1; ++b) {
                const long x0 = long(b) % nbx * kBlock;
                const long y0 = long(b) / nbx % nby * kBlock;
                const long z0 = long(b) / (nbx * nby) * kBlock;
                const long len = std::min(kBlock, grid_.ncx - x0) + 1;
                const std::uint64_t full = (std::uint64_t{1} << len) - 1;
                const std::size_t at = std::size_t(x0 / 64);
                const long s = x0 % 64;
                bool some = false, every = true;
                for (long z = z0; z <= std::min(z0 + kBlock, grid_.ncz); ++z)
                    for (long y = y0; y <= std::min(y0 + kBlock, grid_.ncy);
                         ++y) {
                        const std::uint64_t* row =
                            sign_row(grid_.lo + y, grid_.lo + z);
                        std::uint64_t v = row[at] >> s;
                        if (s + len > 64) v |= row[at + 1] << (64 - s);
                        v &= full;
                        some |= v != 0;
                        every &= v == full;
                    }
                n += some && !every;
            }
            return n;
        },
        [](std::size_t x, std::size_t y) { return x + y; });
}

// 1–2. Sample signs and the sorted active-cell list.
void Mesher::find_active_cells(DualContourStats& stats) {
    build_sign_bits();
    stats.active_blocks = count_active_blocks(stats.blocks);

    // Per cell row, one bit per cell: set in the counting sweep, read
    // back by the fill (the samples are read once).
    const std::size_t nrows = std::size_t(grid_.ncy * grid_.ncz);
    const std::size_t words = std::size_t((grid_.ncx + 63) / 64);
    std::vector<std::uint64_t> active_bits;
    if (ws_) move_emptied(active_bits, ws_->active_bits);
    active_bits.assign(nrows * words, 0);
    row_offset_.assign(nrows + 1, 0);
    parallel_for(params_.policy, nrows, kRowGrain,
                 [&](std::size_t r0, std::size_t r1) {
        for (std::size_t r = r0; r < r1; ++r)
            row_offset_[r] = mark_active_cells(
                r, std::span(active_bits).subspan(r * words, words));
    });
    const std::size_t total = exclusive_scan(std::span<std::size_t>(
        row_offset_.data(), nrows));
    row_offset_[nrows] = total;
    detail::resize_on_huge_pages(cells_, total);
    parallel_for(params_.policy, nrows, kRowGrain,
                 [&](std::size_t r0, std::size_t r1) {
        for (std::size_t r = r0; r < r1; ++r) {
            const long j = grid_.lo + long(r) % grid_.ncy;
            const long k = grid_.lo + long(r) / grid_.ncy;
            std::size_t at = row_offset_[r];
            for (std::size_t w = 0; w < words; ++w)
                for (std::uint64_t bits = active_bits[r * words + w]; bits;
                     bits &= bits - 1) {
                    ActiveCell& c = cells_[at++];
                    c.i = std::int32_t(grid_.lo + long(w * 64) +
                                       std::countr_zero(bits));
                    c.j = std::int32_t(j);
                    c.k = std::int32_t(k);
                }
        }
    });
    put_back(active_bits, slot(&Buffers::active_bits));
    stats.active_cells = total;
}

}  // namespace isoray::detail
