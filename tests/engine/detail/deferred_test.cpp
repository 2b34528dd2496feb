// Deferred<T>: built exactly once, on first use, and destroyed only if
// built (the per-cell scratch of the mesher relies on both).
#include "engine/detail/deferred.h"

#include <gtest/gtest.h>

#include <string>

namespace isoray {
namespace {

struct Counted {
    static inline int built = 0, destroyed = 0;
    std::string text;
    explicit Counted(std::string t) : text(std::move(t)) { ++built; }
    Counted(const Counted&) = delete;
    ~Counted() { ++destroyed; }
};

TEST(Deferred, BuildsOnceOnFirstUseAndDestroysOnlyWhatItBuilt) {
    Counted::built = Counted::destroyed = 0;
    {
        detail::Deferred<Counted> never;
    }
    EXPECT_EQ(Counted::built, 0);
    EXPECT_EQ(Counted::destroyed, 0);
    {
        detail::Deferred<Counted> once;
        int calls = 0;
        const auto build = [&] {
            ++calls;
            return Counted("crossings");
        };
        Counted& a = once.get_or_build(build);
        Counted& b = once.get_or_build(build);
        EXPECT_EQ(&a, &b);
        EXPECT_EQ(calls, 1);
        EXPECT_EQ(a.text, "crossings");
        EXPECT_EQ(Counted::built, 1);  // built in place, no copy or move
    }
    EXPECT_EQ(Counted::destroyed, 1);
}

}  // namespace
}  // namespace isoray
