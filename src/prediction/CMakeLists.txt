# Module prediction: the look-ahead (candidate grasps and pulls simulated from the current state on a
# copy of the tissue) and the oracle of the physical limit.
fras_module(prediction DEPENDS core sim robot motion awareness)
target_sources(fras_prediction PRIVATE candidate.cpp lookahead.cpp oracle.cpp)
target_link_libraries(fras_prediction PRIVATE fmt::fmt TBB::tbb)
