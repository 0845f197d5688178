#pragma once
// Error types that map to exit codes and gRPC statuses: InputError is the user's fault (exit 2,
// INVALID_ARGUMENT), anything else is ours (exit 1, INTERNAL).
#include <stdexcept>
#include <string>

namespace dynremesh {

// Bad input: a malformed file, a mesh defect the policy refuses, invalid parameters.
// The message names the problem and where it is (file, line, face or vertex index).
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A configured limit (e.g. --max-faces) was exceeded.
class LimitError : public InputError {
 public:
  using InputError::InputError;
};

}  // namespace dynremesh
