#pragma once
//! \file
//! \brief A value built on first use, for large per-cell scratch that the
//! common path never needs (the diagonal crossings of a cell, ~1.2 KB).
//!
//! Why not std::optional: GCC 12 zero-fills an empty optional's whole
//! storage (`rep stos` of 149 words for the crossings), and the uniform
//! mesher paid that twice per active cell for objects it almost never
//! built (docs/performance.md, "Small costs behind code choices").

#include <memory>
#include <new>
#include <utility>

namespace isoray::detail {

template <class T>
class Deferred {
public:
    Deferred() noexcept {}
    ~Deferred() {
        if (built_) std::destroy_at(get());
    }
    Deferred(const Deferred&) = delete;
    Deferred& operator=(const Deferred&) = delete;

    //! The value, built by `build()` (which returns a T) on the first call.
    template <class Build>
    T& get_or_build(Build&& build) {
        if (!built_) {
            ::new (static_cast<void*>(storage_)) T(std::forward<Build>(build)());
            built_ = true;
        }
        return *get();
    }

private:
    T* get() { return std::launder(reinterpret_cast<T*>(storage_)); }

    alignas(T) unsigned char storage_[sizeof(T)];
    bool built_ = false;
};

}  // namespace isoray::detail
