# Module motion: one motion primitive per action (linear Cartesian segments, trapezoidal profile).
fras_module(motion DEPENDS core robot)
target_sources(fras_motion PRIVATE primitive.cpp)
target_link_libraries(fras_motion PRIVATE fmt::fmt)
