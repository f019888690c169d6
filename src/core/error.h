#pragma once
/// Typed exceptions: bad input names the input and the value; the CLI prints the message.
#include <stdexcept>
#include <string>

namespace anthesis {

/// A parameter or argument is out of range or malformed.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file is malformed (truncated, garbage, wrong format).
class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file could not be opened, read or written.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace anthesis
