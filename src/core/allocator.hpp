#pragma once
/// Which heap allocator this process runs on. fras's executables link gperftools' tcmalloc
/// (CMake option FRAS_WITH_TCMALLOC, on by default): clingo's grounder creates and frees a few
/// hundred thousand small objects per plan, and glibc's malloc and free made up a large share of a
/// plan's instructions (BENCHMARKS.md, "Figures behind code choices"). A program that links libfras without
/// it runs on glibc's malloc.

#include <string>

namespace fras {

/// "tcmalloc (gperftools X.Y)" when tcmalloc is the process's malloc, else "glibc malloc".
std::string allocator_name();

}  // namespace fras
