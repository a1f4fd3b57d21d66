#pragma once
/// Typed errors. The CLI maps InputError to exit code 2 and everything else to 1 (docs/architecture.md,
/// "Command line").

#include <stdexcept>
#include <string>

namespace fras {

/// Base of all fras errors.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad input from the user: a config file, a mesh, a context file, a CLI value. The message is
/// one line naming the file, key or line and what was expected.
class InputError : public Error {
 public:
  using Error::Error;
};

/// The FE simulation could not produce a valid state (no convergence, inverted elements, NaN).
class SimulationError : public Error {
 public:
  using Error::Error;
};

/// A module was asked for something it does not provide in this build.
class NotAvailableError : public Error {
 public:
  using Error::Error;
};

}  // namespace fras
