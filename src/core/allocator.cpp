#include "core/allocator.hpp"

#include <dlfcn.h>

namespace fras {

std::string allocator_name() {
  // tcmalloc defines malloc as an alias of tc_malloc: it is the process's malloc exactly when the
  // malloc that symbol lookup finds first is tc_malloc.
  void* const tc_malloc = dlsym(RTLD_DEFAULT, "tc_malloc");
  if (tc_malloc == nullptr || dlsym(RTLD_DEFAULT, "malloc") != tc_malloc) return "glibc malloc";
  using Version = const char* (*)(int*, int*, const char**);
  const auto version = reinterpret_cast<Version>(dlsym(RTLD_DEFAULT, "tc_version"));
  if (version == nullptr) return "tcmalloc";
  int major = 0, minor = 0;
  const char* patch = nullptr;
  return std::string("tcmalloc (") + version(&major, &minor, &patch) + ")";
}

}  // namespace fras
