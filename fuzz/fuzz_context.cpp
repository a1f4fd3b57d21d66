// libFuzzer target: the context reader of `fras plan --context` (reasoner::check_context_facts,
// the checks plan_asp makes before planning). Bad input must be an InputError, and must not
// make the grounder run away.

#include "core/errors.hpp"
#include "reasoner/reasoner.hpp"

#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string facts(reinterpret_cast<const char*>(data), size);
  if (facts.find('\0') != std::string::npos) return 0;  // a file is read as text up to its end
  try {
    const int grid = fras::reasoner::check_context_facts(facts);
    if (grid < 1 || grid > 64) std::abort();
  } catch (const fras::InputError&) {
  }
  return 0;
}
