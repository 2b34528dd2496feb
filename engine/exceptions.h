#pragma once
//! \file
//! \brief Typed errors. Bad input and I/O failures throw; geometric outcomes
//! (empty surface, fallbacks) are reported in each stage's `Stats` instead.

#include <stdexcept>
#include <string>

namespace isoray {

//! A precondition on user-supplied data or parameters failed (wrong dims,
//! NaN samples, malformed header, unknown type ...). The CLI maps it to exit 1.
class InvalidInput : public std::invalid_argument {
public:
    using std::invalid_argument::invalid_argument;
};

//! A file could not be opened, read or written.
class IoError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

//! A command-line or API usage error (unknown option value, unknown output
//! extension ...). The CLI maps it to exit 2.
class UsageError : public std::invalid_argument {
public:
    using std::invalid_argument::invalid_argument;
};

}  // namespace isoray
