# Module motion: one motion primitive per action (linear Cartesian segments, trapezoidal profile).
target_sources(fras PRIVATE primitive.cpp)
target_link_libraries(fras PRIVATE fmt::fmt)
